"""Label name keys compare Unicode-normalised names (NFKC, then case folded).

Revision ID: 0003
Revises: 0002
Create Date: 2026-12-13

Data only: the keys of existing labels are recomputed. Two live labels whose names were distinct
before but are the same name now ("Café" and "Cafe\\u0301") cannot both keep a live key; the
upgrade then stops and names them, so that one can be renamed first.
"""

import unicodedata

import sqlalchemy as sa
from alembic import op

revision = "0003"
down_revision = "0002"
branch_labels = None
depends_on = None


def _key(name: str, nfkc: bool) -> str:
    return (unicodedata.normalize("NFKC", name) if nfkc else name).casefold()


def _rekey(nfkc: bool) -> None:
    conn = op.get_bind()
    rows = conn.execute(sa.text("SELECT id, name, deleted FROM labels")).fetchall()
    live: dict[str, str] = {}
    for r in rows:
        key = _key(r.name, nfkc)
        if not r.deleted and key in live:
            raise RuntimeError(f"labels {live[key]} and {r.id} now have the same name '{r.name}': rename one, then upgrade")
        if not r.deleted:
            live[key] = r.id
    # drop the index while keys change, so that a swap of keys never collides half way
    op.drop_index("ux_labels_live_name_key", table_name="labels")
    for r in rows:
        conn.execute(sa.text("UPDATE labels SET name_key = :k WHERE id = :id"), {"k": _key(r.name, nfkc), "id": r.id})
    op.create_index(
        "ux_labels_live_name_key",
        "labels",
        ["name_key"],
        unique=True,
        sqlite_where=sa.text("deleted = 0"),
        postgresql_where=sa.text("NOT deleted"),
    )


def upgrade() -> None:
    _rekey(nfkc=True)


def downgrade() -> None:
    _rekey(nfkc=False)
