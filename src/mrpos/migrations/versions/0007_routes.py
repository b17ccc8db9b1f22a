"""Routes: a navigation may go through several beacons in order.

Revision ID: 0007
Revises: 0006
Create Date: 2026-12-17

Navigations made before this went to one beacon; their ``waypoints`` stay NULL (none).
"""

import sqlalchemy as sa
from alembic import op

revision = "0007"
down_revision = "0006"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("navigations") as batch:
        batch.add_column(sa.Column("waypoints", sa.Text(), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("navigations") as batch:
        batch.drop_column("waypoints")
