"""Recorder contract, in the manner of the eventsourcing library's recorder tests.

Every event-store backend must pass these; a backend subclasses ``RecorderContract`` and provides
``make_store``. The backends: a SQLite file (WAL) and a PostgreSQL database on a real server.
"""

import json
import threading

import pytest
from sqlalchemy import select, text
from sqlalchemy.exc import IntegrityError

from mrpos.backend.domain.errors import ConcurrencyError
from mrpos.backend.domain.events import Actor, EventType, NewEvent, StreamType
from mrpos.backend.store import migrate, projector, queries, recorder
from mrpos.backend.store.engine import WRITE_LOCK_KEY
from mrpos.backend.store.event_store import EventStore
from mrpos.backend.store.schema import beacons, events, labels

ALICE = Actor("alice", "headset")


def created(stream: str, version: int = 1) -> NewEvent:
    return NewEvent(
        stream,
        StreamType.BEACON,
        version,
        EventType.BEACON_CREATED if version == 1 else EventType.BEACON_MOVED,
        {
            "position": {"x": float(version), "y": 0.0, "z": 0.0},
            "rotation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
            "label_id": None,
            **(
                {}
                if version == 1
                else {
                    "previous_position": {"x": float(version - 1), "y": 0.0, "z": 0.0},
                    "previous_rotation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
                    "previous_label_id": None,
                }
            ),
        },
    )


