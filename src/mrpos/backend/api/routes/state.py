"""/v1/state: all live labels and beacons at once, now or as they were after any event."""

from __future__ import annotations

from fastapi import APIRouter, Query, Request, Response
from fastapi.concurrency import run_in_threadpool

from ...domain.state import World
from ...services import history
from ...wire import Beacon, Label, State
from ..deps import Reader, SnapshotsDep, StoreDep
from ..snapshots import conditional, log_tag

router = APIRouter(prefix="/v1", tags=["state"])


def _body(world: World, log_id: str) -> bytes:
    return (
        State(
            log=log_id,
            seq=world.seq,
            labels=[Label.of(s) for s in world.labels.values() if not s.deleted],
            beacons=[Beacon.of(s) for s in world.beacons.values() if not s.deleted],
        )
        .model_dump_json()
        .encode()
    )


@router.get(
    "/state",
    response_model=State,
    responses={304: {"description": "Not Modified: If-None-Match holds the current ETag"}},
)
async def get_state(
    request: Request,
    store: StoreDep,
    snapshots: SnapshotsDep,
    _: Reader,
    at: int | None = Query(None, ge=0, le=2**63 - 1, description="the state right after this event seq; omit for now"),
) -> Response:
    """ETag: the log and the seq the state is of; If-None-Match with it answers 304 until the next change."""
    if at is not None:  # a replay of the log: worker thread

        def replay() -> World:
            with store.read() as tx:
                return history.state_at(tx, at)

        world = await run_in_threadpool(replay)
        return conditional(request, log_tag(store.log_id, world.seq), _body(world, store.log_id))
    # now: one indexed read of the head seq, and the body built once per seq (async: a thread hop
    # per request cost more than this work)
    seq, body = snapshots.get(store, "state", lambda tx, _head: _body(history.state_at(tx, None), store.log_id))
    return conditional(request, log_tag(store.log_id, seq), body)
