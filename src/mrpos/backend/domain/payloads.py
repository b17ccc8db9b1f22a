"""The payload of every event type, written once: what the writers record, what ``apply`` reads,
what undo swaps, what the projector and the daemon consume, and what the OpenAPI document shows.

Each class is frozen; ``encode``/``decode`` are the one serialiser (a pydantic ``TypeAdapter`` per
type). A payload carries the previous values of what it changes, so its compensating event is
derived from the event alone (``reversed``), never from a replay.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, ClassVar

from pydantic import TypeAdapter

from .events import EventType, NewEvent, StreamType
from .geometry import Quat, Vec3


@dataclass(frozen=True, slots=True)
class LabelCreated:
    name: str
    position: Vec3
    aliases: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class LabelRenamed:
    SWAPS: ClassVar = (("name", "previous_name"),)
    name: str
    previous_name: str


@dataclass(frozen=True, slots=True)
class LabelAliasesChanged:
    SWAPS: ClassVar = (("aliases", "previous_aliases"),)
    aliases: tuple[str, ...]
    previous_aliases: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class LabelMoved:
    SWAPS: ClassVar = (("position", "previous_position"),)
    position: Vec3
    previous_position: Vec3


@dataclass(frozen=True, slots=True)
class Nothing:
    """The payload of an event whose type says it all (deleted, restored, cancel requested)."""


@dataclass(frozen=True, slots=True)
class BeaconCreated:
    OMIT_IF_NONE: ClassVar = ("placed_in_s",)
    position: Vec3
    rotation: Quat
    label_id: str | None = None
    placed_in_s: float | None = None  # placed by hand: its gesture's press to release (s)


@dataclass(frozen=True, slots=True)
class BeaconMoved:
    SWAPS: ClassVar = (
        ("position", "previous_position"),
        ("rotation", "previous_rotation"),
        ("label_id", "previous_label_id"),
    )
    position: Vec3
    rotation: Quat
    label_id: str | None
    previous_position: Vec3
    previous_rotation: Quat
    previous_label_id: str | None
    OMIT_IF_NONE: ClassVar = ("placed_in_s",)
    placed_in_s: float | None = None  # moved by hand: its gesture's press to release (s)


ROUTE_MAX = 50  # stops in one route


@dataclass(frozen=True, slots=True)
class Waypoint:
    """One stop of a route: a beacon and its pose when the route was asked for."""

    beacon_id: str
    position: Vec3
    rotation: Quat


@dataclass(frozen=True, slots=True)
class NavigationRequested:
    """Go: the goal is the beacon's pose when it was said (image-target frame). A route also
    lists every stop in order (``waypoints``, two or more); its goal is the last of them."""

    beacon_id: str
    position: Vec3
    rotation: Quat
    robot_id: str | None = None
    waypoints: tuple[Waypoint, ...] = ()
    chosen: str | None = None  # how the server chose the robot where the request named none


@dataclass(frozen=True, slots=True)
class NavigationReport:
    """What the robot side said (accepted, sent, active, succeeded, failed, rejected, canceled,
    replaced). Only the fields it gave are recorded."""

    OMIT_NONE: ClassVar = True
    robot_id: str | None = None
    distance_remaining_m: float | None = None
    eta_s: float | None = None
    waypoint: int | None = None  # a route's stop being driven to, counted from 0
    recoveries: int | None = None  # Nav2's number_of_recoveries so far in this drive
    error_code: int | None = None
    error_msg: str | None = None
    replaced_by: str | None = None  # replaced: the navigation that took its place


@dataclass(frozen=True, slots=True)
class StageTarget:
    """Where a stage wants a beacon (image-target frame, on the floor), its heading (Unity yaw,
    degrees) and optionally the label it faces."""

    position: Vec3
    yaw_deg: float
    label_id: str | None = None


@dataclass(frozen=True, slots=True)
class StudyStage:
    name: str
    targets: tuple[StageTarget, ...]


@dataclass(frozen=True, slots=True)
class ConsentText:
    """What a participant agrees to, by version: a study keeps each text it ever asked consent to."""

    version: str
    text: str


@dataclass(frozen=True, slots=True)
class Instruction:
    """What the participant's device shows before a trial: for one condition, and one stage or
    every stage (None)."""

    condition: str
    text: str
    stage: str | None  # written out, never defaulted: the event's schema and the API's are one


@dataclass(frozen=True, slots=True)
class StudyCreated:
    name: str
    conditions: tuple[str, ...]
    stages: tuple[StudyStage, ...]
    # declared when the study is made, never changed: whether a spoken command that made or moved
    # nothing (ignored, or asked about and not confirmed) counts as an Add or Edit action. The
    # paper counts the actions performed; ignored commands have a column of their own.
    count_ignored: bool = False
    # the seed of the condition orders' allocation (study.allocation); None: a study made before
    # allocations were seeded, whose participants took the balanced square's rows in turn
    allocation_seed: int | None = None
    # the consent texts participants agree to; () for a study made before consent was recorded,
    # whose trials start without one
    consent: tuple[ConsentText, ...] = ()
    instructions: tuple[Instruction, ...] = ()
    tlx: str | None = None  # "raw" or "weighted": the NASA-TLX the participant answers; None: either


@dataclass(frozen=True, slots=True)
class PromptSent:
    """The experimenter sent the participant's device (``token_name``) a step to show: the trial's
    instructions, the voice calibration, or a sheet to answer ("none" clears it)."""

    token_name: str
    participant: str
    step: str  # study.Step
    condition: str | None = None
    stage: str | None = None


@dataclass(frozen=True, slots=True)
class PromptDone:
    """The participant's device finished the step sent at ``prompt_seq``."""

    token_name: str
    prompt_seq: int


