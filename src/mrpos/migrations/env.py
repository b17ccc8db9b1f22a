"""Alembic environment: runs on a connection handed in by ``mrpos.backend.store.migrate``, or on the URL."""

from alembic import context
from sqlalchemy import create_engine, pool

from mrpos.backend.store.schema import metadata

config = context.config


def run_migrations(connection) -> None:
    # render_as_batch: SQLite cannot ALTER most things, so later migrations copy-and-move tables.
    context.configure(connection=connection, target_metadata=metadata, render_as_batch=True)
    with context.begin_transaction():
        context.run_migrations()


connection = config.attributes.get("connection")
if connection is not None:
    run_migrations(connection)
else:
    engine = create_engine(config.get_main_option("sqlalchemy.url"), poolclass=pool.NullPool)
    with engine.connect() as conn:
        run_migrations(conn)
