"""/v1/studies and /v1/trials: an HRI study run with MRPoS itself — its definition, participants,
trials on a headset's token, and answer sheets. Admins run studies; a headset enters the answer
sheets of the participant it just ran."""

from __future__ import annotations

import uuid
from dataclasses import asdict
from uuid import UUID

from fastapi import APIRouter, Response
from fastapi.responses import JSONResponse

from ...domain.questionnaires import Instrument
from ...domain.state import StudyState, TrialState
from ...domain.study import Step
from ...services import paper_study
from ...services import studies as svc
from ...store import queries, study_rows
from ...store.event_store import Tx
from ..deps import Admin, AdminWrite, EditorWrite, Reader, ReportsDep, StoreDep, etag
from ..study_schemas import (
    Consent,
    ConsentCreate,
    Participant,
    ParticipantCreate,
    Preset,
    PresetInstruction,
    Prompt,
    PromptCreate,
    QuestionnaireCreate,
    Sheet,
    Shown,
    Stage,
    Study,
    StudyCreate,
    Trial,
    TrialCreate,
    TrialEnd,
    Withdrawal,
)
from ..writes import Answer

router = APIRouter(tags=["studies"])


def _trial(tx: Tx, trial: TrialState, status: int = 200) -> Answer:
    body = _trial_body(tx, trial).model_dump(mode="json")
    return Answer(status, body, etag(trial.version), f"/v1/trials/{trial.id}" if status == 201 else None)


def _trial_body(tx: Tx, trial: TrialState, study: StudyState | None = None) -> Trial:
    """A trial as the wire shows it: its metrics, and what was said in it unsealed."""
    return Trial.of(svc.opened_trial(tx, trial), svc.metrics(tx, trial, study))


@router.post("/v1/studies", status_code=201, response_model=Study)
async def create_study(body: StudyCreate, write: AdminWrite) -> JSONResponse:
    study_id = str(body.id or uuid.uuid4())
    stages = [s.to_domain() for s in body.stages]

    def work(tx: Tx) -> Answer:
        consent = [c.to_domain() for c in body.consent]
        instructions = [i.to_domain() for i in body.instructions]
        study = svc.create(
            tx,
            study_id,
            body.name,
            body.conditions,
            stages,
            body.count_ignored,
            body.allocation_seed,
            consent,
            instructions,
            body.tlx,
        )
        return Answer(201, Study.of(study).model_dump(mode="json"), etag(study.version), f"/v1/studies/{study.id}")

    return await write.submit(work)


@router.get("/v1/studies", response_model=list[Study])
def list_studies(store: StoreDep, _: Reader) -> list[Study]:
    with store.read() as tx:
        return [Study.of(s) for s in study_rows.list_studies(tx.conn)]


@router.get("/v1/studies/{study_id:uuid}", response_model=Study)
def get_study(study_id: UUID, store: StoreDep, _: Reader) -> Study:
    with store.read() as tx:
        return Study.of(svc.opened(tx, svc.get(tx, str(study_id))))


@router.get(
    "/v1/studies/{study_id:uuid}/report",
    response_class=Response,
    responses={200: {"content": {"application/zip": {}}, "description": "the files mrpos study report writes"}},
)
def study_report(study_id: UUID, store: StoreDep, reports: ReportsDep, _: Admin) -> Response:
    """The report of the study's ended trials: trials.csv, targets.csv, questionnaires.csv, summary.csv,
    tests.csv (paired Wilcoxon), box plots (PNG, SVG) and report.html, in one zip."""
    with store.read() as tx:
        name, data = svc.report_zip(tx, str(study_id), reports)
    return Response(
        data, media_type="application/zip", headers={"Content-Disposition": f'attachment; filename="{name}"'}
    )


@router.post("/v1/studies/{study_id:uuid}/participants", status_code=201, response_model=Participant)
async def register_participant(study_id: UUID, body: ParticipantCreate, write: AdminWrite) -> JSONResponse:
    def work(tx: Tx) -> Answer:
        p = svc.register(tx, str(study_id), body.code, body.order)
        return Answer(201, Participant(code=p.code, order=list(p.order), slot=p.slot).model_dump(mode="json"))

    return await write.submit(work)


@router.post(
    "/v1/studies/{study_id:uuid}/participants/{code}/consent",
    status_code=201,
    response_model=Consent,
    responses={422: {"description": "the study has no consent text of that version"}},
)
async def record_consent(study_id: UUID, code: str, body: ConsentCreate, write: AdminWrite) -> JSONResponse:
    """The participant agreed to the study's consent text of ``version`` (kept with the study), now.
    A trial starts for a participant only once their consent is recorded."""

    def work(tx: Tx) -> Answer:
        study = svc.record_consent(tx, str(study_id), code, body.version)
        agreed = study.consents[-1]
        return Answer(201, Consent(participant=code, version=agreed.version, at=agreed.at).model_dump(mode="json"))

    return await write.submit(work)


@router.post(
    "/v1/studies/{study_id:uuid}/participants/{code}/forget",
    response_model=Withdrawal,
    responses={409: {"description": "the participant withdrew already"}},
)
async def forget_participant(study_id: UUID, code: str, write: AdminWrite) -> JSONResponse:
    """A participant withdraws: their transcripts and answer sheets become unreadable everywhere
    (their key is destroyed), the stored answers that quoted them are dropped, and the study
    records the withdrawal; their trials' counts and errors stay under their code."""

    def work(tx: Tx) -> Answer:
        gone = svc.forget(tx, str(study_id), code)
        return Answer(200, Withdrawal(**asdict(gone)).model_dump(mode="json"))

    answer = await write.submit(work)
    write.store.scrub()  # the destroyed key's old page images leave the WAL too
    return answer


