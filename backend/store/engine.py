"""SQLite connections tuned for an event log: WAL, full fsync on commit, one writer at a time."""

from __future__ import annotations

from pathlib import Path

from sqlalchemy import Engine, create_engine, event

# A writer waits this long for the lock before giving up; appends are short, so this is generous.
BUSY_TIMEOUT_S = 30.0


def sqlite_url(path: Path | str) -> str:
    return f"sqlite:///{Path(path)}"


def make_engine(path: Path | str, *, pool_size: int = 8, max_overflow: int = 56) -> Engine:
    """An engine whose transactions are real SQLite transactions.

    pysqlite's own transaction handling defers BEGIN and cannot take the write lock up front, so
    the driver is put in autocommit mode and BEGIN is issued here: ``BEGIN IMMEDIATE`` for writes
    (no lock-upgrade deadlocks between writers), plain ``BEGIN`` for consistent multi-query reads.
    """
    engine = create_engine(
        sqlite_url(path),
        connect_args={"check_same_thread": False, "timeout": BUSY_TIMEOUT_S},
        pool_size=pool_size,
        max_overflow=max_overflow,
    )

    @event.listens_for(engine, "connect")
    def _configure(dbapi_conn, _record):
        dbapi_conn.isolation_level = None
        cur = dbapi_conn.cursor()
        cur.execute("PRAGMA journal_mode=WAL")
        # FULL: the WAL is fsynced at every commit, so an acknowledged write survives a crash of
        # the process (kill -9) and of the machine (power loss) too; NORMAL would only cover the former.
        cur.execute("PRAGMA synchronous=FULL")
        cur.execute("PRAGMA foreign_keys=ON")
        cur.close()

    @event.listens_for(engine, "begin")
    def _begin(conn):
        mode = conn.get_execution_options().get("mrpos_begin", "DEFERRED")
        conn.exec_driver_sql(f"BEGIN {mode}")

    return engine
