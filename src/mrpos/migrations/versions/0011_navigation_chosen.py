"""Navigations: how the server chose the robot where a Go or route named none.

Revision ID: 0011
Revises: 0010
Create Date: 2026-12-24

Navigations projected before this revision say nothing of it (NULL).
"""

import sqlalchemy as sa
from alembic import op

revision = "0011"
down_revision = "0010"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("navigations") as batch:
        batch.add_column(sa.Column("chosen", sa.Text(), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("navigations") as batch:
        batch.drop_column("chosen")
