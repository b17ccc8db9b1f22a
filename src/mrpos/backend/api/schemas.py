"""Wire shapes. Positions and rotations are in the image-target frame, Unity axes, metres."""

from __future__ import annotations

from typing import Annotated, Literal
from uuid import UUID

from fastapi import Response
from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, field_validator

from ..domain.payloads import ROUTE_MAX
from ..inference.requests import Capture
from ..services.interactions import Mode
from ..settings import Strategy
from ..wire import (
    Beacon,
    Event,
    Finite,
    Navigation,
    Quaternion,
    RobotName,
    StrictBool,
    Vector3,
    _In,
    _Out,
)

Name = Annotated[str, Field(min_length=1, max_length=256)]


class LabelCreate(_In):
    id: UUID | None = Field(None, description="client-chosen GUID; generated when absent")
    name: Name
    aliases: list[Name] = Field(default_factory=list, max_length=16, description="other names people use for it")
    position: Vector3


class LabelPatch(_In):
    name: Name | None = None
    aliases: list[Name] | None = Field(None, max_length=16)
    position: Vector3 | None = None


PLACED_IN = "placed by hand: its gesture's press to release, s (a study's generation time in the manual condition)"


class BeaconCreate(_In):
    id: UUID | None = Field(None, description="client-chosen GUID; generated when absent")
    position: Vector3
    rotation: Quaternion | None = Field(None, description="omit to face label_id across the floor")
    label_id: UUID | None = Field(None, description="the MR-label this beacon faces")
    placed_in_s: Finite | None = Field(None, ge=0, le=600, description=PLACED_IN)

    # the service refuses a beacon with neither a rotation nor a label to face: stated as a 'not'
    # (properties hold of absent keys too), which keeps the generated client's type one object
    model_config = ConfigDict(
        json_schema_extra={"not": {"properties": {"rotation": {"type": "null"}, "label_id": {"type": "null"}}}}
    )


class BeaconPatch(_In):
    position: Vector3 | None = None
    rotation: Quaternion | None = None
    label_id: UUID | None = Field(None, description="null stops facing a label")
    placed_in_s: Finite | None = Field(None, ge=0, le=600, description=PLACED_IN)


class UndoResult(BaseModel):
    undone: list[int] = Field(description="seqs of the events taken back")
    events: list[Event] = Field(description="the compensating events appended")


_LIST_ADAPTERS: dict[type, TypeAdapter[list[BaseModel]]] = {}


def json_list(model: type[BaseModel], items: list[BaseModel]) -> Response:
    """A JSON array of ``items`` serialised in one pass by pydantic-core.

    Returning a Response skips FastAPI's re-validation of the response model, which for a list
    of beacons cost several times the serialisation itself (see bench/event_store.py).
    """
    adapter = _LIST_ADAPTERS.get(model) or _LIST_ADAPTERS.setdefault(model, TypeAdapter(list[model]))  # type: ignore[valid-type]  # a list of the model given
    return Response(adapter.dump_json(items), media_type="application/json")


class PointerSample(_In):
    t: Finite = Field(description="seconds since voice onset")
    x: Finite
    y: Finite
    z: Finite


class _Spoken(_In):
    """What a spoken command is heard with: the menu's mode and the pointer while the voice was active."""

    mode: Mode = Field(description="the hand menu's current mode")
    pointer: list[PointerSample] = Field(
        default_factory=list, description="floor hits every 0.1 s while voice was active"
    )

    @field_validator("pointer")
    @classmethod
    def _times_increase(cls, pointer: list[PointerSample]) -> list[PointerSample]:
        for i in range(1, len(pointer)):
            if pointer[i].t <= pointer[i - 1].t:
                raise ValueError(f"pointer sample times must increase; sample {i} is not after sample {i - 1}")
        return pointer


class DraftRequest(_Spoken):
    closes_in_s: Finite = Field(
        0.0,
        ge=0,
        le=2,
        description="how long the client will wait in silence before it ends the command (the web page: 0.35 s "
        "after a pause; 0 for a held Talk key, which ends when let go): the person waits from then, and so "
        "does the time budget",
    )


