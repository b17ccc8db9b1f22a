"""The mrpos command as a user types it (real processes, real files)."""

import json
import os
import signal
import subprocess
import sys
import time

import httpx
import pytest

from tests.conftest import REPO, bearer, free_port, start_server

MRPOS = [sys.executable, "-m", "backend.cli"]


def mrpos(*args, db=None, check=True, env=None) -> subprocess.CompletedProcess:
    cmd = MRPOS + (["--db", str(db)] if db else []) + list(args)
    proc = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=120, env={**os.environ, **(env or {})})
    if check:
        assert proc.returncode == 0, proc.stderr
    return proc


@pytest.mark.parametrize(
    "args",
    [[], ["serve"], ["demo"], ["db"], ["db", "upgrade"], ["db", "rebuild-projections"], ["token"], ["token", "create"],
     ["token", "list"], ["token", "revoke"]],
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


def test_demo_seeds_the_papers_room_prints_a_headset_token_and_stops_on_ctrl_c(tmp_path):
    db, port = tmp_path / "demo.db", free_port()
    proc = subprocess.Popen(
        MRPOS + ["--db", str(db), "demo", "--port", str(port), "--log-level", "warning"],
        cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )
    try:
        lines = []
        deadline = time.monotonic() + 30
        while not any("Ctrl-C" in ln for ln in lines) and time.monotonic() < deadline:
            lines.append(proc.stdout.readline())
        text = "".join(lines)
        token = next(ln.split("token ")[1].strip() for ln in lines if ln.strip().startswith("headset"))
        assert f"http://127.0.0.1:{port}/v1" in text
        url = f"http://127.0.0.1:{port}"
        for _ in range(100):
            try:
                labels = httpx.get(f"{url}/v1/labels", headers=bearer(token)).json()
                break
            except httpx.HTTPError:
                time.sleep(0.1)
        room = json.loads((REPO / "ops" / "demo-room.json").read_text())
        assert {x["name"] for x in labels} == {x["name"] for x in room["labels"]}
        tv = next(x for x in labels if x["name"] == "television")
        assert tv["aliases"] == ["TV", "telly"] and tv["position"] == {"x": -0.5, "y": 1.0, "z": -1.5}
        assert httpx.post(f"{url}/v1/beacons", headers=bearer(token),
                          json={"position": {"x": 0, "y": 0, "z": 0}, "label_id": tv["id"]}).status_code == 201
    finally:
        proc.send_signal(signal.SIGINT)
        assert proc.wait(15) == 0
    # a second start seeds nothing twice and replaces the demo tokens
    proc2 = subprocess.Popen(MRPOS + ["--db", str(db), "demo", "--port", str(port)], cwd=REPO,
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        first = proc2.stdout.readline()
        assert "0 labels seeded" in first
    finally:
        proc2.send_signal(signal.SIGINT)
        proc2.wait(15)
    assert "demo-headset\theadset" in mrpos("token", "list", db=db).stdout
