"""One place to open transactions: events, projections and idempotency records commit together."""

from __future__ import annotations

import functools
import json
import threading
import uuid
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import TypeVar, cast

from sqlalchemy import Connection, Engine, select
from sqlalchemy.exc import OperationalError

from ..domain.events import Actor, EventMeta, NewEvent, RecordedEvent
from ..domain.state import Audited, State
from . import projector, recorder
from .changes import ChangeCounter
from .engine import NOWAIT, is_postgres, make_engine
from .notify import CHANNEL
from .schema import idempotency_keys


def utc_now() -> str:
    return datetime.now(UTC).isoformat(timespec="microseconds").replace("+00:00", "Z")


@dataclass(frozen=True)
class StoredAnswer:
    """What the first request with an idempotency key was answered; a retry gets the same."""

    fingerprint: str
    status_code: int
    body: object
    etag: str | None
    first_seq: int | None
    last_seq: int | None


S = TypeVar("S", bound=Audited)


@dataclass
class Tx:
    """A transaction on the store. Reads see one consistent snapshot; writes record atomically."""

    conn: Connection
    actor: Actor | None = None
    correlation_id: str | None = None
    idempotency_key: str | None = None
    recorded: list[RecordedEvent] = field(default_factory=list)

    def record(self, new: Sequence[NewEvent]) -> list[State]:
        """Append ``new`` and update the projections; returns the new state of each stream touched."""
        if not new:
            return []
        if self.actor is None:
            raise RuntimeError("read transactions cannot record events")
        meta = EventMeta(
            actor=self.actor,
            recorded_at=utc_now(),
            correlation_id=self.correlation_id,
            idempotency_key=self.idempotency_key,
        )
        events = recorder.append(self.conn, new, meta)
        self.recorded.extend(events)
        return projector.project(self.conn, events)

    def record_as(self, kind: type[S], new: Sequence[NewEvent]) -> list[S]:
        """``record`` for events on streams of one kind: their new states, typed as that kind."""
        states = self.record(new)
        if not all(isinstance(s, kind) for s in states):
            raise TypeError(f"recorded events that are not all about a {kind.__name__}")
        return cast(list[S], states)

    def stored_answer(self, key: str) -> StoredAnswer | None:
        assert self.actor is not None
        r = self.conn.execute(
            select(idempotency_keys).where(
                idempotency_keys.c.actor_name == self.actor.name, idempotency_keys.c.key == key
            )
        ).first()
        if r is None:
            return None
        return StoredAnswer(r.fingerprint, r.status_code, json.loads(r.response_body), r.etag, r.first_seq, r.last_seq)

    def store_answer(self, key: str, fingerprint: str, status_code: int, body: object, etag: str | None) -> None:
        assert self.actor is not None
        self.conn.execute(
            idempotency_keys.insert().values(
                actor_name=self.actor.name,
                key=key,
                fingerprint=fingerprint,
                first_seq=self.recorded[0].seq if self.recorded else None,
                last_seq=self.recorded[-1].seq if self.recorded else None,
                status_code=status_code,
                response_body=json.dumps(body, separators=(",", ":")),
                etag=etag,
                recorded_at=utc_now(),
            )
        )


class FairLock:
    """A mutex handed to waiters in the order they asked for it.

    SQLite's busy handler makes a writer that finds the lock taken sleep, for longer each time,
    and lets whoever tries at the right moment win: under 20 concurrent writers some waited
    seconds while the median was 13 ms. Queuing this process's writers here, first come first
    served, leaves SQLite's lock to be contended only by other processes.
    """

    def __init__(self) -> None:
        self._mutex = threading.Lock()
        self._waiting: deque[threading.Event] = deque()
        self._held = False

    def try_acquire(self) -> bool:
        """Take the lock if nobody holds it (then nobody waits for it either); never blocks."""
        with self._mutex:
            if self._held:
                return False
            self._held = True
            return True

    def acquire(self) -> None:
        with self._mutex:
            if not self._held:
                self._held = True
                return
            turn = threading.Event()
            self._waiting.append(turn)
        turn.wait()  # release() hands the lock over: it stays held

    def release(self) -> None:
        with self._mutex:
            if self._waiting:
                self._waiting.popleft().set()
            else:
                self._held = False


