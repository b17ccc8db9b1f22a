"""A study participant's personal fields, sealed with their own key (crypto-shredding).

What a participant said (transcripts, and the reasons that quote them) and what they answered
(questionnaire items and scores) are recorded sealed — AES-256-GCM, with the study and the
participant as associated data — under a key kept outside the event log
(store/participant_keys.py). The log stays append-only and its checksums hold; a withdrawal
destroys the key, and every copy of the log, backup and replica forgets with it (a backup taken
before the withdrawal still holds the key: delete those by the lab's own retention rule).
"""

from __future__ import annotations

import base64
import json
import os
from typing import Any

from cryptography.exceptions import InvalidTag
from cryptography.hazmat.primitives.ciphers.aead import AESGCM
from sqlalchemy import Connection

from ..store import participant_keys

PREFIX = "aes256gcm:"
FORGOTTEN = "(forgotten: the participant withdrew)"


def _aad(study_id: str, participant: str) -> bytes:
    return f"mrpos study {study_id} participant {participant}".encode()


def seal(conn: Connection, study_id: str, participant: str, fields: dict[str, Any]) -> str:
    """``fields`` as one sealed string, under the participant's key (made on first use)."""
    key = participant_keys.key_or_new(conn, study_id, participant)
    nonce = os.urandom(12)
    body = AESGCM(key).encrypt(nonce, json.dumps(fields).encode(), _aad(study_id, participant))
    return PREFIX + base64.b64encode(nonce + body).decode()


def unseal(conn: Connection, study_id: str, participant: str, sealed: str) -> dict[str, Any] | None:
    """The sealed fields; None when the participant's key is gone (they withdrew)."""
    key = participant_keys.key(conn, study_id, participant)
    if key is None:
        return None
    raw = base64.b64decode(sealed.removeprefix(PREFIX))
    try:
        fields: dict[str, Any] = json.loads(AESGCM(key).decrypt(raw[:12], raw[12:], _aad(study_id, participant)))
    except InvalidTag:  # sealed for another participant or study: a record moved by hand
        return None
    return fields
