"""An acknowledged write survives kill -9 of the server, with a projection that matches the log."""

import signal
import sqlite3
import threading
import time

import httpx

from mrpos.backend.domain.events import Actor
from mrpos.backend.store import projector
from mrpos.backend.store.event_store import EventStore
from tests.support.server import bearer, start_server


def test_every_acknowledged_write_survives_kill_9(db_path, tokens):
    srv = start_server(db_path)
    acked: list[dict] = []
    lock = threading.Lock()
    stop = threading.Event()

    def writer(n: int):
        with httpx.Client(base_url=srv.url, headers=bearer(tokens.headset), timeout=5) as c:
            i = 0
            while not stop.is_set():
                i += 1
                try:
                    r = c.post(
                        "/v1/beacons",
                        json={"position": {"x": n, "y": 0, "z": i}, "rotation": {"x": 0, "y": 0, "z": 0, "w": 1}},
                    )
                except httpx.HTTPError:
                    return  # the server is gone
                if r.status_code == 201:
                    with lock:
                        acked.append(r.json())

    threads = [threading.Thread(target=writer, args=(n,)) for n in range(4)]
    for t in threads:
        t.start()
    deadline = time.monotonic() + 60
    while len(acked) < 150 and time.monotonic() < deadline:
        time.sleep(0.01)
    srv.process.send_signal(signal.SIGKILL)  # mid-stream: requests are in flight
    srv.process.wait(10)
    stop.set()
    for t in threads:
        t.join()
    assert len(acked) >= 150

    with sqlite3.connect(db_path) as c:
        assert c.execute("PRAGMA integrity_check").fetchone() == ("ok",)
        logged = {r[0] for r in c.execute("SELECT stream_id FROM events WHERE type = 'BeaconCreated'")}
        projected = {r[0] for r in c.execute("SELECT id FROM beacons")}
        before = c.execute("SELECT * FROM beacons ORDER BY id").fetchall()
    assert {b["id"] for b in acked} <= logged
    assert projected == logged  # no event without its projection row, and none the other way

    store = EventStore(db_path)
    with store.write(Actor("ops", "admin")) as tx:
        projector.rebuild(tx.conn)
    store.dispose()
    with sqlite3.connect(db_path) as c:
        assert c.execute("SELECT * FROM beacons ORDER BY id").fetchall() == before


def test_five_kill_9_cycles_with_concurrent_creates_and_moves_lose_nothing(db_path, tokens):
    """Kill the server five times while one client creates and another moves; after each restart
    every acknowledged create is there, every acknowledged move is the beacon's latest position or
    was followed by another acknowledged move, and the projections equal a rebuild."""
    acked_creates: dict[str, dict] = {}
    acked_moves: dict[str, float] = {}  # beacon -> z of its last acknowledged move
    lock = threading.Lock()

    def creator(url: str, cycle: int, stop: threading.Event) -> None:
        with httpx.Client(base_url=url, headers=bearer(tokens.headset), timeout=5) as c:
            i = 0
            while not stop.is_set():
                i += 1
                try:
                    r = c.post(
                        "/v1/beacons",
                        json={"position": {"x": cycle, "y": 0, "z": i}, "rotation": {"x": 0, "y": 0, "z": 0, "w": 1}},
                    )
                except httpx.HTTPError:
                    return
                if r.status_code == 201:
                    with lock:
                        acked_creates[r.json()["id"]] = r.json()

    def mover(url: str, cycle: int, stop: threading.Event) -> None:
        with httpx.Client(base_url=url, headers=bearer(tokens.other_headset), timeout=5) as c:
            i = 0
            while not stop.is_set():
                with lock:
                    ids = list(acked_creates)
                if not ids:
                    time.sleep(0.01)
                    continue
                i += 1
                target, z = ids[i % len(ids)], 1000.0 + cycle * 1000 + i
                try:
                    r = c.patch(f"/v1/beacons/{target}", json={"position": {"x": 0, "y": 0, "z": z}})
                except httpx.HTTPError:
                    return
                if r.status_code == 200:
                    with lock:
                        acked_moves[target] = z

    for cycle in range(5):
        srv = start_server(db_path, extra_env={"MRPOS_PRELOAD_MODELS": "false"})
        stop = threading.Event()
        threads = [threading.Thread(target=work, args=(srv.url, cycle, stop)) for work in (creator, mover)]
        for t in threads:
            t.start()
        time.sleep(1.5 + 0.3 * cycle)  # kill at a different point of the traffic each time
        srv.process.send_signal(signal.SIGKILL)
        srv.process.wait(10)
        stop.set()
        for t in threads:
            t.join()

        with sqlite3.connect(db_path) as c:
            assert c.execute("PRAGMA integrity_check").fetchone() == ("ok",)
            logged = {r[0] for r in c.execute("SELECT stream_id FROM events WHERE type = 'BeaconCreated'")}
            z_now = dict(c.execute("SELECT id, z FROM beacons"))
            before = c.execute("SELECT * FROM beacons ORDER BY id").fetchall()
        assert set(acked_creates) <= logged, f"cycle {cycle}: acknowledged creates lost"
        for beacon, z in acked_moves.items():
            # the last acknowledged move is there, or a later one (sent but cut off before its answer)
            assert z_now[beacon] >= z, f"cycle {cycle}: beacon {beacon} at z={z_now[beacon]}, acknowledged {z}"
        store = EventStore(db_path)
        with store.write(Actor("ops", "admin")) as tx:
            projector.rebuild(tx.conn)
        store.dispose()
        with sqlite3.connect(db_path) as c:
            assert c.execute("SELECT * FROM beacons ORDER BY id").fetchall() == before
    assert len(acked_creates) > 50 and len(acked_moves) > 10
