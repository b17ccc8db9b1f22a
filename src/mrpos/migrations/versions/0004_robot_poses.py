"""Robot poses in the database, so that every replica answers GET /v1/robots the same.

Revision ID: 0004
Revises: 0003
Create Date: 2026-12-13

Poses are not history: each robot's row is replaced at up to 5 Hz. On PostgreSQL the table is
UNLOGGED (no WAL, so no fsync per pose; after a crash it is empty until the daemons report again).
A single SQLite server keeps poses in memory and leaves this table empty.
"""

import sqlalchemy as sa
from alembic import op

revision = "0004"
down_revision = "0003"
branch_labels = None
depends_on = None


def upgrade() -> None:
    unlogged = ["UNLOGGED"] if op.get_bind().dialect.name == "postgresql" else []
    op.create_table(
        "robot_poses",
        sa.Column("robot_id", sa.Text(), primary_key=True),
        sa.Column("x", sa.Float(), nullable=False),
        sa.Column("y", sa.Float(), nullable=False),
        sa.Column("z", sa.Float(), nullable=False),
        sa.Column("qx", sa.Float(), nullable=False),
        sa.Column("qy", sa.Float(), nullable=False),
        sa.Column("qz", sa.Float(), nullable=False),
        sa.Column("qw", sa.Float(), nullable=False),
        sa.Column("reported_at", sa.Float(), nullable=False),
        prefixes=unlogged,
    )


def downgrade() -> None:
    op.drop_table("robot_poses")
