"""An acknowledged write survives kill -9 of the server, with a projection that matches the log."""

import signal
import sqlite3
import threading
import time

import httpx

from backend.store import projector
from backend.store.event_store import EventStore
from backend.domain.events import Actor
from tests.conftest import bearer, start_server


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
                    r = c.post("/v1/beacons", json={"position": {"x": n, "y": 0, "z": i}, "rotation": {"x": 0, "y": 0, "z": 0, "w": 1}})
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