class RecorderContract:
    def make_store(self, request: pytest.FixtureRequest) -> EventStore:
        raise NotImplementedError

    @pytest.fixture
    def es(self, request):
        s = self.make_store(request)
        yield s
        s.dispose()

    def count(self, es) -> int:
        with es.read() as tx:
            return recorder.head(tx.conn)

    def test_appended_events_come_back_in_order_with_metadata(self, es):
        with es.write(ALICE, correlation_id="c-1") as tx:
            tx.record([created("b1")])
            tx.record([created("b1", 2), created("b2")])
        with es.read() as tx:
            got = recorder.read(tx.conn)
        assert [(e.seq, e.stream_id, e.version) for e in got] == [(1, "b1", 1), (2, "b1", 2), (3, "b2", 1)]
        assert all(e.meta.actor == ALICE and e.meta.correlation_id == "c-1" for e in got)
        assert got[0].meta.recorded_at.endswith("Z")

    def test_duplicate_stream_version_is_rejected_and_nothing_of_the_batch_stays(self, es):
        with es.write(ALICE) as tx:
            tx.record([created("b1")])
        with pytest.raises(ConcurrencyError):
            with es.write(ALICE) as tx:
                tx.record([created("b2")])  # would be fine alone
                tx.record([created("b1")])  # version 1 of b1 is taken
        with es.read() as tx:
            assert [e.stream_id for e in recorder.read(tx.conn)] == ["b1"]
            assert queries.get_beacon(tx.conn, "b2") is None  # the projection rolled back too

    def test_batch_is_atomic_when_the_caller_fails_mid_way(self, es):
        with pytest.raises(RuntimeError):
            with es.write(ALICE) as tx:
                tx.record([created("b1"), created("b2")])
                raise RuntimeError("crash between append and commit")
        assert self.count(es) == 0

    def test_global_order_is_commit_order_across_concurrent_writers(self, es):
        def writer(n: int):
            for i in range(25):
                with es.write(Actor(f"w{n}", "headset")) as tx:
                    tx.record([created(f"s{n}-{i}")])

        threads = [threading.Thread(target=writer, args=(n,)) for n in range(4)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        with es.read() as tx:
            seqs = [e.seq for e in recorder.read(tx.conn)]
        assert seqs == list(range(1, 101))  # gap-free and increasing: no lost or reordered appends

    def test_idempotent_append_records_once_and_returns_the_first_answer(self, es):
        with es.write(ALICE, idempotency_key="k1") as tx:
            assert tx.stored_answer("k1") is None
            tx.record([created("b1")])
            tx.store_answer("k1", "fp", 201, {"id": "b1"}, '"1"')
        with es.write(ALICE, idempotency_key="k1") as tx:
            prior = tx.stored_answer("k1")
        assert prior is not None and prior.body == {"id": "b1"} and prior.first_seq == prior.last_seq == 1
        assert self.count(es) == 1
        with es.write(Actor("bob", "headset"), idempotency_key="k1") as tx:
            assert tx.stored_answer("k1") is None  # keys belong to their actor

    def test_filters_and_pages(self, es):
        with es.write(ALICE) as tx:
            tx.record([created("b1"), created("b2")])
        with es.write(Actor("bob", "admin")) as tx:
            tx.record([created("b1", 2)])
        with es.read() as tx:
            assert [e.seq for e in recorder.read(tx.conn, actor="bob")] == [3]
            assert [e.seq for e in recorder.read(tx.conn, stream_id="b1")] == [1, 3]
            assert [e.seq for e in recorder.read(tx.conn, types=["BeaconMoved"])] == [3]
            assert [e.seq for e in recorder.read(tx.conn, after=1, limit=1)] == [2]
            assert [e.seq for e in recorder.iter_all(tx.conn, batch=2)] == [1, 2, 3]
            assert [e.seq for e in recorder.iter_all(tx.conn, until=2, batch=1)] == [1, 2]

    def test_events_table_refuses_a_second_row_for_the_same_stream_version(self, es):
        with es.write(ALICE) as tx:
            tx.record([created("b1")])
        with pytest.raises(IntegrityError):
            with es.write(ALICE) as tx:
                tx.conn.execute(
                    text(
                        "INSERT INTO events (stream_id, stream_type, version, type, schema_version, payload, "
                        "actor_name, actor_role, recorded_at) "
                        "VALUES ('b1','beacon',1,'BeaconMoved',1,:p,'x','admin','t')"
                    ),
                    {"p": json.dumps({})},
                )

    def test_a_reader_never_sees_a_later_seq_before_an_earlier_one(self, es):
        """Followers read "everything after my cursor": a gap that fills in later would be lost.
        The writers are separate stores, as separate server processes are."""
        stop, seen, problems = threading.Event(), [0], []

        def writer(k: int) -> None:
            # a store of its own, as another server process would have: only the database orders them
            own = EventStore(es.db)
            try:
                for i in range(25):
                    with own.write(ALICE) as tx:
                        tx.record([created(f"w{k}-{i}")])
            finally:
                own.dispose()

        def follower() -> None:
            while not stop.is_set():
                with es.read() as tx:
                    got = [e.seq for e in recorder.read(tx.conn, after=seen[0], limit=1000)]
                if got and got != list(range(seen[0] + 1, seen[0] + 1 + len(got))):
                    problems.append((seen[0], got[:10]))
                if got:
                    seen[0] = got[-1]

        threads = [threading.Thread(target=writer, args=(k,)) for k in range(6)]
        reader = threading.Thread(target=follower)
        reader.start()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        stop.set()
        reader.join()
        assert problems == [] and self.count(es) == 150

    def test_rebuild_equals_the_projections_after_a_random_history(self, es):
        from tests.store.test_rebuild_and_upcasting import random_history

        def rows() -> dict[str, list]:
            with es.read() as tx:
                return {
                    t.name: [tuple(r) for r in tx.conn.execute(select(t).order_by(t.c.id))] for t in (labels, beacons)
                }

        random_history(es, steps=300, seed=11)
        before = rows()
        assert before["labels"] and before["beacons"]
        with es.write(Actor("ops", "admin")) as tx:
            tx.conn.execute(beacons.delete())
            tx.conn.execute(labels.update().values(name="garbage"))
        with es.write(Actor("ops", "admin")) as tx:
            projector.rebuild(tx.conn)
        assert rows() == before

    def test_old_payload_versions_are_upcast_on_read_and_never_rewritten(self, es):
        old = {"position": [1.0, 0.0, 2.0], "yaw_deg": 90.0}  # BeaconCreated v1, the prototype's shape
        with es.write(ALICE) as tx:
            tx.conn.execute(
                events.insert().values(
                    stream_id="b-old",
                    stream_type="beacon",
                    version=1,
                    type="BeaconCreated",
                    schema_version=1,
                    payload=json.dumps(old),
                    actor_name="prototype",
                    actor_role="admin",
                    recorded_at="2025-06-01T12:00:00.000000Z",
                )
            )
        with es.read() as tx:
            [ev] = recorder.read(tx.conn)
            stored = tx.conn.execute(select(events.c.schema_version, events.c.payload)).one()
        assert ev.schema_version == 2 and ev.payload["position"] == {"x": 1.0, "y": 0.0, "z": 2.0}
        assert ev.payload["rotation"]["y"] == pytest.approx(2**-0.5)
        assert stored.schema_version == 1 and json.loads(stored.payload) == old


class TestSqliteRecorder(RecorderContract):
    def make_store(self, request: pytest.FixtureRequest) -> EventStore:
        db = request.getfixturevalue("tmp_path") / "contract.db"
        migrate.upgrade(db)
        return EventStore(db)

    def test_wal_and_full_sync_are_on(self, es):
        with es.read() as tx:
            assert tx.conn.exec_driver_sql("PRAGMA journal_mode").scalar() == "wal"
            assert tx.conn.exec_driver_sql("PRAGMA synchronous").scalar() == 2  # FULL


class TestPostgresRecorder(RecorderContract):
    def make_store(self, request: pytest.FixtureRequest) -> EventStore:
        url = request.getfixturevalue("pg_url")
        migrate.upgrade(url)
        return EventStore(url)

    def test_writers_hold_one_transaction_level_advisory_lock_and_readers_none(self, es):
        def advisory(conn) -> list:
            return conn.exec_driver_sql(
                "SELECT objid FROM pg_locks WHERE locktype = 'advisory' AND pid = pg_backend_pid()"
            ).all()

        with es.read() as tx:
            assert advisory(tx.conn) == []
            assert tx.conn.exec_driver_sql("SHOW transaction_isolation").scalar() == "repeatable read"
        with es.write(ALICE) as tx:
            [(objid,)] = advisory(tx.conn)
            assert objid == WRITE_LOCK_KEY & 0xFFFFFFFF
