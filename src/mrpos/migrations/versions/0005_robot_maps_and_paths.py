"""Robot maps and planned paths in the database, so that every replica serves them the same.

Revision ID: 0005
Revises: 0004
Create Date: 2026-12-17

Like poses they are not history: each robot's row is replaced when its map changes or its plan
does (at most 2 Hz). On PostgreSQL both tables are UNLOGGED: after a crash they are empty until
the daemons report again (a daemon re-sends its map when the backend's digest differs). A single
SQLite server keeps them in memory and leaves these tables empty.
"""

import sqlalchemy as sa
from alembic import op

revision = "0005"
down_revision = "0004"
branch_labels = None
depends_on = None


def upgrade() -> None:
    unlogged = ["UNLOGGED"] if op.get_bind().dialect.name == "postgresql" else []
    op.create_table(
        "robot_maps",
        sa.Column("robot_id", sa.Text(), primary_key=True),
        sa.Column("digest", sa.Text(), nullable=False),
        sa.Column("meta", sa.Text(), nullable=False),
        sa.Column("data", sa.Text(), nullable=False),
        sa.Column("reported_at", sa.Float(), nullable=False),
        prefixes=unlogged,
    )
    op.create_table(
        "robot_paths",
        sa.Column("robot_id", sa.Text(), primary_key=True),
        sa.Column("body", sa.Text(), nullable=False),
        sa.Column("reported_at", sa.Float(), nullable=False),
        prefixes=unlogged,
    )


def downgrade() -> None:
    op.drop_table("robot_paths")
    op.drop_table("robot_maps")