@dataclass(frozen=True, slots=True)
class ConsentRecorded:
    """A participant agreed to the study's consent text of ``version`` (the event's time is when)."""

    participant: str
    version: str


@dataclass(frozen=True, slots=True)
class ParticipantRegistered:
    """A participant by code (never a name) and the order of conditions proposed for them."""

    code: str
    order: tuple[str, ...]
    slot: int | None = None  # the allocation slot the order came from; None: the experimenter chose it


@dataclass(frozen=True, slots=True)
class QuestionnaireAnswered:
    participant: str
    condition: str
    instrument: str  # questionnaires.Instrument
    answers: tuple[int, ...]
    score: float
    pairs: tuple[str, ...] = ()  # a weighted NASA-TLX's 15 choices
    raw: float | None = None  # a weighted NASA-TLX's unweighted mean
    text: str = ""  # the overall questionnaire's free answer (why that method)
    # answers, pairs, score and raw sealed with the participant's key (personal.py): then the
    # fields above are empty (answers (), score 0); None for a sheet recorded open
    sealed: str | None = None


@dataclass(frozen=True, slots=True)
class ParticipantWithdrawn:
    """A participant withdrew: their key is destroyed, so what was sealed with it is unreadable."""

    code: str


@dataclass(frozen=True, slots=True)
class TrialStarted:
    study_id: str
    participant: str
    condition: str
    stage: str
    token_name: str
    participant_ends: bool = False  # the experimenter lets the participant say they are done
    practice: bool = False  # a practice round: never scored, listed apart in the report
    # the beacons standing when it started, deleted (events before this one) so that each trial
    # starts in a clean room; ending it may bring them back
    cleared: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class TrialEnded:
    """``restored``: the beacons brought back as they stood before the trial; ``removed``: the trial's
    own that were deleted to make room for them (events after this one)."""

    restored: tuple[str, ...] = ()
    removed: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class CommandTiming:
    """How long a spoken command took, in seconds: its voice as the client cut it and as the
    server's voice detection heard it (Silero; None where it was not measured), and the server's
    steps — the paper's Table V (voice, STT, LLM, clustering)."""

    voice_s: float
    voice_heard_s: float | None
    stt_s: float
    extract_s: float  # the paper's "LLM": finding the places in what was heard
    clustering_s: float
    total_s: float  # the server's, from receiving the command to answering it
    # of stt_s and extract_s, what was done on the command's draft while its voice closed (within
    # voice_s, before total_s); 0: no draft was used (CommandHeard v1, before drafts, reads as 0)
    ahead_s: float

    @property
    def generation_s(self) -> float:
        """The paper's measure for a spoken command: its voice plus the processing after it."""
        return self.voice_s + self.stt_s + self.extract_s + self.clustering_s - self.ahead_s


@dataclass(frozen=True, slots=True)
class CommandHeard:
    """A spoken command of a running trial, whatever came of it (an ignored one is a cost of the
    method too). Its request's other events share its correlation id."""

    mode: str
    outcome: str
    transcript: str
    reason: str | None = None
    beacon_ids: tuple[str, ...] = ()
    labels: tuple[str, ...] = ()  # the places it named, as taken (recorded since the timing, too)
    timing: CommandTiming | None = None  # None: recorded before commands were timed
    # the transcript and the reason (which quotes it) sealed with the participant's key; then
    # those fields are empty; None for a command recorded open
    sealed: str | None = None


Payload = (
    LabelCreated
    | LabelRenamed
    | LabelAliasesChanged
    | LabelMoved
    | Nothing
    | BeaconCreated
    | BeaconMoved
    | NavigationRequested
    | NavigationReport
    | StudyCreated
    | ParticipantRegistered
    | ParticipantWithdrawn
    | QuestionnaireAnswered
    | TrialStarted
    | TrialEnded
    | CommandHeard
    | ConsentRecorded
    | PromptSent
    | PromptDone
)

