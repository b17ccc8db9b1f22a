"""Schemathesis against a real ``mrpos serve``, every check, about two minutes: no 5xx, every
answer as the OpenAPI document says (status, media type, schema, headers), and no refused request
that recorded an event (tests/api/schemathesis_hooks.py reads the event head around each call).

Two checks are left out, for reasons of the API's design rather than of the server's health:
positive_data_acceptance (a schema-valid request may still be refused on the state it meets: a
deleted label to face, an Idempotency-Key reused for another body, a stale If-Match) and
unsupported_method (``PATCH /v1/labels/extract`` is ``PATCH /v1/labels/{label_id}`` with an id
that is not a UUID, and answers 422 as such).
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
                "run",
                f"{server.url}/openapi.json",
                "-H",
                f"Authorization: Bearer {admin}",
                "--checks",
                "all",
                "--exclude-checks",
                "positive_data_acceptance,unsupported_method",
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
