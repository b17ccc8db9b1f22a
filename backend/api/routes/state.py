"""/v1/state: all live labels and beacons at once, now or as they were after any event."""

from __future__ import annotations

from fastapi import APIRouter, Query

from ...services import history
from ..deps import Reader, StoreDep
from ..schemas import Beacon, Label, State

router = APIRouter(prefix="/v1", tags=["state"])


@router.get("/state", response_model=State)
def get_state(
    store: StoreDep,
    _: Reader,
    at: int | None = Query(None, ge=0, description="the state right after this event seq; omit for now"),
):
    with store.read() as tx:
        world = history.state_at(tx, at)
    return State(
        seq=world.seq,
        labels=[Label.of(s) for s in world.labels.values() if not s.deleted],
        beacons=[Beacon.of(s) for s in world.beacons.values() if not s.deleted],
    )
