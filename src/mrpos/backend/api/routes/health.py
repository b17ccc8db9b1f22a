"""/healthz: liveness and readiness, without a token (for probes and reverse proxies).

Answered on a thread of its own, never the worker pool the routes share: with that pool full of
slow requests a probe would see a healthy server as down. On SQLite the head is remembered until
the database changes, so a probe costs no read at all.
"""

from __future__ import annotations

import asyncio
from concurrent.futures import ThreadPoolExecutor
from typing import Any

from fastapi import APIRouter

from ... import __version__
from ...store.event_store import EventStore
from ..deps import SnapshotsDep, StoreDep
from ..problems import Problem
from ..snapshots import Snapshots

router = APIRouter(tags=["health"])
_PROBES = ThreadPoolExecutor(1, thread_name_prefix="healthz")
READ_TIMEOUT_S = 5.0


def _head(snapshots: Snapshots, store: EventStore) -> int:
    head, _ = snapshots.get(store, "healthz", lambda tx, head: b"")
    return head


@router.get("/healthz", responses={503: {"description": "the database did not answer in time"}})
async def healthz(store: StoreDep, snapshots: SnapshotsDep) -> dict[str, Any]:
    read = asyncio.get_running_loop().run_in_executor(_PROBES, _head, snapshots, store)
    try:
        head = await asyncio.wait_for(read, READ_TIMEOUT_S)
    except TimeoutError:
        raise Problem(503, "database-unavailable", f"the database did not answer within {READ_TIMEOUT_S:g} s") from None
    return {"status": "ok", "version": __version__, "head": head}
