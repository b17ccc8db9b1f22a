"""Studies: their definitions, participants and answer sheets, and their trials, projected from
the log like labels and beacons.

Revision ID: 0008
Revises: 0007
Create Date: 2026-12-18

Study and trial events were not known before this revision, so the log holds none to replay here.
"""

import sqlalchemy as sa
from alembic import op

revision = "0008"
down_revision = "0007"
branch_labels = None
depends_on = None

AUDIT = (
    ("version", sa.Integer()),
    ("deleted", sa.Boolean()),
    ("created_by", sa.Text()),
    ("created_seq", sa.Integer()),
    ("updated_seq", sa.Integer()),
    ("created_at", sa.Text()),
    ("updated_at", sa.Text()),
)


def upgrade() -> None:
    op.create_table(
        "studies",
        sa.Column("id", sa.Text(), primary_key=True),
        sa.Column("name", sa.Text(), nullable=False),
        sa.Column("body", sa.Text(), nullable=False),
        *[sa.Column(name, kind, nullable=False) for name, kind in AUDIT],
    )
    op.create_table(
        "trials",
        sa.Column("id", sa.Text(), primary_key=True),
        *[sa.Column(c, sa.Text(), nullable=False) for c in ("study_id", "participant", "condition", "stage")],
        sa.Column("token_name", sa.Text(), nullable=False),
        sa.Column("participant_ends", sa.Boolean(), nullable=False),
        sa.Column("ended_seq", sa.Integer(), nullable=True),
        sa.Column("ended_at", sa.Text(), nullable=True),
        sa.Column("commands", sa.Text(), nullable=False),
        *[sa.Column(name, kind, nullable=False) for name, kind in AUDIT],
    )
    op.create_index("ix_trials_study_id", "trials", ["study_id"])
    op.create_index("ix_trials_token_name", "trials", ["token_name"])


def downgrade() -> None:
    op.drop_index("ix_trials_token_name", table_name="trials")
    op.drop_index("ix_trials_study_id", table_name="trials")
    op.drop_table("trials")
    op.drop_table("studies")
