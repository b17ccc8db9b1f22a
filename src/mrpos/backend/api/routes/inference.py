"""/v1/stt, /v1/labels/extract, /v1/interactions (and its drafts): speech and pointing turned into beacons."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Annotated, Any
from uuid import UUID

from fastapi import APIRouter, File, Form, UploadFile
from fastapi.responses import JSONResponse
from pydantic import Json

from ...domain.pointer import Sample
from ...domain.study import Condition
from ...inference.audio import Audio, UnsupportedAudio, decode_wav, voiced_seconds
from ...inference.models import Models
from ...services import interactions as svc
from ...services.asks import Asks
from ...services.drafts import Drafts
from ...services.robots import RobotRegistry
from ...settings import Settings
from ...store import queries
from ...store.event_store import Tx
from ...wire import Beacon, Navigation, Quaternion, Vector3
from ..deps import (
    AsksDep,
    DraftsDep,
    Editor,
    EditorWrite,
    ModelsDep,
    RobotsDep,
    SettingsDep,
    SpeechTurnsDep,
    StoreDep,
)
from ..problems import Problem, problem_body
from ..schemas import (
    CandidatePose,
    ClusterOut,
    DraftRequest,
    DraftResult,
    ExtractRequest,
    ExtractResult,
    InteractionRequest,
    InteractionResult,
    Question,
    QuestionAnswer,
    Timing,
    Transcription,
)
from ..writes import Answer, Writer

router = APIRouter(prefix="/v1", tags=["inference"])
# What the models hear: each waits its turn (SpeechTurns), a few per token at once.
SPEECH_PATHS = frozenset({"/v1/stt", "/v1/labels/extract", "/v1/interactions", "/v1/interactions/drafts"})
_BUSY: dict[int | str, dict[str, Any]] = {
    429: {"description": "this token has as many spoken commands in progress as it may"},
    503: {"description": "the server's queue of spoken commands is full"},
}
AudioFile = Annotated[UploadFile, File(description="the spoken command: WAV, ideally 16 kHz mono 16-bit PCM")]


def _audio(settings: Settings, upload: UploadFile) -> Audio:
    try:
        return decode_wav(upload.file.read(), settings.max_audio_s)
    except UnsupportedAudio as exc:
        raise Problem(415, "unsupported-audio", exc.detail) from None


def _pointer(settings: Settings, req: DraftRequest | InteractionRequest) -> list[Sample]:
    """The request's pointer samples, at most as many as the settings accept (a 422 otherwise)."""
    if len(req.pointer) > settings.max_pointer_samples:
        raise Problem(
            422,
            "invalid-request",
            f"at most {settings.max_pointer_samples} pointer samples are accepted; got {len(req.pointer)}",
        )
    return [Sample(p.t, p.x, p.y, p.z) for p in req.pointer]


@router.post("/stt", response_model=Transcription, responses=_BUSY)
async def speech_to_text(
    audio: AudioFile, models: ModelsDep, settings: SettingsDep, turns: SpeechTurnsDep, actor: Editor
) -> Transcription:
    def work() -> Transcription:
        heard = models.stt.transcribe(_audio(settings, audio))
        return Transcription(text=heard.text, audio_s=heard.audio_s, stt_s=heard.stt_s)

    return await turns.run(actor.name, work)


@router.post("/labels/extract", response_model=ExtractResult, responses=_BUSY)
async def extract_labels(
    body: ExtractRequest, store: StoreDep, models: ModelsDep, turns: SpeechTurnsDep, actor: Editor
) -> ExtractResult:
    def work() -> ExtractResult:
        with store.read() as tx:
            labels = queries.list_labels(tx.conn)
        got = models.extractor(body.strategy).extract(body.text, labels)
        return ExtractResult(labels=got.names, method=got.method, extract_s=got.extract_s)

    return await turns.run(actor.name, work)


def _result_body(r: svc.Result, asks: Asks | None = None) -> dict[str, Any]:
    q = r.question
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
        question=Question(id=q.id, line=q.line(), expires_in_s=round(asks.seconds_left(q), 3))
        if q is not None and asks is not None
        else None,
        timing=Timing(**vars(r.timing)),
    ).model_dump(mode="json")


@router.post(
    "/interactions",
    response_model=InteractionResult,
    responses={
        **_BUSY,
        409: {"description": "a manual trial runs on this token: spoken commands are off (the attempt is recorded)"},
    },
)
async def interact(
    audio: AudioFile,
    write: EditorWrite,
    models: ModelsDep,
    asks: AsksDep,
    settings: SettingsDep,
    robots: RobotsDep,
    drafts: DraftsDep,
    turns: SpeechTurnsDep,
    req: Annotated[
        Json[InteractionRequest],
        Form(
            alias="request",
            description="JSON: {mode, pointer: [{t,x,y,z}], beacon_id?, dry_run?, robot_id?, capture?, draft_id?}",
        ),
    ],
) -> JSONResponse:
    """One spoken command with its pointer samples, as the hand menu's mode reads it.

    add: beacons at the pointed spots facing the named places. take: selects the pointed beacon.
    edit: moves the taken beacon to the pointed spot, facing the named place. go / delete act on
    the pointed beacon only when the keyword was heard (go answers the navigation request).
    A command that may have been misheard talk is answered ``asked``: the beacons a yes would make,
    and the question; a spoken yes in the next 10 s (or POST /v1/interactions/questions/{id}) makes
    them, anything else drops them.
    """
    started = time.perf_counter()
    heard = _Heard(write, models, asks, settings, robots, drafts)
    return await turns.run(write.actor.name, lambda: _interact(heard, audio, req, started))


