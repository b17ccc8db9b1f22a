"""The mrpos command as a user types it (real processes, real files)."""

import os
import subprocess
import sys

import httpx
import pytest

from tests.support.corpus import REPO
from tests.support.server import bearer, start_server

MRPOS = [sys.executable, "-m", "mrpos.backend.cli"]


def mrpos(*args, db=None, check=True, env=None) -> subprocess.CompletedProcess:
    cmd = MRPOS + (["--db", str(db)] if db else []) + list(args)
    proc = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=120, env={**os.environ, **(env or {})})
    if check:
        assert proc.returncode == 0, proc.stderr
    return proc


@pytest.mark.parametrize(
    "args",
    [
        [],
        ["serve"],
        ["demo"],
        ["db"],
        ["db", "upgrade"],
        ["db", "rebuild-projections"],
        ["token"],
        ["token", "create"],
        ["token", "list"],
        ["token", "revoke"],
    ],
)
def test_every_command_explains_itself(args):
    out = mrpos(*args, "--help").stdout
    assert out.startswith("usage: mrpos") and len(out.splitlines()) > 4


def test_db_option_defaults_to_env_then_mrpos_db(tmp_path):
    db = tmp_path / "from-env.db"
    mrpos("db", "upgrade", env={"MRPOS_DB": str(db)})
    assert db.exists()
    assert "$MRPOS_DB or ./mrpos.db" in " ".join(mrpos("--help").stdout.split())


def test_token_lifecycle_against_a_live_server(tmp_path):
    db = tmp_path / "t.db"
    created = mrpos("token", "create", "--role", "headset", "--name", "hololens-7", db=db)
    token = created.stdout.strip().splitlines()[-1]
    assert token.startswith("mrpos_") and len(token) > 40
    dup = mrpos("token", "create", "--role", "admin", "--name", "hololens-7", db=db, check=False)
    assert dup.returncode != 0 and "hololens-7" in dup.stderr
    listed = mrpos("token", "list", db=db).stdout
    assert "hololens-7\theadset" in listed and "live" in listed and token not in listed

    srv = start_server(db)
    try:
        h = bearer(token)
        assert httpx.get(f"{srv.url}/v1/labels", headers=h).status_code == 200
        mrpos("token", "revoke", "hololens-7", db=db)
        assert httpx.get(f"{srv.url}/v1/labels", headers=h).status_code == 401
        assert "revoked" in mrpos("token", "list", db=db).stdout
        again = mrpos("token", "revoke", "hololens-7", db=db, check=False)
        assert again.returncode != 0 and "no live token" in again.stderr
    finally:
        srv.process.terminate()
        srv.process.wait(10)


def test_serve_on_a_new_file_creates_the_schema_and_answers(tmp_path):
    srv = start_server(tmp_path / "new.db")
    try:
        assert httpx.get(f"{srv.url}/healthz").json()["head"] == 0
        assert httpx.get(f"{srv.url}/openapi.json").json()["info"]["title"] == "MRPoS"
        assert httpx.get(f"{srv.url}/docs").status_code == 200
    finally:
        srv.process.terminate()
        srv.process.wait(10)
