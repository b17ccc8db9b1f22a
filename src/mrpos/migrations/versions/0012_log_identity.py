"""The log's identity: one row naming the event log this database holds.

Revision ID: 0012
Revises: 0011
Create Date: 2026-12-24

A follower (a headset, a daemon) keeps a cursor, a seq; a new database starts its seqs at 1
again, so the cursor must be known to be of this log. A database upgraded to this revision gets
its id now: followers that knew it before simply meet an id for the first time.
"""

import uuid
from datetime import UTC, datetime

import sqlalchemy as sa
from alembic import op

revision = "0012"
down_revision = "0011"
branch_labels = None
depends_on = None


def upgrade() -> None:
    table = op.create_table(
        "log",
        sa.Column("id", sa.Text(), primary_key=True),
        sa.Column("created_at", sa.Text(), nullable=False),
    )
    now = datetime.now(UTC).isoformat(timespec="milliseconds").replace("+00:00", "Z")
    op.bulk_insert(table, [{"id": uuid.uuid4().hex, "created_at": now}])


def downgrade() -> None:
    op.drop_table("log")