@dataclass(frozen=True)
class _Heard:
    """What a spoken command is understood and recorded with."""

    write: Writer
    models: Models
    asks: Asks
    settings: Settings
    robots: RobotRegistry
    drafts: Drafts


def _interact(heard: _Heard, audio: UploadFile, req: InteractionRequest, started: float) -> JSONResponse:
    write, models, asks, settings = heard.write, heard.models, heard.asks, heard.settings
    replay = write.replay()
    if replay is not None:
        return replay
    samples = _pointer(settings, req)
    clip = _audio(settings, audio)
    running = svc.running_trial(write.store, write.actor.name)
    if running is not None and running.condition == Condition.MANUAL:
        refusal = problem_body(409, "spoken-commands-off", svc.SPOKEN_OFF, trial_id=running.id)
        if req.dry_run:
            raise Problem(409, "spoken-commands-off", svc.SPOKEN_OFF, trial_id=running.id)

        def refuse(tx: Tx) -> Answer:
            svc.refused_in_trial(tx, req.mode)
            return Answer(409, refusal)

        return write.run(refuse)
    draft = None if req.draft_id is None else heard.drafts.take(write.actor.name, str(req.draft_id), req.mode.value)
    plan = svc.Interactions(write.store, models, settings, heard.robots, asks, write.actor.name, started).decide(
        req.mode,
        clip,
        samples,
        str(req.beacon_id) if req.beacon_id else None,
        req.dry_run,
        req.robot_id,
        req.capture,
        draft,
    )

    trial = not req.dry_run and running is not None
    # a study's time breakdown has the voice as the server heard it too (Silero), in trials only
    voice_heard = voiced_seconds(clip) if trial else None

    def timed(result: svc.Result) -> svc.Result:
        result.timing.total_s = time.perf_counter() - started
        result.timing.voice_heard_s = voice_heard
        return result

    def answer(result: svc.Result) -> dict[str, Any]:
        return _result_body(timed(result), asks)

    if plan.commit is None:
        result = plan.result
        assert result is not None
        if not trial:
            return JSONResponse(answer(result))
        return write.run(lambda tx: Answer(200, answer(svc.heard_in_trial(tx, timed(result)))))
    commit = plan.commit
    return write.run(lambda tx: Answer(200, answer(svc.heard_in_trial(tx, timed(commit(tx))))))


@router.post("/interactions/drafts", response_model=DraftResult, responses=_BUSY)
async def draft_command(
    audio: AudioFile,
    store: StoreDep,
    models: ModelsDep,
    settings: SettingsDep,
    drafts: DraftsDep,
    turns: SpeechTurnsDep,
    actor: Editor,
    req: Annotated[
        Json[DraftRequest], Form(alias="request", description="JSON: {mode, pointer: [{t,x,y,z}], closes_in_s?}")
    ],
) -> DraftResult:
    """A command's audio so far, understood while its voice closes: nothing is recorded.

    A client that ends a command after a stretch of silence sends the audio as the silence begins,
    then the command itself with the draft's id; the command is answered from this understanding
    when its audio is this audio and then only silence, in the same room, pointing at as many
    spots (otherwise it is heard afresh), so the models' time is spent while the person is quiet,
    not while they wait. The latest draft of a token is kept, for ``expires_in_s``.
    """

    came = time.perf_counter()

    def work() -> DraftResult:
        samples = _pointer(settings, req)
        clip = _audio(settings, audio)
        started = time.perf_counter()
        heard = svc.Interactions(store, models, settings, actor=actor.name, since=came)
        d = heard.draft(drafts, req.mode, clip, samples, req.closes_in_s)
        heard_s = time.perf_counter() - started
        return DraftResult(
            draft_id=UUID(d.id), transcript=d.understood.transcript, heard_s=heard_s, expires_in_s=drafts.ttl_s
        )

    return await turns.run(actor.name, work)


@router.post(
    "/interactions/questions/{question_id:uuid}",
    response_model=InteractionResult,
    responses={404: {"description": "no such question is open for this token (answered, dropped or expired)"}},
)
def answer_question(question_id: UUID, body: QuestionAnswer, write: EditorWrite, asks: AsksDep) -> JSONResponse:
    """The Yes (or No) button of an ``asked`` answer: yes records what was asked, no drops it."""
    replay = write.replay()
    if replay is not None:
        return replay
    started = time.perf_counter()
    q = asks.take(write.actor.name, str(question_id))
    if q is None:
        raise Problem(404, "not-found", f"no open question {question_id} for this token: it was answered or expired")
    timing = svc.Timing()

    def answer(result: svc.Result) -> dict[str, Any]:
        result.timing.total_s = time.perf_counter() - started
        return _result_body(result)

    if body.answer == "no":
        dropped = svc.Result(
            mode=svc.Mode(q.mode),
            outcome=svc.Outcome.IGNORED,
            transcript=q.transcript,
            timing=timing,
            reason=f"no to '{q.line()}': nothing was made",
            labels=list(q.labels),
        )
        return JSONResponse(answer(dropped))
    commit = svc.confirmed(q, "yes", timing)
    return write.run(lambda tx: Answer(200, answer(svc.heard_in_trial(tx, commit(tx)))))