PAYLOAD_TYPES: dict[EventType, type] = {
    EventType.LABEL_CREATED: LabelCreated,
    EventType.LABEL_RENAMED: LabelRenamed,
    EventType.LABEL_ALIASES_CHANGED: LabelAliasesChanged,
    EventType.LABEL_MOVED: LabelMoved,
    EventType.LABEL_DELETED: Nothing,
    EventType.LABEL_RESTORED: Nothing,
    EventType.BEACON_CREATED: BeaconCreated,
    EventType.BEACON_MOVED: BeaconMoved,
    EventType.BEACON_DELETED: Nothing,
    EventType.BEACON_RESTORED: Nothing,
    EventType.NAVIGATION_REQUESTED: NavigationRequested,
    EventType.NAVIGATION_CANCEL_REQUESTED: Nothing,
    EventType.NAVIGATION_ACCEPTED: NavigationReport,
    EventType.NAVIGATION_REJECTED: NavigationReport,
    EventType.NAVIGATION_PROGRESSED: NavigationReport,
    EventType.NAVIGATION_SUCCEEDED: NavigationReport,
    EventType.NAVIGATION_FAILED: NavigationReport,
    EventType.NAVIGATION_CANCELED: NavigationReport,
    EventType.NAVIGATION_REPLACED: NavigationReport,
    EventType.NAVIGATION_SENT: NavigationReport,
    EventType.STUDY_CREATED: StudyCreated,
    EventType.PARTICIPANT_REGISTERED: ParticipantRegistered,
    EventType.PARTICIPANT_WITHDRAWN: ParticipantWithdrawn,
    EventType.QUESTIONNAIRE_ANSWERED: QuestionnaireAnswered,
    EventType.TRIAL_STARTED: TrialStarted,
    EventType.COMMAND_HEARD: CommandHeard,
    EventType.TRIAL_ENDED: TrialEnded,
    EventType.CONSENT_RECORDED: ConsentRecorded,
    EventType.PROMPT_SENT: PromptSent,
    EventType.PROMPT_DONE: PromptDone,
}
_ADAPTERS: dict[type, TypeAdapter[Any]] = {cls: TypeAdapter(cls) for cls in set(PAYLOAD_TYPES.values())}


def encode(payload: Payload) -> dict[str, Any]:
    """The JSON object recorded (and sent to clients) for ``payload``."""
    cls = type(payload)
    data: dict[str, Any] = _ADAPTERS[cls].dump_python(
        payload, mode="json", exclude_none=getattr(cls, "OMIT_NONE", False)
    )
    for name in getattr(cls, "OMIT_IF_NONE", ()):  # fields added later: left out where unset, as before them
        if data.get(name, 0) is None:
            del data[name]
    return data


def decode(event_type: EventType, data: dict[str, Any]) -> Payload:
    """``data`` (an event's recorded payload, upcast to the current schema) as its typed payload."""
    payload: Payload = _ADAPTERS[PAYLOAD_TYPES[event_type]].validate_python(data)
    return payload


def new_event(
    stream_id: str,
    stream_type: StreamType,
    version: int,
    event_type: EventType,
    payload: Payload,
    undoes_seq: int | None = None,
) -> NewEvent:
    """An event to record, its payload checked against its type and encoded once."""
    expected = PAYLOAD_TYPES[event_type]
    if type(payload) is not expected:
        raise TypeError(f"{event_type} carries a {expected.__name__}, not a {type(payload).__name__}")
    return NewEvent(stream_id, stream_type, version, event_type, encode(payload), undoes_seq=undoes_seq)


def reversed_change(payload: Payload) -> Payload | None:
    """The payload that takes a change back (its values and previous values swapped), or None for an
    event that is not a change of values (created, deleted, restored: undone by the opposite event)."""
    swaps = getattr(type(payload), "SWAPS", None)
    if swaps is None:
        return None
    return replace(
        payload,
        **{
            k: v for now, before in swaps for k, v in ((now, getattr(payload, before)), (before, getattr(payload, now)))
        },
    )


def json_schemas(ref_template: str = "#/components/schemas/{model}") -> tuple[dict[str, Any], dict[str, Any]]:
    """Each payload class's JSON schema by class name, the event types that carry it, and the
    schemas they refer to (Vec3, Quat), for the OpenAPI document."""
    schemas: dict[str, Any] = {}
    shared: dict[str, Any] = {}
    for cls, adapter in sorted(_ADAPTERS.items(), key=lambda kv: kv[0].__name__):
        schema = adapter.json_schema(mode="serialization", ref_template=ref_template)
        shared.update(schema.pop("$defs", {}))
        carried_by = [t.value for t, c in PAYLOAD_TYPES.items() if c is cls]
        schema["description"] = (schema.get("description", "") + f" Carried by: {', '.join(carried_by)}.").strip()
        schemas[cls.__name__] = schema
    return schemas, shared
