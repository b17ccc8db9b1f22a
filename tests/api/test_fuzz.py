"""Schemathesis against a real ``mrpos serve``, every check, about two minutes: no 5xx, every
answer as the OpenAPI document says (status, media type, schema, headers), and no refused request
that recorded an event (tests/api/schemathesis_hooks.py reads the event head around each call).

One check is left out: positive_data_acceptance. The document states the rules a schema can
(bounds, patterns, a quaternion not all zero, optional parameters absent rather than null), but a
schema-valid request may still be refused on the state it meets (a label to face that does not
exist, a consent version the study does not have, nothing left to undo) or on content JSON Schema
cannot describe (a WAV body, a map's cells matching its size, names mixing look-alike scripts).
"""

import os
import re
import subprocess
import sys

from mrpos.backend.store.engine import make_engine
from mrpos.backend.store.tokens import TokenRepository
from tests.support.corpus import REPO
from tests.support.server import start_server

FUZZ_SECONDS = int(os.environ.get("MRPOS_FUZZ_SECONDS", "110"))


def test_schemathesis_finds_nothing(db_path):
    admin = TokenRepository(make_engine(db_path)).create("fuzzer", "admin")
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
                "--exclude-checks",
                "positive_data_acceptance",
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
            },
        )
        out = r.stdout + r.stderr
        assert r.returncode == 0, out[-6000:]
        generated = re.search(r"(\d+) generated", out)
        assert generated and int(generated.group(1)) > 300, out[-2000:]
        print(out[out.find("SUMMARY") :][:1500])  # the closing note quotes it (pytest -s)
    finally:
        server.process.terminate()
        server.process.wait(10)
