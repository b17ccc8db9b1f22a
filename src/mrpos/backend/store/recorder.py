"""The event log on SQLite: append (atomic, optimistic per stream) and read (upcast)."""

from __future__ import annotations

import json
from collections.abc import Iterator, Sequence

from sqlalchemy import Connection, func, select
from sqlalchemy.exc import IntegrityError

from ..domain.errors import ConcurrencyError
from ..domain.events import Actor, EventMeta, EventType, NewEvent, RecordedEvent, StreamType
from ..domain.upcasting import upcast
from .rows import DbRow
from .schema import events, log

_COLUMNS = (
    events.c.seq,
    events.c.stream_id,
    events.c.stream_type,
    events.c.version,
    events.c.type,
    events.c.schema_version,
    events.c.payload,
    events.c.actor_name,
    events.c.actor_role,
    events.c.correlation_id,
    events.c.idempotency_key,
    events.c.undoes_seq,
    events.c.recorded_at,
)


# Built once: a statement with its values bound per call compiles once and is served from cache.
_INSERT = events.insert()


def _from_row(row: DbRow) -> RecordedEvent:
    schema_version, payload = upcast(row.type, row.schema_version, json.loads(row.payload))
    return RecordedEvent(
        seq=row.seq,
        stream_id=row.stream_id,
        stream_type=StreamType(row.stream_type),
        version=row.version,
        type=EventType(row.type),
        schema_version=schema_version,
        payload=payload,
        meta=EventMeta(
            actor=Actor(row.actor_name, row.actor_role),
            recorded_at=row.recorded_at,
            correlation_id=row.correlation_id,
            idempotency_key=row.idempotency_key,
            undoes_seq=row.undoes_seq,
        ),
    )


def append(conn: Connection, new: Sequence[NewEvent], meta: EventMeta) -> list[RecordedEvent]:
    """Append ``new`` inside the caller's write transaction; all or none of them are recorded.

    A (stream, version) that is already taken means another writer got there first: the whole
    transaction must then be rolled back, which the caller's context manager does on the raise.
    """
    recorded: list[RecordedEvent] = []
    for ev in new:
        values = {
            "stream_id": ev.stream_id,
            "stream_type": ev.stream_type.value,
            "version": ev.version,
            "type": ev.type.value,
            "schema_version": ev.schema_version,
            "payload": json.dumps(ev.payload, separators=(",", ":")),
            "actor_name": meta.actor.name,
            "actor_role": meta.actor.role,
            "correlation_id": meta.correlation_id,
            "idempotency_key": meta.idempotency_key,
            "undoes_seq": ev.undoes_seq,
            "recorded_at": meta.recorded_at,
        }
        try:
            key = conn.execute(_INSERT, values).inserted_primary_key
            assert key is not None
            seq = key[0]
        except IntegrityError as exc:
            raise ConcurrencyError(
                f"stream {ev.stream_id} already has version {ev.version}: another change was recorded first",
                stream_id=ev.stream_id,
            ) from exc
        recorded.append(
            RecordedEvent(
                seq=seq,
                stream_id=ev.stream_id,
                stream_type=ev.stream_type,
                version=ev.version,
                type=ev.type,
                schema_version=ev.schema_version,
                payload=ev.payload,
                meta=EventMeta(
                    actor=meta.actor,
                    recorded_at=meta.recorded_at,
                    correlation_id=meta.correlation_id,
                    idempotency_key=meta.idempotency_key,
                    undoes_seq=ev.undoes_seq,
                ),
            )
        )
    return recorded


def read(
    conn: Connection,
    *,
    after: int = 0,
    limit: int | None = None,
    until: int | None = None,
    stream_id: str | None = None,
    types: Sequence[str] | None = None,
    actor: str | None = None,
    correlation_id: str | None = None,
    descending: bool = False,
    stream_ids: Sequence[str] | None = None,
) -> list[RecordedEvent]:
    q = select(*_COLUMNS).where(events.c.seq > after)
    if until is not None:
        q = q.where(events.c.seq <= until)
    if stream_id is not None:
        q = q.where(events.c.stream_id == stream_id)
    if stream_ids is not None:
        q = q.where(events.c.stream_id.in_(list(stream_ids)))
    if types:
        q = q.where(events.c.type.in_(list(types)))
    if actor is not None:
        q = q.where(events.c.actor_name == actor)
    if correlation_id is not None:
        q = q.where(events.c.correlation_id == correlation_id)
    q = q.order_by(events.c.seq.desc() if descending else events.c.seq)
    if limit is not None:
        q = q.limit(limit)
    return [_from_row(r) for r in conn.execute(q)]


def iter_all(conn: Connection, *, until: int | None = None, batch: int = 5000) -> Iterator[RecordedEvent]:
    """Every event in order, read in pages so a long log never sits in memory twice."""
    after = 0
    while True:
        page = read(conn, after=after, limit=batch, until=until)
        yield from page
        if len(page) < batch:
            return
        after = page[-1].seq


def get(conn: Connection, seq: int) -> RecordedEvent | None:
    row = conn.execute(select(*_COLUMNS).where(events.c.seq == seq)).first()
    return _from_row(row) if row else None


def undo_of(conn: Connection, seq: int) -> RecordedEvent | None:
    """The event that took ``seq`` back, if any."""
    row = conn.execute(select(*_COLUMNS).where(events.c.undoes_seq == seq)).first()
    return _from_row(row) if row else None


def log_id(conn: Connection) -> str:
    """The id of the log this database holds (schema.LogRow)."""
    found: str = conn.execute(select(log.c.id)).scalar_one()
    return found


def head(conn: Connection) -> int:
    found: int = conn.execute(select(func.coalesce(func.max(events.c.seq), 0))).scalar_one()
    return found
