"""Current state of each label and beacon, and the pure fold that derives it from events.

The SQLite projection, the rebuild command and time travel all use ``apply`` so that they can
never disagree about what a history means.
"""

from __future__ import annotations

import unicodedata
from dataclasses import dataclass, field, fields, replace
from enum import StrEnum
from typing import Any, TypeVar

from . import payloads as P
from .events import EventType, RecordedEvent, StreamType
from .geometry import Quat, Vec3


@dataclass(frozen=True, slots=True, kw_only=True)
class Audited:
    """What every stream's state records about its own history."""

    id: str
    version: int
    deleted: bool
    created_by: str
    created_seq: int
    updated_seq: int
    created_at: str
    updated_at: str


AUDIT_FIELDS = tuple(f.name for f in fields(Audited))


def audit_of(s: Audited) -> dict[str, Any]:
    """A state's own history by field name: what its row and its wire shape both carry."""
    return {name: getattr(s, name) for name in AUDIT_FIELDS}


@dataclass(frozen=True, slots=True, kw_only=True)
class LabelState(Audited):
    name: str
    aliases: tuple[str, ...]
    position: Vec3


@dataclass(frozen=True, slots=True, kw_only=True)
class BeaconState(Audited):
    position: Vec3
    rotation: Quat
    label_id: str | None


@dataclass(frozen=True, slots=True, kw_only=True)
class NavigationState(Audited):
    """A request to send a robot to a beacon's pose, and what the robot side reported since."""

    beacon_id: str
    robot_id: str | None
    goal_position: Vec3  # the beacon's pose when Go was said, image-target frame
    goal_rotation: Quat
    status: NavigationStatus
    cancel_requested: bool
    feedback: dict[str, float] | None
    error_code: int | None
    error_msg: str | None
    waypoints: tuple[P.Waypoint, ...] = ()  # a route's stops in order; empty for a Go to one beacon
    chosen: str | None = None  # how the robot was chosen where the request named none


@dataclass(frozen=True, slots=True, kw_only=True)
class StudyState(Audited):
    """A study: its conditions and stages, and the participants and answer sheets it has so far."""

    name: str
    conditions: tuple[str, ...]
    stages: tuple[P.StudyStage, ...]
    count_ignored: bool = False  # ignored commands count as actions (declared at creation)
    allocation_seed: int | None = None  # the seed its condition orders are drawn with
    participants: tuple[P.ParticipantRegistered, ...] = ()
    withdrawn: tuple[str, ...] = ()  # codes of participants who withdrew (their data forgotten)
    sheets: tuple[P.QuestionnaireAnswered, ...] = ()
    consent: tuple[P.ConsentText, ...] = ()  # the texts participants agree to, by version
    consents: tuple[Consent, ...] = ()  # each agreement as recorded, in order
    instructions: tuple[P.Instruction, ...] = ()
    tlx: str | None = None  # the NASA-TLX its participants answer: "raw", "weighted", None either
    prompts: tuple[Prompt, ...] = ()  # the latest step sent to each participant's device

    def prompt_for(self, token_name: str) -> Prompt | None:
        return next((p for p in self.prompts if p.token_name == token_name), None)

    def consent_of(self, participant: str) -> Consent | None:
        """The participant's latest recorded consent, if any."""
        return next((c for c in reversed(self.consents) if c.participant == participant), None)


@dataclass(frozen=True, slots=True)
class Prompt:
    """A step the experimenter sent a participant's device, and whether the device finished it."""

    token_name: str
    participant: str
    step: str
    condition: str | None
    stage: str | None
    seq: int
    at: str
    done: bool = False


@dataclass(frozen=True, slots=True)
class Consent:
    """A participant's agreement to one version of the study's consent text, and when."""

    participant: str
    version: str
    at: str  # the event's time (ISO 8601, UTC)
    seq: int


@dataclass(frozen=True, slots=True)
class HeardCommand:
    """A spoken command of a trial: its mode, what came of it, and its request's correlation id
    (the beacon events it made share it)."""

    mode: str
    outcome: str
    correlation_id: str | None
    transcript: str = ""
    reason: str | None = None
    labels: tuple[str, ...] = ()
    timing: P.CommandTiming | None = None
    sealed: str | None = None  # transcript and reason, sealed with the participant's key


@dataclass(frozen=True, slots=True, kw_only=True)
class TrialState(Audited):
    """One participant, condition and stage, bound to the token they use, from start to end."""

    study_id: str
    participant: str
    condition: str
    stage: str
    token_name: str
    participant_ends: bool = False
    practice: bool = False  # never scored; the report lists it apart
    cleared: tuple[str, ...] = ()  # the beacons its start cleared from the room
    ended_seq: int | None = None
    ended_at: str | None = None
    commands: tuple[HeardCommand, ...] = ()

    @property
    def running(self) -> bool:
        return self.ended_seq is None


