"""/healthz: liveness and readiness, without a token (for probes and reverse proxies)."""

from __future__ import annotations

from fastapi import APIRouter

from ... import __version__
from ...store import recorder
from ..deps import StoreDep

router = APIRouter(tags=["health"])


@router.get("/healthz")
def healthz(store: StoreDep):
    with store.read() as tx:
        head = recorder.head(tx.conn)
    return {"status": "ok", "version": __version__, "head": head}
