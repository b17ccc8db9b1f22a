"""The audit columns every projection row has, written from and read into a stream's state."""

from __future__ import annotations

from ..domain.state import Audited

AUDIT = ("id", "version", "deleted", "created_by", "created_seq", "updated_seq", "created_at", "updated_at")


def audit(s: Audited) -> dict:
    return {f: getattr(s, f) for f in AUDIT}


def audit_from_row(r) -> dict:
    return {f: bool(r.deleted) if f == "deleted" else getattr(r, f) for f in AUDIT}
