import sqlite3
import subprocess
import sys

from alembic import command
from alembic.autogenerate import compare_metadata
from alembic.runtime.migration import MigrationContext
from sqlalchemy import create_engine

from mrpos.backend.store import migrate
from mrpos.backend.store.engine import sqlite_url
from mrpos.backend.store.schema import metadata
from tests.support.corpus import REPO

TABLES = {
    "log",
    "events",
    "labels",
    "beacons",
    "navigations",
    "tokens",
    "idempotency_keys",
    "robot_poses",
    "robot_maps",
    "robot_paths",
    "robot_conditions",
    "studies",
    "trials",
    "participant_keys",
}


def tables(db) -> set[str]:
    with sqlite3.connect(db) as c:
        return {r[0] for r in c.execute("SELECT name FROM sqlite_master WHERE type='table'")} - {"sqlite_sequence"}


def test_upgrade_from_empty_to_head_then_downgrade_to_base(tmp_path):
    db = tmp_path / "m.db"
    migrate.upgrade(db)
    assert tables(db) == TABLES | {"alembic_version"}
    assert migrate.current_revision(db) == migrate.head_revision()
    migrate.downgrade(db, "base")
    assert tables(db) == {"alembic_version"}
    assert migrate.current_revision(db) is None
    migrate.upgrade(db)
    assert tables(db) == TABLES | {"alembic_version"}


def test_migrations_build_exactly_the_schema_the_code_declares(tmp_path):
    db = tmp_path / "m.db"
    migrate.upgrade(db)
    engine = create_engine(sqlite_url(db))
    with engine.connect() as conn:
        diff = compare_metadata(MigrationContext.configure(conn), metadata)
    assert diff == []


def test_empty_database_is_upgraded_and_out_of_date_one_refused_with_the_fix(tmp_path):
    db = tmp_path / "m.db"
    migrate.ensure_current(db)  # new file: created at head
    assert migrate.current_revision(db) == migrate.head_revision()
    command.stamp(migrate.alembic_config(db), "base")  # data from before any known revision
    proc = subprocess.run(
        [sys.executable, "-m", "mrpos.backend.cli", "--db", str(db), "serve"],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode != 0
    assert f"mrpos --db {db} db upgrade" in proc.stderr
