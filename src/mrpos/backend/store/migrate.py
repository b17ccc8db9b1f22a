"""Schema versioning through Alembic, for the CLI and for the server's start-up check."""

from __future__ import annotations

from pathlib import Path

from alembic import command
from alembic.config import Config
from alembic.runtime.migration import MigrationContext
from alembic.script import ScriptDirectory
from sqlalchemy import create_engine, inspect, pool

from mrpos import migrations

from .engine import database_url, is_postgres


class SchemaOutOfDate(RuntimeError):
    """The database exists but is not at the schema this code needs."""


def alembic_config(db: Path | str | None = None) -> Config:
    cfg = Config()
    cfg.set_main_option("script_location", str(Path(migrations.__file__).parent))
    if db is not None:
        # ConfigParser would read "%" in a URL (an escaped password) as interpolation
        cfg.set_main_option("sqlalchemy.url", database_url(db).replace("%", "%%"))
    return cfg


def head_revision() -> str:
    head = ScriptDirectory.from_config(alembic_config()).get_current_head()
    if head is None:
        raise RuntimeError("the migrations have no head revision")
    return head


def current_revision(db: Path | str) -> str | None:
    engine = create_engine(database_url(db), poolclass=pool.NullPool)
    try:
        with engine.connect() as conn:
            return MigrationContext.configure(conn).get_current_revision()
    finally:
        engine.dispose()


def _is_empty(db: Path | str) -> bool:
    if not is_postgres(db) and (not Path(db).exists() or Path(db).stat().st_size == 0):
        return True
    engine = create_engine(database_url(db), poolclass=pool.NullPool)
    try:
        with engine.connect() as conn:
            return not inspect(conn).get_table_names()
    finally:
        engine.dispose()


# Replicas that start together (each runs `mrpos db upgrade` first) migrate one after the other.
MIGRATION_LOCK_KEY = 0x6D72706F7375  # "mrposu"


def upgrade(db: Path | str, revision: str = "head") -> None:
    if not is_postgres(db):
        Path(db).parent.mkdir(parents=True, exist_ok=True)
        command.upgrade(alembic_config(db), revision)
        return
    engine = create_engine(database_url(db), poolclass=pool.NullPool)
    try:
        with engine.begin() as conn:
            conn.exec_driver_sql(f"SELECT pg_advisory_xact_lock({MIGRATION_LOCK_KEY})")
            cfg = alembic_config(db)
            cfg.attributes["connection"] = conn  # migrations/env.py runs on it, inside the lock
            command.upgrade(cfg, revision)
    finally:
        engine.dispose()


def downgrade(db: Path | str, revision: str = "base") -> None:
    command.downgrade(alembic_config(db), revision)


def ensure_current(db: Path | str) -> None:
    """Upgrade a new or empty database; refuse one that holds data at another schema version."""
    if _is_empty(db):
        upgrade(db)
        return
    current, head = current_revision(db), head_revision()
    if current != head:
        raise SchemaOutOfDate(
            f"database {db} is at schema revision {current or 'none'}, this version of mrpos needs {head}; "
            f"back it up, then run: mrpos --db {db} db upgrade"
        )
