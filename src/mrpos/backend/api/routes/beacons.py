"""/v1/beacons: robot goal poses (MR-beacons) in the image-target frame."""

from __future__ import annotations

import uuid
from typing import Any
from uuid import UUID

from fastapi import APIRouter, Query, Request, Response
from fastapi.responses import JSONResponse

from ...domain.state import BeaconState
from ...services import beacons as svc
from ...store import queries
from ...store.event_store import Tx
from ...wire import Beacon
from ..deps import EditorWrite, ExpectedVersion, Reader, SnapshotsDep, StoreDep, etag
from ..schemas import BeaconCreate, BeaconPatch, json_list
from ..snapshots import conditional, log_tag
from ..writes import Answer

router = APIRouter(prefix="/v1/beacons", tags=["beacons"])


def _answer(state: BeaconState, status: int = 200) -> Answer:
    location = f"/v1/beacons/{state.id}" if status == 201 else None
    return Answer(status, Beacon.of(state).model_dump(mode="json"), etag(state.version), location)


def _list_body(tx: Tx, include_deleted: bool) -> bytes:
    return bytes(
        json_list(Beacon, [Beacon.of(s) for s in queries.list_beacons(tx.conn, include_deleted=include_deleted)]).body
    )


@router.get(
    "",
    response_model=list[Beacon],
    responses={304: {"description": "Not Modified: If-None-Match holds the current ETag"}},
)
async def list_beacons(
    request: Request,
    store: StoreDep,
    snapshots: SnapshotsDep,
    _: Reader,
    include_deleted: bool = Query(False, description="list deleted ones too"),
) -> Response:
    """ETag: the log and the event seq the list is of; If-None-Match with it answers 304 until the next change."""
    name = "beacons+deleted" if include_deleted else "beacons"
    seq, body = snapshots.get(store, name, lambda tx, _head: _list_body(tx, include_deleted))
    return conditional(request, log_tag(store.log_id, seq, "-all" if include_deleted else ""), body)


@router.post("", status_code=201, response_model=Beacon)
async def create_beacon(body: BeaconCreate, write: EditorWrite) -> JSONResponse:
    beacon_id = str(body.id or uuid.uuid4())
    position = body.position.to_domain()
    rotation = body.rotation.to_domain() if body.rotation else None
    label_id = str(body.label_id) if body.label_id else None
    placed = body.placed_in_s
    return await write.submit(lambda tx: _answer(svc.create(tx, beacon_id, position, rotation, label_id, placed), 201))


@router.get("/{beacon_id:uuid}", response_model=Beacon)
def get_beacon(beacon_id: UUID, store: StoreDep, _: Reader, response: Response) -> Beacon:
    with store.read() as tx:
        state = svc.get(tx, str(beacon_id))
    response.headers["ETag"] = etag(state.version)
    return Beacon.of(state)


@router.patch("/{beacon_id:uuid}", response_model=Beacon)
async def move_beacon(
    beacon_id: UUID, body: BeaconPatch, write: EditorWrite, expected: ExpectedVersion
) -> JSONResponse:
    changes: dict[str, Any] = {}
    if body.position is not None:
        changes["position"] = body.position.to_domain()
    if body.rotation is not None:
        changes["rotation"] = body.rotation.to_domain()
    if "label_id" in body.model_fields_set:
        changes["label_id"] = str(body.label_id) if body.label_id else None
    if body.placed_in_s is not None:
        changes["placed_in_s"] = body.placed_in_s
    return await write.submit(lambda tx: _answer(svc.move(tx, str(beacon_id), expected, **changes)))


@router.delete("/{beacon_id:uuid}", response_model=Beacon)
async def delete_beacon(beacon_id: UUID, write: EditorWrite, expected: ExpectedVersion) -> JSONResponse:
    return await write.submit(lambda tx: _answer(svc.delete(tx, str(beacon_id), expected)))
