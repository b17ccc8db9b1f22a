"""Studies and trials in their projection tables: the rows written from each state, and the reads."""

from __future__ import annotations

import json
from typing import Any

from pydantic import TypeAdapter
from sqlalchemy import Connection, bindparam, select

from ..domain import payloads as P
from ..domain.state import Consent, HeardCommand, Prompt, StudyState, TrialState, audit_of
from .rows import DbRow, audit_from_row
from .schema import studies, trials


class _Body:
    """What a study row keeps as JSON: everything but its name and audit fields."""

    stages: TypeAdapter[tuple[P.StudyStage, ...]] = TypeAdapter(tuple[P.StudyStage, ...])
    participants: TypeAdapter[tuple[P.ParticipantRegistered, ...]] = TypeAdapter(tuple[P.ParticipantRegistered, ...])
    sheets: TypeAdapter[tuple[P.QuestionnaireAnswered, ...]] = TypeAdapter(tuple[P.QuestionnaireAnswered, ...])
    consent: TypeAdapter[tuple[P.ConsentText, ...]] = TypeAdapter(tuple[P.ConsentText, ...])
    consents: TypeAdapter[tuple[Consent, ...]] = TypeAdapter(tuple[Consent, ...])
    instructions: TypeAdapter[tuple[P.Instruction, ...]] = TypeAdapter(tuple[P.Instruction, ...])
    prompts: TypeAdapter[tuple[Prompt, ...]] = TypeAdapter(tuple[Prompt, ...])


_COMMANDS: TypeAdapter[tuple[HeardCommand, ...]] = TypeAdapter(tuple[HeardCommand, ...])


def study_row(s: StudyState) -> dict[str, Any]:
    body = {
        "conditions": list(s.conditions),
        "stages": _Body.stages.dump_python(s.stages, mode="json"),
        "count_ignored": s.count_ignored,
        "allocation_seed": s.allocation_seed,
        "withdrawn": list(s.withdrawn),
        "participants": _Body.participants.dump_python(s.participants, mode="json"),
        "sheets": _Body.sheets.dump_python(s.sheets, mode="json"),
        "consent": _Body.consent.dump_python(s.consent, mode="json"),
        "consents": _Body.consents.dump_python(s.consents, mode="json"),
        "instructions": _Body.instructions.dump_python(s.instructions, mode="json"),
        "tlx": s.tlx,
        "prompts": _Body.prompts.dump_python(s.prompts, mode="json"),
    }
    return {**audit_of(s), "name": s.name, "body": json.dumps(body, separators=(",", ":"))}


def study_from_row(r: DbRow) -> StudyState:
    body = json.loads(r.body)
    return StudyState(
        name=r.name,
        conditions=tuple(body["conditions"]),
        stages=_Body.stages.validate_python(body["stages"]),
        count_ignored=body.get("count_ignored", False),  # rows projected before the rule was declared
        withdrawn=tuple(body.get("withdrawn", ())),
        allocation_seed=body.get("allocation_seed"),
        participants=_Body.participants.validate_python(body["participants"]),
        sheets=_Body.sheets.validate_python(body["sheets"]),
        consent=_Body.consent.validate_python(body.get("consent", [])),  # rows from before consent
        consents=_Body.consents.validate_python(body.get("consents", [])),
        instructions=_Body.instructions.validate_python(body.get("instructions", [])),
        tlx=body.get("tlx"),
        prompts=_Body.prompts.validate_python(body.get("prompts", [])),
        **audit_from_row(r),
    )


def trial_row(s: TrialState) -> dict[str, Any]:
    return {
        **audit_of(s),
        "study_id": s.study_id,
        "participant": s.participant,
        "condition": s.condition,
        "stage": s.stage,
        "token_name": s.token_name,
        "participant_ends": s.participant_ends,
        "practice": s.practice,
        "cleared": json.dumps(list(s.cleared)),
        "ended_seq": s.ended_seq,
        "ended_at": s.ended_at,
        "commands": _COMMANDS.dump_json(s.commands).decode(),
    }


def trial_from_row(r: DbRow) -> TrialState:
    return TrialState(
        study_id=r.study_id,
        participant=r.participant,
        condition=r.condition,
        stage=r.stage,
        token_name=r.token_name,
        participant_ends=bool(r.participant_ends),
        practice=bool(r.practice),
        cleared=tuple(json.loads(r.cleared)),
        ended_seq=r.ended_seq,
        ended_at=r.ended_at,
        commands=_COMMANDS.validate_json(r.commands),
        **audit_from_row(r),
    )


_STUDY_BY_ID = select(studies).where(studies.c.id == bindparam("id"))
_TRIAL_BY_ID = select(trials).where(trials.c.id == bindparam("id"))
_RUNNING_ON = select(trials).where(trials.c.token_name == bindparam("token"), trials.c.ended_seq.is_(None)).limit(1)


def get_study(conn: Connection, study_id: str) -> StudyState | None:
    r = conn.execute(_STUDY_BY_ID, {"id": study_id}).first()
    return study_from_row(r) if r else None


def list_studies(conn: Connection) -> list[StudyState]:
    return [study_from_row(r) for r in conn.execute(select(studies).order_by(studies.c.created_seq))]


def get_trial(conn: Connection, trial_id: str) -> TrialState | None:
    r = conn.execute(_TRIAL_BY_ID, {"id": trial_id}).first()
    return trial_from_row(r) if r else None


def trials_of(conn: Connection, study_id: str) -> list[TrialState]:
    q = select(trials).where(trials.c.study_id == study_id).order_by(trials.c.created_seq)
    return [trial_from_row(r) for r in conn.execute(q)]


def running_trial(conn: Connection, token_name: str) -> TrialState | None:
    """The trial running on a token, if one is (a token runs at most one at a time)."""
    r = conn.execute(_RUNNING_ON, {"token": token_name}).first()
    return trial_from_row(r) if r else None
