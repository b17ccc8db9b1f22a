"""/v1/stt, /v1/labels/extract, /v1/interactions: speech and pointing turned into beacons."""

from __future__ import annotations

import time
from collections.abc import Awaitable, Callable
from typing import Annotated, Any, TypeVar

from fastapi import APIRouter, Depends, File, Form, Request, UploadFile
from fastapi.responses import JSONResponse
from pydantic import Json

from ...domain.events import Actor
from ...domain.pointer import Sample
from ...inference.audio import Audio, UnsupportedAudio, decode_wav
from ...inference.models import Models
from ...services import interactions as svc
from ...store import queries
from ..deps import Editor, EditorWrite, StoreDep
from ..problems import Problem
from ..schemas import (
    Beacon,
    CandidatePose,
    ClusterOut,
    ExtractRequest,
    ExtractResult,
    InteractionRequest,
    InteractionResult,
    Navigation,
    Quaternion,
    Timing,
    Transcription,
    Vector3,
)
from ..writes import Answer, Writer

T = TypeVar("T")

router = APIRouter(prefix="/v1", tags=["inference"])
# What the models hear: each waits its turn (SpeechTurns), a few per token at once.
SPEECH_PATHS = frozenset({"/v1/stt", "/v1/labels/extract", "/v1/interactions"})
_BUSY: dict[int | str, dict[str, Any]] = {
    429: {"description": "this token has as many spoken commands in progress as it may"},
    503: {"description": "the server's queue of spoken commands is full"},
}
AudioFile = Annotated[UploadFile, File(description="the spoken command: WAV, ideally 16 kHz mono 16-bit PCM")]


def _models(request: Request) -> Models:
    return request.app.state.models


ModelsDep = Annotated[Models, Depends(_models)]


def _audio(request: Request, upload: UploadFile) -> Audio:
    try:
        return decode_wav(upload.file.read(), request.app.state.settings.max_audio_s)
    except UnsupportedAudio as exc:
        raise Problem(415, "unsupported-audio", exc.detail) from None


def _turn(request: Request, actor: Actor, work: Callable[[], T]) -> Awaitable[T]:
    return request.app.state.speech_turns.run(actor.name, work)


@router.post("/stt", response_model=Transcription, responses=_BUSY)
async def speech_to_text(request: Request, audio: AudioFile, models: ModelsDep, actor: Editor):
    def work() -> Transcription:
        heard = models.stt.transcribe(_audio(request, audio))
        return Transcription(text=heard.text, audio_s=heard.audio_s, stt_s=heard.stt_s)

    return await _turn(request, actor, work)


@router.post("/labels/extract", response_model=ExtractResult, responses=_BUSY)
async def extract_labels(request: Request, body: ExtractRequest, store: StoreDep, models: ModelsDep, actor: Editor):
    def work() -> ExtractResult:
        with store.read() as tx:
            labels = queries.list_labels(tx.conn)
        got = models.extractor(body.strategy).extract(body.text, labels)
        return ExtractResult(labels=got.names, method=got.method, extract_s=got.extract_s)

    return await _turn(request, actor, work)


def _result_body(r: svc.Result) -> dict:
    return InteractionResult(
        mode=r.mode.value,
        outcome=r.outcome.value,
        reason=r.reason,
        transcript=r.transcript,
        labels=r.labels,
        method=r.method,
        notes=r.notes,
        beacons=[Beacon.of(b) for b in r.beacons],
        candidates=[
            CandidatePose(
                position=Vector3.of(p.position),
                rotation=Quaternion.of(p.rotation),
                label_id=p.label.id,
                label=p.label.name,
            )
            for p in r.candidates
        ],
        clusters=[
            ClusterOut(size=c.size, centroid=Vector3.of(c.centroid), t_first=c.t_first, t_last=c.t_last)
            for c in r.clusters
        ],
        navigation=Navigation.of(r.navigation) if r.navigation else None,
        timing=Timing(**vars(r.timing)),
    ).model_dump(mode="json")


@router.post("/interactions", response_model=InteractionResult, responses=_BUSY)
async def interact(
    request: Request,
    audio: AudioFile,
    write: EditorWrite,
    models: ModelsDep,
    req: Annotated[
        Json[InteractionRequest],
        Form(alias="request", description="JSON: {mode, pointer: [{t,x,y,z}], beacon_id?, dry_run?, robot_id?}"),
    ],
):
    """One spoken command with its pointer samples, as the hand menu's mode reads it.

    add: beacons at the pointed spots facing the named places. take: selects the pointed beacon.
    edit: moves the taken beacon to the pointed spot, facing the named place. go / delete act on
    the pointed beacon only when the keyword was heard (go answers the navigation request).
    """
    started = time.perf_counter()
    return await _turn(request, write.actor, lambda: _interact(request, audio, write, models, req, started))


def _interact(
    request: Request, audio: UploadFile, write: Writer, models: Models, req: InteractionRequest, started: float
) -> JSONResponse:
    replay = write.replay()
    if replay is not None:
        return replay
    settings = request.app.state.settings
    if len(req.pointer) > settings.max_pointer_samples:
        raise Problem(
            422,
            "invalid-request",
            f"at most {settings.max_pointer_samples} pointer samples are accepted; got {len(req.pointer)}",
        )
    clip = _audio(request, audio)
    samples = [Sample(p.t, p.x, p.y, p.z) for p in req.pointer]
    plan = svc.Interactions(write.store, models, settings, request.app.state.robots).decide(
        req.mode, clip, samples, str(req.beacon_id) if req.beacon_id else None, req.dry_run, req.robot_id
    )

    def answer(result: svc.Result) -> dict:
        result.timing.total_s = time.perf_counter() - started
        return _result_body(result)

    if plan.commit is None:
        result = plan.result
        assert result is not None
        if req.dry_run or not svc.in_trial(write.store, write.actor.name):
            return JSONResponse(answer(result))
        return write.run(lambda tx: Answer(200, answer(svc.heard_in_trial(tx, result))))
    commit = plan.commit
    return write.run(lambda tx: Answer(200, answer(svc.heard_in_trial(tx, commit(tx)))))
