"""Trials: whether one is a practice round, and the beacons its start cleared from the room.

Revision ID: 0010
Revises: 0009
Create Date: 2026-12-24

Trials projected before this revision were scored trials that cleared nothing.
"""

import sqlalchemy as sa
from alembic import op

revision = "0010"
down_revision = "0009"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("trials") as batch:
        batch.add_column(sa.Column("practice", sa.Boolean(), nullable=False, server_default=sa.false()))
        batch.add_column(sa.Column("cleared", sa.Text(), nullable=False, server_default="[]"))


def downgrade() -> None:
    with op.batch_alter_table("trials") as batch:
        batch.drop_column("cleared")
        batch.drop_column("practice")
