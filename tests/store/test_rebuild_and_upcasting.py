"""Projections are a pure fold of the log: rebuilding them from scratch must give the same rows."""

import json
import random
import sqlite3
import subprocess
import sys
import uuid

import pytest

from mrpos.backend.domain.errors import DomainError
from mrpos.backend.domain.events import Actor
from mrpos.backend.domain.geometry import Quat, Vec3
from mrpos.backend.services import beacons, history, labels
from mrpos.backend.store import projector, queries, recorder
from tests.support.corpus import REPO

ACTORS = [Actor("hololens-1", "headset"), Actor("hololens-2", "headset"), Actor("ada", "admin")]


def snapshot(db) -> dict[str, list[tuple]]:
    with sqlite3.connect(db) as c:
        return {t: c.execute(f"SELECT * FROM {t} ORDER BY id").fetchall() for t in ("labels", "beacons")}


def random_history(store, steps: int, seed: int) -> int:
    """Drive the real services with a random mix of every change; returns how many were refused."""
    rng = random.Random(seed)
    refused = 0

    def pos():
        return Vec3(round(rng.uniform(-5, 5), 3), 0.0, round(rng.uniform(-5, 5), 3))

    for step in range(steps):
        actor = rng.choice(ACTORS)
        try:
            with store.write(actor) as tx:
                live_labels = queries.list_labels(tx.conn)
                live_beacons = queries.list_beacons(tx.conn)
                op = rng.random()
                if op < 0.12 or not live_labels:
                    labels.create(tx, str(uuid.uuid4()), f"place {rng.randrange(60)}", [f"alias {step}"], pos())
                elif op < 0.18:
                    labels.change(tx, rng.choice(live_labels).id, None, name=f"place {rng.randrange(60)}")
                elif op < 0.24:
                    labels.change(tx, rng.choice(live_labels).id, None, position=pos())
                elif op < 0.27:
                    labels.delete(tx, rng.choice(live_labels).id, None)
                elif op < 0.45 or not live_beacons:
                    if rng.random() < 0.5:
                        beacons.create(tx, str(uuid.uuid4()), pos(), None, rng.choice(live_labels).id)
                    else:
                        beacons.create(tx, str(uuid.uuid4()), pos(), Quat(0, rng.uniform(-1, 1), 0, 1), None)
                elif op < 0.65:
                    b = rng.choice(live_beacons)
                    beacons.move(tx, b.id, b.version, position=pos())
                elif op < 0.72:
                    beacons.move(tx, rng.choice(live_beacons).id, None, label_id=rng.choice(live_labels).id)
                elif op < 0.80:
                    beacons.delete(tx, rng.choice(live_beacons).id, None)
                elif op < 0.90:
                    history.undo_events(tx, history.latest_own_change(tx))
                else:
                    seq = rng.randint(1, max(1, recorder.head(tx.conn)))
                    history.undo_events(tx, [history.event(tx, seq)])
        except DomainError:
            refused += 1
    return refused


def test_rebuild_reproduces_projections_exactly_after_a_long_random_history(db_path, store):
    refused = random_history(store, steps=1500, seed=7)
    with store.read() as tx:
        head = recorder.head(tx.conn)
        undos = sum(1 for e in recorder.read(tx.conn) if e.meta.undoes_seq)
    assert head > 1000 and undos > 50 and refused > 0  # the history really exercised every path
    before = snapshot(db_path)
    assert before["labels"] and before["beacons"]

    with store.read() as tx:
        world = history.state_at(tx, head)  # time travel to the head folds the same log in memory
        projected = {s.id: s for s in queries.list_beacons(tx.conn, include_deleted=True)}
    assert world.beacons == projected

    with sqlite3.connect(db_path) as c:  # damage the projections; the log is the truth
        c.execute("DELETE FROM beacons WHERE rowid % 2 = 0")
        c.execute("UPDATE labels SET name = 'garbage', x = 99")
    proc = subprocess.run(
        [sys.executable, "-m", "mrpos.backend.cli", "--db", str(db_path), "db", "rebuild-projections"],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert f"from {head} events" in proc.stdout
    assert snapshot(db_path) == before


def test_version_1_beacon_created_is_upcast_when_read_and_replayed(db_path, store, client):
    """Worked example: BeaconCreated v1 (list position + yaw in degrees) reads as v2 (pose)."""
    beacon_id = str(uuid.uuid4())
    with sqlite3.connect(db_path) as c:
        c.execute(
            "INSERT INTO events (stream_id, stream_type, version, type, schema_version, payload, actor_name, "
            "actor_role, recorded_at) VALUES (?, 'beacon', 1, 'BeaconCreated', 1, ?, 'prototype', 'admin', "
            "'2025-06-01T12:00:00.000000Z')",
            (beacon_id, json.dumps({"position": [1.0, 0.0, 2.0], "yaw_deg": 90.0})),
        )
    ev = client.get("/v1/events").json()["events"][0]
    assert ev["schema_version"] == 2
    assert ev["payload"]["position"] == {"x": 1.0, "y": 0.0, "z": 2.0}
    rot = ev["payload"]["rotation"]
    assert rot["y"] == pytest.approx(2**-0.5) and rot["w"] == pytest.approx(2**-0.5)  # 90 deg about +y

    with store.write(Actor("ops", "admin")) as tx:
        projector.rebuild(tx.conn)
    b = client.get(f"/v1/beacons/{beacon_id}").json()
    assert b["position"] == {"x": 1.0, "y": 0.0, "z": 2.0} and b["created_by"] == "prototype"
    assert b["rotation"]["y"] == pytest.approx(2**-0.5)
    # the stored row is untouched: upcasting happens on read, history is never rewritten
    with sqlite3.connect(db_path) as c:
        assert c.execute("SELECT schema_version FROM events WHERE stream_id = ?", (beacon_id,)).fetchone() == (1,)


def test_version_1_command_heard_reads_as_heard_after_its_voice():
    """CommandHeard v1 predates drafts: its timing reads with nothing done ahead of the voice."""
    from mrpos.backend.domain import payloads
    from mrpos.backend.domain.events import EventType
    from mrpos.backend.domain.upcasting import upcast

    timing = {"voice_s": 2.5, "voice_heard_s": None, "stt_s": 0.3, "extract_s": 0.1, "clustering_s": 0, "total_s": 0.5}
    v1 = {"mode": "add", "outcome": "created", "transcript": "one here facing the door", "timing": timing}
    version, v2 = upcast("CommandHeard", 1, v1)
    assert version == 2 and v2["timing"]["ahead_s"] == 0.0
    heard = payloads.decode(EventType.COMMAND_HEARD, v2)
    assert heard.timing is not None and heard.timing.generation_s == pytest.approx(2.5 + 0.3 + 0.1)
    untimed = {"mode": "go", "outcome": "ignored", "transcript": "go"}  # recorded before commands were timed
    assert upcast("CommandHeard", 1, untimed) == (2, untimed)
