"""/v1/labels: the named places beacons face (MR-labels)."""

from __future__ import annotations

import uuid
from typing import Any
from uuid import UUID

from fastapi import APIRouter, Query, Response
from fastapi.responses import JSONResponse

from ...domain.state import LabelState
from ...services import labels as svc
from ...store import queries
from ...wire import Label
from ..deps import EditorWrite, ExpectedVersion, Reader, StoreDep, etag
from ..schemas import LabelCreate, LabelPatch, json_list
from ..writes import Answer

router = APIRouter(prefix="/v1/labels", tags=["labels"])


def _answer(state: LabelState, status: int = 200) -> Answer:
    location = f"/v1/labels/{state.id}" if status == 201 else None
    return Answer(status, Label.of(state).model_dump(mode="json"), etag(state.version), location)


@router.get("", response_model=list[Label])
async def list_labels(
    store: StoreDep, _: Reader, include_deleted: bool = Query(False, description="list deleted ones too")
) -> Response:
    with store.read() as tx:
        states = queries.list_labels(tx.conn, include_deleted=include_deleted)
    return json_list(Label, [Label.of(s) for s in states])


@router.post("", status_code=201, response_model=Label)
async def create_label(body: LabelCreate, write: EditorWrite) -> JSONResponse:
    label_id = str(body.id or uuid.uuid4())
    position = body.position.to_domain()
    return await write.submit(lambda tx: _answer(svc.create(tx, label_id, body.name, body.aliases, position), 201))


@router.get("/{label_id:uuid}", response_model=Label)
def get_label(label_id: UUID, store: StoreDep, _: Reader, response: Response) -> Label:
    with store.read() as tx:
        state = svc.get(tx, str(label_id))
    response.headers["ETag"] = etag(state.version)
    return Label.of(state)


@router.patch("/{label_id:uuid}", response_model=Label)
async def change_label(label_id: UUID, body: LabelPatch, write: EditorWrite, expected: ExpectedVersion) -> JSONResponse:
    changes: dict[str, Any] = {}
    if body.name is not None:
        changes["name"] = body.name
    if body.aliases is not None:
        changes["aliases"] = body.aliases
    if body.position is not None:
        changes["position"] = body.position.to_domain()
    return await write.submit(lambda tx: _answer(svc.change(tx, str(label_id), expected, **changes)))


@router.delete("/{label_id:uuid}", response_model=Label)
async def delete_label(label_id: UUID, write: EditorWrite, expected: ExpectedVersion) -> JSONResponse:
    return await write.submit(lambda tx: _answer(svc.delete(tx, str(label_id), expected)))