class WouldWait(Exception):
    """The write lock is held by another writer; this write was not started."""


@contextmanager
def _busy_is_would_wait() -> Iterator[None]:
    try:
        yield
    except OperationalError as e:
        if getattr(e.orig, "sqlite_errorname", None) == "SQLITE_BUSY":
            raise WouldWait from e
        raise


class EventStore:
    """The event store of one database: a SQLite file or a PostgreSQL database."""

    def __init__(self, db: Path | str, engine: Engine | None = None):
        """``db``: a SQLite file, or a ``postgresql://`` URL."""
        self.db = db
        self.engine = engine or make_engine(db)
        self.postgres = is_postgres(db)
        self.origin = uuid.uuid4().hex  # names this store's notifications: it hears its own commits directly
        self._read_options = {"isolation_level": "REPEATABLE READ"} if self.postgres else {}
        self._listeners: list[Callable[[list[RecordedEvent]], None]] = []
        self._writers = FairLock()
        self.changes = None if self.postgres else ChangeCounter(db)

    @functools.cached_property
    def log_id(self) -> str:
        """The id of the log this database holds; it never changes while the database exists."""
        with self.read() as tx:
            return recorder.log_id(tx.conn)

    def on_commit(self, listener: Callable[[list[RecordedEvent]], None]) -> None:
        """Call ``listener`` with the events of each write transaction, after it commits."""
        self._listeners.append(listener)

    @contextmanager
    def read(self) -> Iterator[Tx]:
        with self.engine.connect() as conn:
            conn = conn.execution_options(**self._read_options)
            with conn.begin():
                yield Tx(conn)

    @contextmanager
    def write(
        self,
        actor: Actor,
        *,
        correlation_id: str | None = None,
        idempotency_key: str | None = None,
        wait: bool = True,
    ) -> Iterator[Tx]:
        """A write transaction holding SQLite's write lock from its first statement to commit.

        ``wait=False``: raise ``WouldWait`` instead of waiting for the lock (always, on PostgreSQL,
        where taking it is a round trip to the server), before anything is done.
        """
        if wait:
            self._writers.acquire()
        elif self.postgres or not self._writers.try_acquire():
            raise WouldWait
        try:
            with self.engine.connect() as conn:
                conn = conn.execution_options(mrpos_begin="IMMEDIATE" if wait else NOWAIT)
                with _busy_is_would_wait():
                    begun = conn.begin()
                with begun:
                    # Every write gets a correlation id: it groups one request's events for undo.
                    tx = Tx(conn, actor, correlation_id or str(uuid.uuid4()), idempotency_key)
                    yield tx
                    if self.postgres and tx.recorded:  # delivered to every listener at commit
                        conn.exec_driver_sql(f"SELECT pg_notify('{CHANNEL}', '{self.origin}:{tx.recorded[-1].seq}')")
        finally:
            self._writers.release()
        if tx.recorded:
            for listener in self._listeners:
                listener(tx.recorded)

    def scrub(self) -> None:
        """After a deletion that must leave no trace (a participant's key): SQLite folds its WAL
        into the file (the deleted pages' old images live in the WAL until then) and truncates
        it; PostgreSQL vacuums the tables such deletions touch."""
        with self.engine.connect() as conn:
            if self.postgres:
                conn.execution_options(isolation_level="AUTOCOMMIT").exec_driver_sql(
                    "VACUUM participant_keys, idempotency_keys"
                )
            else:
                conn.exec_driver_sql("PRAGMA wal_checkpoint(TRUNCATE)")

    def dispose(self) -> None:
        if self.changes is not None:
            self.changes.close()
        self.engine.dispose()
