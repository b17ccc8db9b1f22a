"""Wire shapes of studies, participants, trials and answer sheets (image-target frame, Unity axes)."""

from __future__ import annotations

from dataclasses import asdict
from typing import Annotated, Literal
from uuid import UUID

from pydantic import Field, StrictBool

from ..domain import payloads as P
from ..domain.state import Consent as StudyConsent
from ..domain.state import HeardCommand, StudyState, TrialState
from ..domain.state import Prompt as StudyPrompt
from ..domain.study import TrialMetrics
from ..wire import WHOLE, Finite, StrictInt, Vector3, _In, _Out
from .schemas import Name

ConditionName = Literal["mrpos", "manual"]
Code = str
CODE_FIELD = Field(pattern=r"^[A-Za-z0-9_-]{1,32}$", description="a participant's code (never a name)")


class TargetIn(_In):
    position: Vector3 = Field(description="where the beacon should stand (the floor is y = 0)")
    yaw_deg: Finite = Field(description="its heading, Unity yaw: 0 faces +z, 90 faces +x")
    label_id: UUID | None = Field(None, description="the label it should face, if any")

    def to_domain(self) -> P.StageTarget:
        return P.StageTarget(self.position.to_domain(), self.yaw_deg, str(self.label_id) if self.label_id else None)


class StageIn(_In):
    name: Name
    targets: list[TargetIn] = Field(min_length=1, max_length=32)

    def to_domain(self) -> P.StudyStage:
        return P.StudyStage(self.name, tuple(t.to_domain() for t in self.targets))


class ConsentTextIn(_In):
    version: str = Field(min_length=1, max_length=64, pattern=r"^\S(.*\S)?$", description="e.g. 'ethics-2027-03 v2'")
    text: str = Field(min_length=1, max_length=20_000, description="what the participant agrees to, as shown")

    def to_domain(self) -> P.ConsentText:
        return P.ConsentText(self.version, self.text)


class InstructionIn(_In):
    condition: ConditionName
    stage: Name | None = Field(None, description="the stage it is for; null: every stage of the condition")
    text: str = Field(min_length=1, max_length=4000, description="what the participant's device shows before the trial")

    def to_domain(self) -> P.Instruction:
        return P.Instruction(self.condition, self.text, self.stage)


StepName = Literal["instructions", "calibration", "sus", "nasa-tlx", "demographics", "overall", "none"]


class PromptCreate(_In):
    token_name: str = Field(min_length=1, max_length=64, description="the participant's device (its token's name)")
    participant: Code = CODE_FIELD
    step: StepName = Field(
        description="instructions (the trial's, for condition and stage), calibration (the paper's voice prompts), "
        "a sheet to answer (sus, nasa-tlx after a condition; demographics, overall once), or none (clear it)"
    )
    condition: ConditionName | None = Field(None, description="for instructions, sus and nasa-tlx")
    stage: Name | None = Field(None, description="for instructions: the stage's own, where the study has one")


class Prompt(_Out):
    study_id: str
    token_name: str
    participant: str
    step: str
    condition: str | None
    stage: str | None
    seq: int = Field(description="the event that sent it: what POST /v1/prompts/{seq}/done names")
    at: str
    done: bool

    @classmethod
    def of(cls, study_id: str, p: StudyPrompt) -> Prompt:
        return cls(study_id=study_id, **asdict(p))


class Shown(_Out):
    """What the participant's device shows now."""

    prompt: Prompt
    study_name: str
    conditions: list[str] = Field(description="the study's conditions (the overall questionnaire's choices)")
    instruction: str | None = Field(description="the trial's instruction (step instructions)")
    calibration: list[str] = Field(description="the voice calibration's prompts, each place of the room once")
    tlx: str | None = Field(description="the study's NASA-TLX: raw, weighted, or null (either)")


class StudyCreate(_In):
    id: UUID | None = Field(None, description="client-chosen GUID; generated when absent")
    name: Name
    conditions: list[ConditionName] = Field(
        min_length=1, max_length=2, description="each once", json_schema_extra={"uniqueItems": True}
    )
    stages: list[StageIn] = Field(min_length=1, max_length=16)
    consent: list[ConsentTextIn] = Field(
        default_factory=list,
        max_length=16,
        description="the consent texts participants agree to, each version once; absent: the kit's template "
        "(marked TEMPLATE), to be replaced by the text your ethics board approved",
    )
    instructions: list[InstructionIn] = Field(
        default_factory=list,
        max_length=64,
        description="what the participant's device shows before a trial, per condition (and stage); absent: the kit's",
    )
    tlx: Literal["raw", "weighted"] | None = Field(
        None, description="the NASA-TLX its participants answer (weighted: with the 15 pairwise choices); null: either"
    )
    allocation_seed: Annotated[int, Field(strict=True, ge=0, lt=2**31), WHOLE] | None = Field(
        None,
        description="the seed of the participants' condition orders (permuted blocks of the balanced square); "
        "recorded, drawn at random when absent",
    )
    count_ignored: StrictBool = Field(
        False,
        description="whether spoken commands that made or moved nothing (ignored, or asked and not confirmed) count "
        "as Add and Edit actions; declared here, never changed (default: the paper's count of actions performed, "
        "ignored commands in a column of their own)",
    )


