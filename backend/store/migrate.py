"""Schema versioning through Alembic, for the CLI and for the server's start-up check."""

from __future__ import annotations

from pathlib import Path

from alembic import command
from alembic.config import Config
from alembic.runtime.migration import MigrationContext
from alembic.script import ScriptDirectory
from sqlalchemy import create_engine, inspect, pool

from mrpos import migrations

from .engine import sqlite_url


class SchemaOutOfDate(RuntimeError):
    """The database exists but is not at the schema this code needs."""


def alembic_config(db: Path | None = None) -> Config:
    cfg = Config()
    cfg.set_main_option("script_location", str(Path(migrations.__file__).parent))
    if db is not None:
        cfg.set_main_option("sqlalchemy.url", sqlite_url(db))
    return cfg


def head_revision() -> str:
    head = ScriptDirectory.from_config(alembic_config()).get_current_head()
    if head is None:
        raise RuntimeError("the migrations have no head revision")
    return head


def current_revision(db: Path) -> str | None:
    engine = create_engine(sqlite_url(db), poolclass=pool.NullPool)
    try:
        with engine.connect() as conn:
            return MigrationContext.configure(conn).get_current_revision()
    finally:
        engine.dispose()


def _is_empty(db: Path) -> bool:
    if not db.exists() or db.stat().st_size == 0:
        return True
    engine = create_engine(sqlite_url(db), poolclass=pool.NullPool)
    try:
        with engine.connect() as conn:
            return not inspect(conn).get_table_names()
    finally:
        engine.dispose()


def upgrade(db: Path, revision: str = "head") -> None:
    db.parent.mkdir(parents=True, exist_ok=True)
    command.upgrade(alembic_config(db), revision)


def downgrade(db: Path, revision: str = "base") -> None:
    command.downgrade(alembic_config(db), revision)


def ensure_current(db: Path) -> None:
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
