"""PostgreSQL end to end: ``mrpos`` commands and ``mrpos serve`` on a real server's database."""

from __future__ import annotations

import subprocess
import sys
import threading
import time

import httpx
import pytest

from mrpos.backend.store import migrate, queries
from tests.support.corpus import REPO
from tests.support.server import bearer, start_server

MRPOS = [sys.executable, "-m", "mrpos.backend.cli"]


def mrpos(url: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([*MRPOS, "--db", url, *args], cwd=REPO, capture_output=True, text=True, timeout=120)


def serve(url: str, tmp_path, name: str = "a") -> tuple[subprocess.Popen, str]:
    srv = start_server(url, extra_env={"MRPOS_PRELOAD_MODELS": "false"}, log_file=tmp_path / f"serve-{name}.log")
    return srv.process, srv.url


def terminate(proc: subprocess.Popen) -> None:
    proc.terminate()
    try:
        proc.wait(10)
    except subprocess.TimeoutExpired:
        proc.kill()


def test_the_cli_and_the_server_run_on_postgresql(pg_url, tmp_path):
    upgraded = mrpos(pg_url, "db", "upgrade")
    assert upgraded.returncode == 0 and "at schema revision" in upgraded.stdout, upgraded.stderr
    token = mrpos(pg_url, "token", "create", "--role", "headset", "--name", "hl-1").stdout.strip().splitlines()[-1]
    proc, base = serve(pg_url, tmp_path)
    try:
        with httpx.Client(base_url=base, headers=bearer(token), timeout=10) as c:
            label = c.post("/v1/labels", json={"name": "chair", "position": {"x": 1, "y": 0, "z": 2}}).json()
            beacon = c.post("/v1/beacons", json={"position": {"x": 0, "y": 0, "z": 0}, "label_id": label["id"]})
            assert beacon.status_code == 201, beacon.text
            assert c.post("/v1/labels", json={"name": "CHAIR", "position": {"x": 0, "y": 0, "z": 0}}).status_code == 409
            state = c.get("/v1/state").json()
            assert [x["name"] for x in state["labels"]] == ["chair"] and len(state["beacons"]) == 1
            assert c.post("/v1/undo").status_code == 200 and c.get("/v1/beacons").json() == []
            then = c.get("/v1/state", params={"at": 2}).json()  # time travel: right after the beacon
            assert len(then["beacons"]) == 1 and then["seq"] == 2
            assert [e["type"] for e in c.get("/v1/events").json()["events"]] == [
                "LabelCreated",
                "BeaconCreated",
                "BeaconDeleted",
            ]
    finally:
        terminate(proc)
    rebuilt = mrpos(pg_url, "db", "rebuild-projections")
    assert rebuilt.returncode == 0 and "from 3 events" in rebuilt.stdout, rebuilt.stdout + rebuilt.stderr


@pytest.mark.parametrize("revision", ["base"])
def test_migrations_go_down_and_up_again_on_postgresql(pg_url, revision):
    assert mrpos(pg_url, "db", "upgrade").returncode == 0
    down = mrpos(pg_url, "db", "downgrade", revision)
    assert down.returncode == 0, down.stderr
    assert "none" in mrpos(pg_url, "db", "current").stdout
    assert mrpos(pg_url, "db", "upgrade").returncode == 0


def follow(base: str, token: str, got: list, ready: threading.Event, stop: threading.Event) -> None:
    """Every event id of the replica's stream, as they come."""
    with httpx.Client(base_url=base, headers=bearer(token), timeout=httpx.Timeout(5, read=30)) as c:
        with c.stream("GET", "/v1/events/stream", params={"after": 0}) as r:
            ready.set()
            for line in r.iter_lines():
                if line.startswith("id:"):
                    got.append(int(line[3:].strip()))
                if stop.is_set():
                    return


def test_two_replicas_on_one_database_each_stream_every_event_once_in_order(pg_url, tmp_path):
    assert mrpos(pg_url, "db", "upgrade").returncode == 0
    token = mrpos(pg_url, "token", "create", "--role", "headset", "--name", "hl").stdout.strip().splitlines()[-1]
    replicas = [serve(pg_url, tmp_path, name) for name in ("a", "b")]
    seen: list[list[int]] = [[], []]
    stop = threading.Event()
    try:
        followers = []
        for (_, base), got in zip(replicas, seen, strict=True):
            ready = threading.Event()
            t = threading.Thread(target=follow, args=(base, token, got, ready, stop), daemon=True)
            t.start()
            assert ready.wait(10)
            followers.append(t)
        clients = [httpx.Client(base_url=base, headers=bearer(token), timeout=10) for _, base in replicas]
        lags = []
        for i in range(30):  # writes through either replica, in turn
            r = clients[i % 2].post("/v1/labels", json={"name": f"place {i}", "position": {"x": i, "y": 0, "z": 0}})
            assert r.status_code == 201, r.text
            seq, t0 = i + 1, time.monotonic()
            while not all(seq in got for got in seen):  # both followers, the other replica's too
                assert time.monotonic() - t0 < 5, f"event {seq} not delivered: {seen}"
                time.sleep(0.002)
            lags.append(time.monotonic() - t0)
        stop.set()
        assert seen[0] == seen[1] == list(range(1, 31))
        assert max(lags) < 2.0  # pushed (LISTEN/NOTIFY); the SQLite poll interval plays no part
        for c in clients:
            c.close()
    finally:
        stop.set()
        for proc, _ in replicas:
            terminate(proc)


def test_replicas_share_the_robots_and_an_old_pose_reads_as_stale(pg_url, tmp_path, monkeypatch):
    monkeypatch.setenv("MRPOS_ROBOT_STALE_S", "1.0")
    assert mrpos(pg_url, "db", "upgrade").returncode == 0
    daemon = mrpos(pg_url, "token", "create", "--role", "daemon", "--name", "d").stdout.strip().splitlines()[-1]
    viewer = mrpos(pg_url, "token", "create", "--role", "viewer", "--name", "v").stdout.strip().splitlines()[-1]
    (a, url_a), (b, url_b) = serve(pg_url, tmp_path, "a"), serve(pg_url, tmp_path, "b")
    try:
        pose = {"position": {"x": 1.0, "y": 0.0, "z": 2.0}, "rotation": {"x": 0, "y": 0, "z": 0, "w": 1}}
        r = httpx.post(f"{url_a}/v1/robots/kachaka-1/pose", json=pose, headers=bearer(daemon))
        assert r.status_code == 204, r.text
        [on_a] = httpx.get(f"{url_a}/v1/robots", headers=bearer(viewer)).json()
        [on_b] = httpx.get(f"{url_b}/v1/robots", headers=bearer(viewer)).json()
        assert on_a["robot_id"] == on_b["robot_id"] == "kachaka-1" and on_b["pose"] == on_a["pose"]
        assert not on_b["stale"] and on_b["age_s"] < 1.0
        time.sleep(1.3)
        [later] = httpx.get(f"{url_b}/v1/robots", headers=bearer(viewer)).json()
        assert later["stale"] and later["age_s"] > 1.0
    finally:
        terminate(a)
        terminate(b)


def test_db_copy_moves_a_labs_history_from_sqlite_into_postgresql(tmp_path, pg_url):
    from mrpos.backend.domain.events import Actor
    from mrpos.backend.store import migrate, recorder
    from mrpos.backend.store.event_store import EventStore
    from tests.store.test_rebuild_and_upcasting import random_history
    from tests.store.test_recorder_contract import created

    lab = tmp_path / "lab.db"
    migrate.upgrade(lab)
    token = mrpos(str(lab), "token", "create", "--role", "headset", "--name", "hl-1").stdout.strip().splitlines()[-1]
    store = EventStore(lab)
    random_history(store, steps=250, seed=3)
    with store.read() as tx:
        head = recorder.head(tx.conn)
        want = {s.id: s for s in queries.list_beacons(tx.conn, include_deleted=True)}
    store.dispose()

    copied = mrpos(str(lab), "db", "copy", "--from", f"sqlite:///{lab}", "--to", pg_url)
    assert copied.returncode == 0, copied.stdout + copied.stderr
    assert f"{head} events" in copied.stdout and "SHA-256" in copied.stdout
    again = mrpos(str(lab), "db", "copy", "--from", str(lab), "--to", pg_url)
    assert again.returncode != 0 and "already holds events" in again.stderr  # never onto a history

    pg = EventStore(pg_url)
    try:
        with pg.read() as tx:
            assert recorder.head(tx.conn) == head
            assert {s.id: s for s in queries.list_beacons(tx.conn, include_deleted=True)} == want
        with pg.write(Actor("after", "admin")) as tx:  # appends continue after the copied sequence
            [state] = tx.record([created("new")])
        assert tx.recorded[0].seq == head + 1 and state.id == "new"
    finally:
        pg.dispose()
    proc, base = serve(pg_url, tmp_path)
    try:  # the lab's tokens came along
        assert httpx.get(f"{base}/v1/state", headers=bearer(token)).status_code == 200
    finally:
        terminate(proc)


def test_replicas_starting_together_migrate_one_after_the_other(pg_url):
    runs = [
        subprocess.Popen(
            [*MRPOS, "--db", pg_url, "db", "upgrade"],
            cwd=REPO,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        for _ in range(3)
    ]
    outs = [(p.wait(120), p.stdout.read()) for p in runs]
    assert all(code == 0 for code, _ in outs), outs
    assert f"revision {migrate.head_revision()}" in mrpos(pg_url, "db", "current").stdout
