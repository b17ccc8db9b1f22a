"""Participant keys: each study participant's personal fields (transcripts, answer sheets) are
sealed with a key kept here, outside the event log, so that destroying it forgets them.

Revision ID: 0009
Revises: 0008
Create Date: 2026-12-23

Events recorded before this revision are open (not sealed); they stay readable as they were.
"""

import sqlalchemy as sa
from alembic import op

revision = "0009"
down_revision = "0008"
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table(
        "participant_keys",
        sa.Column("study_id", sa.Text(), primary_key=True),
        sa.Column("participant", sa.Text(), primary_key=True),
        sa.Column("key", sa.LargeBinary(), nullable=False),
        sa.Column("created_at", sa.Text(), nullable=False),
    )


def downgrade() -> None:
    op.drop_table("participant_keys")