class Withdrawal(_Out):
    participant: str
    key_destroyed: bool = Field(description="whether a key was destroyed (none: nothing of theirs was sealed yet)")
    answers_dropped: int = Field(description="stored answers of requests that recorded their words or sheets")


class ParticipantCreate(_In):
    code: Code = CODE_FIELD
    order: list[ConditionName] | None = Field(
        None, description="the conditions in the order they meet them; by default the next counterbalanced order"
    )


class TrialCreate(_In):
    participant: Code = CODE_FIELD
    condition: ConditionName
    stage: Name
    token_name: str = Field(min_length=1, max_length=64, description="the headset token the participant uses")
    participant_ends: bool = Field(False, strict=True, description="the participant may say they are done (ends it)")
    practice: bool = Field(False, strict=True, description="a practice round: never scored, listed apart in the report")
    clear_room: bool = Field(
        True,
        strict=True,
        description="delete the beacons standing first (as events: undo and history stay true), so the trial "
        "starts in a clean room; labels stay",
    )


class TrialEnd(_In):
    restore: bool = Field(
        False,
        strict=True,
        description="the experimenter's: bring back the beacons the trial's start cleared and delete those made since "
        "(after the end, so the trial's metrics keep them)",
    )


class ConsentCreate(_In):
    version: str = Field(min_length=1, max_length=64, description="the version of the study's consent text agreed to")


class QuestionnaireCreate(_In):
    participant: Code = CODE_FIELD
    condition: ConditionName | None = Field(
        None, description="the condition a SUS or NASA-TLX is about; none for demographics and overall"
    )
    instrument: Literal["sus", "nasa-tlx", "demographics", "overall"]
    answers: list[StrictInt | None] = Field(
        max_length=16,
        description="SUS: its 10 items, 1-5; NASA-TLX: mental, physical, temporal, performance, effort "
        "and frustration, 0-100 in steps of 5; demographics: age (years), prior experience with ROS and with "
        "VR/AR/MR, 1 (none) to 5 (expert); overall: the preferred method's index in the study's conditions; "
        "null for an item left unanswered, which refuses the sheet naming it (there is no default answer)",
    )
    pairs: list[str | None] | None = Field(
        None,
        max_length=16,
        description="a weighted NASA-TLX: the subscale chosen in each of its 15 pairs (null: not chosen, refused)",
    )
    text: str = Field("", max_length=4000, description="the overall questionnaire's free answer: why that method")


class Target(_Out):
    position: Vector3
    yaw_deg: float
    label_id: str | None


class Stage(_Out):
    name: str
    targets: list[Target]

    @classmethod
    def of(cls, s: P.StudyStage) -> Stage:
        targets = [Target(position=Vector3.of(t.position), yaw_deg=t.yaw_deg, label_id=t.label_id) for t in s.targets]
        return cls(name=s.name, targets=targets)


class Consent(_Out):
    participant: str
    version: str
    at: str = Field(description="when it was recorded (ISO 8601, UTC)")


class Participant(_Out):
    code: str
    order: list[str]
    slot: int | None = Field(None, description="the allocation slot its order came from; null: the experimenter's")
    consent: Consent | None = Field(None, description="their latest recorded consent; null: none yet")


class Sheet(_Out):
    participant: str
    condition: str
    instrument: str
    answers: list[int]
    pairs: list[str]
    score: float = Field(description="SUS 0-100, NASA-TLX 0-100; 0 for demographics and overall (no scale)")
    raw: float | None = Field(description="a weighted NASA-TLX's unweighted mean")
    text: str = Field("", description="the overall questionnaire's free answer")

    @classmethod
    def of(cls, s: P.QuestionnaireAnswered) -> Sheet:
        return cls(
            participant=s.participant,
            condition=s.condition,
            instrument=s.instrument,
            answers=list(s.answers),
            pairs=list(s.pairs),
            score=s.score,
            raw=s.raw,
            text=s.text,
        )