@router.post("/v1/studies/{study_id:uuid}/trials", status_code=201, response_model=Trial)
async def start_trial(study_id: UUID, body: TrialCreate, write: AdminWrite) -> JSONResponse:
    def work(tx: Tx) -> Answer:
        trial = svc.start_trial(
            tx,
            str(study_id),
            body.participant,
            body.condition,
            body.stage,
            body.token_name,
            body.participant_ends,
            body.practice,
            body.clear_room,
        )
        return _trial(tx, trial, 201)

    return await write.submit(work)


@router.get("/v1/studies/{study_id:uuid}/trials", response_model=list[Trial])
def list_trials(study_id: UUID, store: StoreDep, _: Reader) -> list[Trial]:
    with store.read() as tx:
        study = svc.get(tx, str(study_id))
        return [_trial_body(tx, t, study) for t in study_rows.trials_of(tx.conn, study.id)]


@router.get("/v1/trials/current", response_model=Trial | None)
def current_trial(store: StoreDep, actor: Reader) -> Trial | None:
    """The trial running on the caller's token (null when none): what a headset's Stage button shows."""
    with store.read() as tx:
        trial = svc.current(tx, actor.name)
        return _trial_body(tx, trial) if trial else None


@router.get("/v1/studies/presets/paper", response_model=Preset)
def paper_preset(store: StoreDep, _: Reader) -> Preset:
    """The paper's two stages in this room (its tissue box, chair, coffee machine and television)."""
    with store.read() as tx:
        stages = paper_study.stages(queries.list_labels(tx.conn))
    return Preset(
        name=paper_study.name(),
        conditions=paper_study.conditions(),
        stages=[Stage.of(s) for s in stages],
        consent=[paper_study.consent_template()],
        instructions=[
            PresetInstruction(condition=i.condition, stage=i.stage, text=i.text) for i in paper_study.instructions()
        ],
        tlx="weighted" if paper_study.tlx() == "weighted" else "raw",
    )


@router.get("/v1/trials/{trial_id:uuid}", response_model=Trial)
def get_trial(trial_id: UUID, store: StoreDep, _: Reader) -> Trial:
    with store.read() as tx:
        return _trial_body(tx, svc.get_trial(tx, str(trial_id)))


@router.post("/v1/trials/{trial_id:uuid}/end", response_model=Trial)
async def end_trial(trial_id: UUID, write: EditorWrite, body: TrialEnd | None = None) -> JSONResponse:
    """By the experimenter (admin), or by the trial's own headset where it was started with participant_ends."""
    restore = body is not None and body.restore
    return await write.submit(lambda tx: _trial(tx, svc.end_trial(tx, str(trial_id), restore)))


@router.post("/v1/studies/{study_id:uuid}/questionnaires", status_code=201, response_model=Sheet)
async def answer_questionnaire(study_id: UUID, body: QuestionnaireCreate, write: EditorWrite) -> JSONResponse:
    def work(tx: Tx) -> Answer:
        instrument = Instrument(body.instrument)
        sheet = svc.answer(
            tx, str(study_id), body.participant, body.condition or "", instrument, body.answers, body.pairs, body.text
        )
        return Answer(201, Sheet.of(sheet).model_dump(mode="json"))

    return await write.submit(work)


@router.post("/v1/studies/{study_id:uuid}/prompts", status_code=201, response_model=Prompt)
async def send_prompt(study_id: UUID, body: PromptCreate, write: AdminWrite) -> JSONResponse:
    """The experimenter sends the participant's device a step to show: the next trial's instructions,
    the voice calibration, or a sheet (they answer it on their own device, on its token)."""

    def work(tx: Tx) -> Answer:
        step = Step(body.step)
        p = svc.send_prompt(tx, str(study_id), body.token_name, body.participant, step, body.condition, body.stage)
        return Answer(201, Prompt.of(str(study_id), p).model_dump(mode="json"))

    return await write.submit(work)


@router.get("/v1/prompts/current", response_model=Shown | None)
def current_prompt(store: StoreDep, actor: Reader) -> Shown | None:
    """What the caller's device is to show now (null: nothing): the step the experimenter sent it last."""
    with store.read() as tx:
        shown = svc.shown(tx, actor.name)
    if shown is None:
        return None
    return Shown(
        prompt=Prompt.of(shown.study.id, shown.prompt),
        study_name=shown.study.name,
        conditions=list(shown.study.conditions),
        instruction=shown.instruction,
        calibration=shown.calibration,
        tlx=shown.study.tlx,
    )


@router.post(
    "/v1/prompts/{seq}/done",
    response_model=Prompt,
    responses={409: {"description": "no such open step on this device (finished, or replaced by a newer one)"}},
)
async def prompt_done(seq: int, write: EditorWrite) -> JSONResponse:
    """The participant's device finished the step (read the instructions, spoke the calibration
    prompts, answered the sheet): the experimenter's page sees it."""

    def work(tx: Tx) -> Answer:
        study_id, p = svc.prompt_done(tx, write.actor.name, seq)
        return Answer(200, Prompt.of(study_id, p).model_dump(mode="json"))

    return await write.submit(work)