class DraftResult(_Out):
    draft_id: UUID = Field(description="send it as the command's draft_id (POST /v1/interactions)")
    transcript: str = Field(description="what the audio so far was heard as")
    heard_s: float = Field(description="what understanding it cost the server")
    expires_in_s: float = Field(description="after this the draft is forgotten and the command heard afresh")


class InteractionRequest(_Spoken):
    beacon_id: UUID | None = Field(
        None, description="the beacon the client's raycast hit (take/go/delete), or the taken one (edit)"
    )
    dry_run: StrictBool = Field(False, description="add/edit: return the candidate poses without recording them")
    robot_id: RobotName | None = Field(
        None, description="go: which robot; default: the nearest free one, as for POST .../go"
    )
    capture: Capture = Field(
        Capture.LISTENING,
        description="how the voice was cut: 'hold' when the person held Talk (the sentence was addressed to the "
        "system), 'listening' when voice activity alone cut it",
    )
    draft_id: UUID | None = Field(
        None,
        description="the draft of this command's audio so far (POST /v1/interactions/drafts): what it understood "
        "is used when this audio is the draft's and then only silence, in the same room, pointing at as many "
        "spots; otherwise the command is heard afresh",
    )


class ClusterOut(BaseModel):
    size: int
    centroid: Vector3
    t_first: float
    t_last: float


class CandidatePose(BaseModel):
    position: Vector3
    rotation: Quaternion
    label_id: str
    label: str


class Timing(BaseModel):
    voice_s: float = Field(description="length of the spoken command")
    voice_heard_s: float | None = Field(
        None, description="its voice as the server's voice detection heard it (measured in study trials only)"
    )
    stt_s: float
    extract_s: float
    clustering_s: float = Field(description="clustering and pose calculation")
    total_s: float = Field(description="server time from receiving the command to answering it")
    ahead_s: float = Field(
        0.0,
        description="of stt_s and extract_s, what was done on the command's draft while its voice closed "
        "(POST /v1/interactions/drafts), before total_s began; 0: no draft was used",
    )


class Question(_Out):
    id: UUID = Field(description="answer it with POST /v1/interactions/questions/{id}, or a spoken yes")
    line: str = Field(description="what to show the person, e.g. 'a beacon facing the printer? say yes'")
    expires_in_s: float = Field(description="after this the question is dropped and nothing is made")


class QuestionAnswer(_In):
    answer: Literal["yes", "no"]


class InteractionResult(_Out):
    mode: str
    outcome: str = Field(
        description="created | moved | selected | deleted | navigating | preview | ignored | asked (the candidates "
        "are what a yes would make; nothing is recorded until then)"
    )
    reason: str | None = Field(
        description="why nothing was done (outcome ignored), or what was not (a named place the room lacks)"
    )
    transcript: str
    labels: list[str]
    method: str | None = Field(description="which extraction decided: verified, matcher, llm")
    notes: list[str] = Field(default_factory=list, description="how the speech was read: rescored names, second model")
    beacons: list[Beacon]
    candidates: list[CandidatePose]
    clusters: list[ClusterOut]
    navigation: Navigation | None = Field(None, description="go: the navigation request sent to the robot")
    question: Question | None = Field(None, description="outcome asked: the question, until it expires")
    timing: Timing


class Transcription(BaseModel):
    text: str
    audio_s: float
    stt_s: float


class ExtractRequest(_In):
    text: str = Field(max_length=2000)
    strategy: Strategy | None = Field(None, description="default: the server's")


class ExtractResult(BaseModel):
    labels: list[str]
    method: str
    extract_s: float


class GoRequest(_In):
    robot_id: RobotName | None = Field(None, description="which robot; default: whichever daemon takes it")


class RouteRequest(_In):
    beacon_ids: list[UUID] = Field(
        min_length=2, max_length=ROUTE_MAX, description="the beacons to drive to, in this order; it ends at the last"
    )
    robot_id: RobotName | None = Field(None, description="which robot; default: as for a Go")
