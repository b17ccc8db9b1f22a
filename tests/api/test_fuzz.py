"""Schemathesis against a real ``mrpos serve``, every check, about two minutes: no 5xx, every
answer as the OpenAPI document says (status, media type, schema, headers), every schema-valid
request taken (or refused by the state it meets: 404, 409, 412; tests/api/schemathesis.toml), and
no refused request that recorded an event (tests/api/schemathesis_hooks.py reads the event head
around each call).

The document states the rules a schema can. What only the state or the content decides — a label
to face that exists, a study's own conditions, stages and consent versions, a live headset token, a
route's stops, a WAV body, the JSON inside a multipart part, a map's cells matching its size, names
without look-alike letters — the hooks give each drawn request as a real client would, so that the
positive cases reach the code behind those checks (they found two 500s there: a map of 1e-300 m
cells, a beacon 1e300 m away).
"""

import os
import re
import subprocess
import sys
from pathlib import Path

from mrpos.backend.store.engine import make_engine
from mrpos.backend.store.tokens import TokenRepository
from tests.support.corpus import REPO
from tests.support.server import start_server

FUZZ_SECONDS = int(os.environ.get("MRPOS_FUZZ_SECONDS", "110"))


def test_schemathesis_finds_nothing(db_path):
    tokens = TokenRepository(make_engine(db_path))
    admin = tokens.create("fuzzer", "admin")
    tokens.create("headset", "headset")  # the device a drawn trial runs on
    server = start_server(db_path, extra_env={"MRPOS_PRELOAD_MODELS": "false"})
    try:
        r = subprocess.run(
            [
                sys.executable,
                "-m",
                "schemathesis.cli",
                "--config-file",
                str(REPO / "tests" / "api" / "schemathesis.toml"),
                "run",
                f"{server.url}/openapi.json",
                "--checks",
                "all",
                "--max-time",
                str(FUZZ_SECONDS),
                "--workers",
                "1",
                "--seed",
                "1",
                "--no-color",
            ],
            cwd=REPO,
            capture_output=True,
            text=True,
            timeout=FUZZ_SECONDS + 240,
            env={
                **os.environ,
                "SCHEMATHESIS_HOOKS": "tests.api.schemathesis_hooks",
                "MRPOS_FUZZ_URL": server.url,
                "MRPOS_FUZZ_TOKEN": admin,
                "MRPOS_FUZZ_HEADSET": "headset",
            },
        )
        out = r.stdout + r.stderr
        if keep := os.environ.get("MRPOS_FUZZ_KEEP"):  # a file to keep schemathesis's whole report in
            Path(keep).write_text(out)
        assert r.returncode == 0, out[-6000:]
        generated = re.search(r"(\d+) generated", out)
        assert generated and int(generated.group(1)) > 300, out[-2000:]
        print(out[out.find("SUMMARY") :][:1500])  # the closing note quotes it (pytest -s)
    finally:
        server.process.terminate()
        server.process.wait(10)
