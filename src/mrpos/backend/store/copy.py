"""``mrpos db copy``: a lab's whole history from one database into another (SQLite into
PostgreSQL, typically). The events are copied as stored — same seq, same payload versions, so
upcasting still happens on read — with the tokens and idempotency records; the projections are
then rebuilt from the copied log, and both sides are compared: counts and a SHA-256 of the log."""

from __future__ import annotations

import hashlib
import json
import time
from dataclasses import dataclass
from pathlib import Path

from sqlalchemy import Connection, Engine, Table, func, select, text

from ..domain.errors import Conflict
from . import migrate, projector
from .engine import make_engine
from .schema import beacons, events, idempotency_keys, labels, log, navigations, participant_keys, tokens

BATCH = 2000
COPIED = (log, events, tokens, idempotency_keys, participant_keys)
PROJECTED = (labels, beacons, navigations)


@dataclass(frozen=True)
class CopyReport:
    counts: dict[str, int]  # rows per table, equal on both sides
    checksum: str  # SHA-256 of the event log, equal on both sides
    seconds: float


def log_checksum(conn: Connection) -> str:
    """A digest of every event row, in seq order, column by column."""
    digest = hashlib.sha256()
    columns = [c for c in events.c]
    for rows in conn.execution_options(yield_per=BATCH).execute(select(*columns).order_by(events.c.seq)).partitions():
        for row in rows:
            digest.update(json.dumps(list(row), separators=(",", ":"), default=str).encode())
            digest.update(b"\n")
    return digest.hexdigest()


def _counts(conn: Connection) -> dict[str, int]:
    return {t.name: conn.execute(select(func.count()).select_from(t)).scalar_one() for t in COPIED + PROJECTED}


def _copy_table(source: Connection, target: Connection, table: Table) -> None:
    order = list(table.primary_key.columns)
    result = source.execution_options(yield_per=BATCH).execute(select(table).order_by(*order))
    for rows in result.mappings().partitions():
        target.execute(table.insert(), [dict(r) for r in rows])


def copy_database(source_db: Path | str, target_db: Path | str) -> CopyReport:
    """Copy ``source_db`` into ``target_db``, which must hold no events (it is migrated first)."""
    started = time.perf_counter()
    migrate.ensure_current(source_db)
    migrate.upgrade(target_db)
    source, target = make_engine(source_db), make_engine(target_db)
    try:
        with source.connect() as src, src.begin():
            with target.connect() as dst_conn:
                # the target's write lock (advisory on PostgreSQL, BEGIN IMMEDIATE on SQLite)
                dst = dst_conn.execution_options(mrpos_begin="IMMEDIATE")
                with dst.begin():
                    if dst.execute(select(func.count()).select_from(events)).scalar_one():
                        raise Conflict(f"{target_db} already holds events; copy into an empty database")
                    # e.g. a token made before the copy; and the target's own log id: a copy is
                    # the source's log, so followers' cursors stay good on it
                    for table in (log, tokens, idempotency_keys):
                        dst.execute(table.delete())
                    for table in COPIED:
                        _copy_table(src, dst, table)
                    if dst.dialect.name == "postgresql":  # the next append continues after the copied seqs
                        dst.execute(
                            text(
                                "SELECT setval(pg_get_serial_sequence('events', 'seq'), "
                                "GREATEST((SELECT max(seq) FROM events), 1), (SELECT count(*) > 0 FROM events))"
                            )
                        )
                    projector.rebuild(dst)
            want_counts, want_sum = _counts(src), log_checksum(src)
        return _verified(target, want_counts, want_sum, time.perf_counter() - started)
    finally:
        source.dispose()
        target.dispose()


def _verified(target: Engine, counts: dict[str, int], checksum: str, seconds: float) -> CopyReport:
    with target.connect() as conn, conn.begin():
        got_counts, got_sum = _counts(conn), log_checksum(conn)
    if got_counts != counts or got_sum != checksum:
        raise RuntimeError(f"the copy differs from its source: {got_counts} vs {counts}, log {got_sum} vs {checksum}")
    return CopyReport(counts, checksum, seconds)
