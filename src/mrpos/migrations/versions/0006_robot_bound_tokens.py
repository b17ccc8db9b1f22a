"""A daemon token may be bound to one robot: what it reports is about that robot only.

Revision ID: 0006
Revises: 0005
Create Date: 2026-12-17

Tokens made before this stay unbound (a fleet daemon may speak for several robots).
"""

import sqlalchemy as sa
from alembic import op

revision = "0006"
down_revision = "0005"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("tokens") as batch:
        batch.add_column(sa.Column("robot_id", sa.Text(), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("tokens") as batch:
        batch.drop_column("robot_id")