State = LabelState | BeaconState | NavigationState | StudyState | TrialState


class NavigationStatus(StrEnum):
    REQUESTED = "requested"
    ACCEPTED = "accepted"
    REJECTED = "rejected"
    ACTIVE = "active"
    SUCCEEDED = "succeeded"
    FAILED = "failed"
    CANCELED = "canceled"
    REPLACED = "replaced"  # a newer goal for the same robot took its place (Nav2 preempts)
    SENT = "sent"  # goal_pose mode: published, with no word back from the robot


# The status each robot-side report gives a navigation; its inverse is the report vocabulary.
NAVIGATION_STATUS: dict[EventType, NavigationStatus] = {
    EventType.NAVIGATION_ACCEPTED: NavigationStatus.ACCEPTED,
    EventType.NAVIGATION_REJECTED: NavigationStatus.REJECTED,
    EventType.NAVIGATION_PROGRESSED: NavigationStatus.ACTIVE,
    EventType.NAVIGATION_SUCCEEDED: NavigationStatus.SUCCEEDED,
    EventType.NAVIGATION_FAILED: NavigationStatus.FAILED,
    EventType.NAVIGATION_CANCELED: NavigationStatus.CANCELED,
    EventType.NAVIGATION_REPLACED: NavigationStatus.REPLACED,
    EventType.NAVIGATION_SENT: NavigationStatus.SENT,
}
REPORTS: dict[NavigationStatus, EventType] = {status: etype for etype, status in NAVIGATION_STATUS.items()}
TERMINAL_STATUSES = frozenset(
    {
        NavigationStatus.REJECTED,
        NavigationStatus.SUCCEEDED,
        NavigationStatus.FAILED,
        NavigationStatus.CANCELED,
        NavigationStatus.REPLACED,
        NavigationStatus.SENT,
    }
)


def name_key(name: str) -> str:
    """The form in which two label names count as the same name: "Café" and "Cafe\u0301",
    "ｓｏｆａ" and "sofa" are one name (NFKC, then case folded)."""
    return unicodedata.normalize("NFKC", name).casefold()


def _created(ev: RecordedEvent) -> dict[str, Any]:
    return {
        "id": ev.stream_id,
        "version": ev.version,
        "deleted": False,
        "created_by": ev.meta.actor.name,
        "created_seq": ev.seq,
        "updated_seq": ev.seq,
        "created_at": ev.meta.recorded_at,
        "updated_at": ev.meta.recorded_at,
    }


S = TypeVar("S", bound=Audited)


def _touch(state: S, ev: RecordedEvent, **changes: Any) -> S:
    return replace(state, version=ev.version, updated_seq=ev.seq, updated_at=ev.meta.recorded_at, **changes)