class Study(_Out):
    id: str
    name: str
    conditions: list[str]
    stages: list[Stage]
    count_ignored: bool
    allocation_seed: int | None = Field(description="the seed the condition orders were drawn with")
    participants: list[Participant]
    withdrawn: list[str] = Field(description="codes of participants who withdrew; their words and sheets are forgotten")
    sheets: list[Sheet]
    consent: list[P.ConsentText] = Field(description="the consent texts participants agree to, by version")
    consents: list[Consent] = Field(description="every consent recorded, in order")
    instructions: list[P.Instruction] = Field(description="what the participant's device shows before a trial")
    tlx: str | None = Field(description="the NASA-TLX its participants answer: raw, weighted, or null (either)")
    prompts: list[Prompt] = Field(description="the step last sent to each participant's device, and whether it is done")
    version: int
    created_by: str
    created_at: str

    @classmethod
    def of(cls, s: StudyState) -> Study:
        def agreed(c: StudyConsent | None) -> Consent | None:
            return None if c is None else Consent(participant=c.participant, version=c.version, at=c.at)

        return cls(
            id=s.id,
            name=s.name,
            conditions=list(s.conditions),
            stages=[Stage.of(st) for st in s.stages],
            count_ignored=s.count_ignored,
            allocation_seed=s.allocation_seed,
            withdrawn=list(s.withdrawn),
            participants=[
                Participant(code=p.code, order=list(p.order), slot=p.slot, consent=agreed(s.consent_of(p.code)))
                for p in s.participants
            ],
            sheets=[Sheet.of(x) for x in s.sheets],
            consent=list(s.consent),
            consents=[a for c in s.consents if (a := agreed(c)) is not None],
            instructions=list(s.instructions),
            tlx=s.tlx,
            prompts=[Prompt.of(s.id, p) for p in s.prompts],
            version=s.version,
            created_by=s.created_by,
            created_at=s.created_at,
        )


class PresetInstruction(_Out):
    """An instruction as POST /v1/studies takes it back (InstructionIn's fields, typed alike)."""

    condition: ConditionName
    stage: str | None
    text: str


class Preset(_Out):
    """A study to create (POST /v1/studies takes it as it is, or edited): typed as StudyCreate is,
    so a client passes it on without retyping it."""

    name: str
    conditions: list[ConditionName]
    stages: list[Stage]
    consent: list[P.ConsentText] = Field(description="the kit's template: replace it with your ethics board's text")
    instructions: list[PresetInstruction]
    tlx: Literal["raw", "weighted"] | None


class TargetScore(_Out):
    target: int = Field(description="its index in the stage, from 0")
    beacon_id: str | None = Field(description="the beacon assigned to it; none: missing")
    location_error_m: float | None
    rotation_error_deg: float | None


class Metrics(_Out):
    duration_s: float = Field(description="completion time: the trial's start to its end")
    generation_s: float | None = Field(
        description="the paper's time to generate all beacons: each spoken command's voice plus processing, "
        "summed (None: no command was timed, as in a manual trial)"
    )
    adds: int
    edits: int
    undos: int
    deletes: int
    ignored: int
    refused: int = Field(description="spoken commands refused because the trial is a manual one (attempts)")
    missing: int
    extra: int
    location_error_mean_m: float | None
    rotation_error_mean_deg: float | None
    targets: list[TargetScore]

    @classmethod
    def of(cls, m: TrialMetrics) -> Metrics:
        return cls(
            duration_s=m.duration_s,
            generation_s=m.generation_s,
            adds=m.adds,
            edits=m.edits,
            undos=m.undos,
            deletes=m.deletes,
            ignored=m.ignored,
            refused=m.refused,
            missing=m.missing,
            extra=m.extra,
            location_error_mean_m=m.location_error_mean,
            rotation_error_mean_deg=m.rotation_error_mean,
            targets=[
                TargetScore(
                    target=t.target,
                    beacon_id=t.beacon_id,
                    location_error_m=t.location_error_m,
                    rotation_error_deg=t.rotation_error_deg,
                )
                for t in m.targets
            ],
        )


class Command(_Out):
    mode: str
    outcome: str
    transcript: str
    reason: str | None
    labels: list[str] = Field(description="the places it named, as taken")
    timing: P.CommandTiming | None = Field(description="its voice and the server's steps (s); None before timing")

    @classmethod
    def of(cls, c: HeardCommand) -> Command:
        return cls(
            mode=c.mode,
            outcome=c.outcome,
            transcript=c.transcript,
            reason=c.reason,
            labels=list(c.labels),
            timing=c.timing,
        )


class Trial(_Out):
    id: str
    study_id: str
    participant: str
    condition: str
    stage: str
    token_name: str
    participant_ends: bool
    practice: bool = Field(description="a practice round: never scored, listed apart in the report")
    cleared: list[str] = Field(description="the beacons its start cleared from the room")
    running: bool
    started_at: str
    ended_at: str | None
    commands: list[Command]
    metrics: Metrics = Field(description="so far, while it runs")

    @classmethod
    def of(cls, t: TrialState, m: TrialMetrics) -> Trial:
        return cls(
            id=t.id,
            study_id=t.study_id,
            participant=t.participant,
            condition=t.condition,
            stage=t.stage,
            token_name=t.token_name,
            participant_ends=t.participant_ends,
            practice=t.practice,
            cleared=list(t.cleared),
            running=t.running,
            started_at=t.created_at,
            ended_at=t.ended_at,
            commands=[Command.of(c) for c in t.commands],
            metrics=Metrics.of(m),
        )
