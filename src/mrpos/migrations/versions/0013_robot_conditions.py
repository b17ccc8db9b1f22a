"""Robots' conditions: localised, Nav2 ready, battery, charging, docked — the latest per robot.

Revision ID: 0013
Revises: 0012
Create Date: 2026-12-24

Not history, as the poses, maps and paths beside it: the latest report per robot, which replicas
share. A robot that is not localised has no pose, so its condition is kept on its own.
"""

import sqlalchemy as sa
from alembic import op

revision = "0013"
down_revision = "0012"
branch_labels = None
depends_on = None


def upgrade() -> None:
    # as robot_poses: unlogged on PostgreSQL, since a crash loses only what the next report replaces
    unlogged = ["UNLOGGED"] if op.get_bind().dialect.name == "postgresql" else []
    op.create_table(
        "robot_conditions",
        sa.Column("robot_id", sa.Text(), primary_key=True),
        sa.Column("body", sa.Text(), nullable=False),
        sa.Column("reported_at", sa.Float(), nullable=False),
        prefixes=unlogged,
    )


def downgrade() -> None:
    op.drop_table("robot_conditions")