def apply(state: State | None, ev: RecordedEvent) -> State:
    """The state of ``ev``'s stream after ``ev``, given the state before it (None before creation)."""
    p = P.decode(ev.type, ev.payload)
    match p:
        case P.LabelCreated():
            return LabelState(name=p.name, aliases=p.aliases, position=p.position, **_created(ev))
        case P.BeaconCreated():
            return BeaconState(position=p.position, rotation=p.rotation, label_id=p.label_id, **_created(ev))
        case P.NavigationRequested():
            return NavigationState(
                beacon_id=p.beacon_id,
                robot_id=p.robot_id,
                goal_position=p.position,
                goal_rotation=p.rotation,
                status=NavigationStatus.REQUESTED,
                cancel_requested=False,
                feedback=None,
                error_code=None,
                error_msg=None,
                waypoints=p.waypoints,
                chosen=p.chosen,
                **_created(ev),
            )
        case P.StudyCreated():
            return StudyState(
                name=p.name,
                conditions=p.conditions,
                stages=p.stages,
                count_ignored=p.count_ignored,
                allocation_seed=p.allocation_seed,
                consent=p.consent,
                instructions=p.instructions,
                tlx=p.tlx,
                **_created(ev),
            )
        case P.TrialStarted():
            return TrialState(
                study_id=p.study_id,
                participant=p.participant,
                condition=p.condition,
                stage=p.stage,
                token_name=p.token_name,
                participant_ends=p.participant_ends,
                practice=p.practice,
                cleared=p.cleared,
                **_created(ev),
            )
    if state is None:
        raise ValueError(f"{ev.type} at seq {ev.seq} precedes the creation of stream {ev.stream_id}")
    match p:
        case P.LabelRenamed():
            return _touch(state, ev, name=p.name)
        case P.LabelAliasesChanged():
            return _touch(state, ev, aliases=p.aliases)
        case P.LabelMoved():
            return _touch(state, ev, position=p.position)
        case P.BeaconMoved():
            return _touch(state, ev, position=p.position, rotation=p.rotation, label_id=p.label_id)
        case P.ParticipantRegistered():
            assert isinstance(state, StudyState), f"{ev.type} on a {type(state).__name__}"
            return _touch(state, ev, participants=(*state.participants, p))
        case P.QuestionnaireAnswered():
            assert isinstance(state, StudyState), f"{ev.type} on a {type(state).__name__}"
            return _touch(state, ev, sheets=(*state.sheets, p))
        case P.ConsentRecorded():
            assert isinstance(state, StudyState), f"{ev.type} on a {type(state).__name__}"
            agreed = Consent(p.participant, p.version, ev.meta.recorded_at, ev.seq)
            return _touch(state, ev, consents=(*state.consents, agreed))
        case P.PromptSent():
            assert isinstance(state, StudyState), f"{ev.type} on a {type(state).__name__}"
            sent = Prompt(p.token_name, p.participant, p.step, p.condition, p.stage, ev.seq, ev.meta.recorded_at)
            others = tuple(x for x in state.prompts if x.token_name != p.token_name)
            return _touch(state, ev, prompts=(*others, sent))
        case P.PromptDone():
            assert isinstance(state, StudyState), f"{ev.type} on a {type(state).__name__}"
            done = tuple(replace(x, done=True) if x.seq == p.prompt_seq else x for x in state.prompts)
            return _touch(state, ev, prompts=done)
        case P.ParticipantWithdrawn():
            assert isinstance(state, StudyState), f"{ev.type} on a {type(state).__name__}"
            return _touch(state, ev, withdrawn=(*state.withdrawn, p.code))
        case P.CommandHeard():
            assert isinstance(state, TrialState), f"{ev.type} on a {type(state).__name__}"
            heard = HeardCommand(
                p.mode, p.outcome, ev.meta.correlation_id, p.transcript, p.reason, p.labels, p.timing, p.sealed
            )
            return _touch(state, ev, commands=(*state.commands, heard))
        case P.TrialEnded():
            return _touch(state, ev, ended_seq=ev.seq, ended_at=ev.meta.recorded_at)
        case P.NavigationReport():
            status = NAVIGATION_STATUS[ev.type]
            assert isinstance(state, NavigationState), f"{ev.type} on a {type(state).__name__}"
            # The robot side names itself when it takes a request that named no robot.
            robot_id = p.robot_id or state.robot_id
            if status is NavigationStatus.ACTIVE:
                feedback = {
                    "distance_remaining_m": p.distance_remaining_m,
                    "eta_s": p.eta_s,
                    "waypoint": p.waypoint,
                    "recoveries": p.recoveries,
                }
                return _touch(
                    state,
                    ev,
                    status=status,
                    robot_id=robot_id,
                    feedback={k: v for k, v in feedback.items() if v is not None},
                )
            if status in (NavigationStatus.FAILED, NavigationStatus.REJECTED):
                return _touch(
                    state, ev, status=status, robot_id=robot_id, error_code=p.error_code, error_msg=p.error_msg
                )
            return _touch(state, ev, status=status, robot_id=robot_id)
    match ev.type:
        case EventType.LABEL_DELETED | EventType.BEACON_DELETED:
            return _touch(state, ev, deleted=True)
        case EventType.LABEL_RESTORED | EventType.BEACON_RESTORED:
            return _touch(state, ev, deleted=False)
        case EventType.NAVIGATION_CANCEL_REQUESTED:
            return _touch(state, ev, cancel_requested=True)
    raise ValueError(f"unknown event type {ev.type}")


@dataclass
class World:
    """Every stream's state after some prefix of the log (time travel, rebuild)."""

    labels: dict[str, LabelState]
    beacons: dict[str, BeaconState]
    seq: int = 0
    navigations: dict[str, NavigationState] = field(default_factory=dict)
    studies: dict[str, StudyState] = field(default_factory=dict)
    trials: dict[str, TrialState] = field(default_factory=dict)

    @classmethod
    def empty(cls) -> World:
        return cls({}, {})

    def table(self, stream_type: StreamType) -> dict[str, Any]:
        tables: dict[StreamType, dict[str, Any]] = {
            StreamType.LABEL: self.labels,
            StreamType.BEACON: self.beacons,
            StreamType.NAVIGATION: self.navigations,
            StreamType.STUDY: self.studies,
            StreamType.TRIAL: self.trials,
        }
        return tables[stream_type]

    def apply(self, ev: RecordedEvent) -> None:
        table = self.table(ev.stream_type)
        table[ev.stream_id] = apply(table.get(ev.stream_id), ev)
        self.seq = ev.seq
