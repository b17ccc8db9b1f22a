"""Stored answers of idempotent requests, beyond what a write does with them (event_store.py)."""

from __future__ import annotations

from collections.abc import Sequence

from sqlalchemy import Connection, and_, delete, or_

from .schema import idempotency_keys


def forget_answers(conn: Connection, seqs: Sequence[int]) -> int:
    """Drops the stored answers of the requests that recorded any of ``seqs`` (an answer quotes
    what the request recorded; a retry of a dropped one is done again); how many were dropped."""
    if not seqs:
        return 0
    k = idempotency_keys.c
    hit = or_(*(and_(k.first_seq <= s, k.last_seq >= s) for s in seqs))
    return conn.execute(delete(idempotency_keys).where(hit)).rowcount
