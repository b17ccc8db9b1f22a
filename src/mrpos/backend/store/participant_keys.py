"""Each study participant's sealing key, kept outside the event log (personal.py seals with it).

On SQLite the file runs with ``secure_delete`` (engine.py), so a destroyed key's bytes are
overwritten, not left in a free page; on PostgreSQL a VACUUM of the table reclaims them.
"""

from __future__ import annotations

import secrets

from sqlalchemy import Connection, delete, insert, select

from .event_store import utc_now
from .schema import participant_keys

KEY_BYTES = 32  # AES-256


def key(conn: Connection, study_id: str, participant: str) -> bytes | None:
    """The participant's key; None when they have none (never sealed, or forgotten)."""
    row = conn.execute(
        select(participant_keys.c.key).where(
            participant_keys.c.study_id == study_id, participant_keys.c.participant == participant
        )
    ).first()
    return None if row is None else bytes(row[0])


def key_or_new(conn: Connection, study_id: str, participant: str) -> bytes:
    """The participant's key, made on first use (inside the caller's write transaction)."""
    found = key(conn, study_id, participant)
    if found is not None:
        return found
    made = secrets.token_bytes(KEY_BYTES)
    conn.execute(
        insert(participant_keys).values(study_id=study_id, participant=participant, key=made, created_at=utc_now())
    )
    return made


def destroy(conn: Connection, study_id: str, participant: str) -> bool:
    """Destroys the participant's key; whether there was one."""
    gone = conn.execute(
        delete(participant_keys).where(
            participant_keys.c.study_id == study_id, participant_keys.c.participant == participant
        )
    )
    return gone.rowcount > 0
