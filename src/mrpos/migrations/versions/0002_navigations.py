"""Navigation projection: Go requests and what the robot side reported.

Revision ID: 0002
Revises: 0001
Create Date: 2026-12-13
"""

import sqlalchemy as sa
from alembic import op

revision = "0002"
down_revision = "0001"
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table(
        "navigations",
        sa.Column("id", sa.Text(), primary_key=True),
        sa.Column("beacon_id", sa.Text(), nullable=False),
        sa.Column("robot_id", sa.Text(), nullable=True),
        *[sa.Column(c, sa.Float(), nullable=False) for c in ("x", "y", "z", "qx", "qy", "qz", "qw")],
        sa.Column("status", sa.Text(), nullable=False),
        sa.Column("cancel_requested", sa.Boolean(), nullable=False),
        sa.Column("feedback", sa.Text(), nullable=True),
        sa.Column("error_code", sa.Integer(), nullable=True),
        sa.Column("error_msg", sa.Text(), nullable=True),
        sa.Column("version", sa.Integer(), nullable=False),
        sa.Column("deleted", sa.Boolean(), nullable=False),
        sa.Column("created_by", sa.Text(), nullable=False),
        sa.Column("created_seq", sa.Integer(), nullable=False),
        sa.Column("updated_seq", sa.Integer(), nullable=False),
        sa.Column("created_at", sa.Text(), nullable=False),
        sa.Column("updated_at", sa.Text(), nullable=False),
    )
    op.create_index("ix_navigations_status", "navigations", ["status"])
    # Navigation events were not known to revision 0001, so the log holds none to replay here.


def downgrade() -> None:
    op.drop_index("ix_navigations_status", table_name="navigations")
    op.drop_table("navigations")
