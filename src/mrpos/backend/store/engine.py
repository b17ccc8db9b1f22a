"""Connections tuned for an event log, on SQLite (a file: WAL, full fsync on commit, one writer at
a time) or PostgreSQL (a ``postgresql://`` URL: one writer at a time by an advisory lock)."""

from __future__ import annotations

import sqlite3
import time
from pathlib import Path
from typing import Any

from sqlalchemy import Connection, Engine, create_engine, event

# A writer waits this long for the lock before giving up; appends are short, so this is generous.
BUSY_TIMEOUT_S = 30.0


# ``mrpos_begin`` for a write that takes SQLite's write lock only if it is free this instant.
NOWAIT = "IMMEDIATE NOWAIT"

# The key of the transaction-level advisory lock every PostgreSQL write transaction takes first.
WRITE_LOCK_KEY = 0x6D72706F73  # "mrpos"


def sqlite_url(path: Path | str) -> str:
    return f"sqlite:///{Path(path)}"


def parse_db(text: str) -> Path | str:
    """What a person writes for a database: a file path, ``sqlite:///path``, or a PostgreSQL URL."""
    if text.startswith("sqlite:///"):
        return Path(text.removeprefix("sqlite:///")).expanduser()
    if "://" in text:
        return text
    return Path(text).expanduser()


def database_url(db: Path | str) -> str:
    """A file path is a SQLite database; ``postgresql://...`` is used with the psycopg 3 driver."""
    text = str(db)
    if text.startswith(("postgresql://", "postgres://")):
        return "postgresql+psycopg://" + text.split("://", 1)[1]
    if "://" in text:
        return text
    return sqlite_url(db)


def is_postgres(db: Path | str) -> bool:
    return database_url(db).startswith("postgresql")


def make_engine(db: Path | str, *, pool_size: int = 8, max_overflow: int = 56) -> Engine:
    if is_postgres(db):
        return _postgres_engine(database_url(db), pool_size, max_overflow)
    return _sqlite_engine(db, pool_size, max_overflow)


def _postgres_engine(url: str, pool_size: int, max_overflow: int) -> Engine:
    """Writers take one transaction-level advisory lock before anything else and keep it to
    commit. Sequence numbers are drawn inside the lock, so they are handed out in commit order:
    a reader can never see seq N+1 committed while N is still to come (with concurrent writers
    and no lock, a later-drawn number may commit first). Readers take no lock; a read
    transaction is REPEATABLE READ, one snapshot for all its queries."""
    engine = create_engine(url, pool_size=pool_size, max_overflow=max_overflow, pool_pre_ping=True)

    @event.listens_for(engine, "begin")
    def _begin(conn: Connection) -> None:
        if conn.get_execution_options().get("mrpos_begin") == "IMMEDIATE":
            conn.exec_driver_sql(f"SELECT pg_advisory_xact_lock({WRITE_LOCK_KEY})")

    return engine


def _ensure_wal(cur: sqlite3.Cursor) -> None:
    """Put the file in WAL mode, once: the mode is kept in the file.

    Setting it again on every connection asks for a lock SQLite may refuse at once, without its
    busy handler. Asking for the mode before the connection has read the file's header can answer
    the default ("delete") while another connection holds the file (seen in CI, 6 writers
    opening at once), so the header is read first, under the busy handler; a refusal that still
    comes is retried until the busy timeout, as any other lock wait.
    """
    deadline = time.monotonic() + BUSY_TIMEOUT_S
    while True:
        try:
            cur.execute("PRAGMA schema_version").fetchone()
            if cur.execute("PRAGMA journal_mode").fetchone()[0].lower() != "wal":
                cur.execute("PRAGMA journal_mode=WAL")
            return
        except sqlite3.OperationalError as e:
            if "locked" not in str(e) or time.monotonic() > deadline:
                raise
            time.sleep(0.02)


def _sqlite_engine(path: Path | str, pool_size: int, max_overflow: int) -> Engine:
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
    def _configure(dbapi_conn: Any, _record: Any) -> None:  # sqlite3's or psycopg's connection: the DBAPI is untyped
        dbapi_conn.isolation_level = None
        cur = dbapi_conn.cursor()
        _ensure_wal(cur)
        # FULL: the WAL is fsynced at every commit, so an acknowledged write survives a crash of
        # the process (kill -9) and of the machine (power loss) too; NORMAL would only cover the former.
        cur.execute("PRAGMA synchronous=FULL")
        cur.execute("PRAGMA foreign_keys=ON")
        # a deleted row's bytes are overwritten, not left in a free page: a participant's
        # destroyed key (participant_keys.py) is then gone from the file, not only unlisted
        cur.execute("PRAGMA secure_delete=ON")
        cur.close()

    @event.listens_for(engine, "begin")
    def _begin(conn: Connection) -> None:
        mode = conn.get_execution_options().get("mrpos_begin", "DEFERRED")
        if mode != NOWAIT:
            conn.exec_driver_sql(f"BEGIN {mode}")
            return
        # The write lock now or SQLITE_BUSY now: the caller must not wait (it is the event loop).
        conn.exec_driver_sql("PRAGMA busy_timeout = 0")
        try:
            conn.exec_driver_sql("BEGIN IMMEDIATE")
        finally:
            conn.exec_driver_sql(f"PRAGMA busy_timeout = {int(BUSY_TIMEOUT_S * 1000)}")

    return engine
