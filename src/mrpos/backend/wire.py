"""The shapes that cross the wire between the backend and a robot's daemon — the event stream,
the state, navigations and robots it reads, the reports, poses, conditions, maps and plans it
sends — and the geometry and event shapes the rest of the API builds on. Only pydantic and the
domain: the daemon imports this module, never the API's routes or services.

Positions and rotations are in the image-target frame, Unity axes, metres."""

from __future__ import annotations

from dataclasses import asdict
from typing import Annotated, Any, Literal
from uuid import UUID

from pydantic import AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field

from .domain import robots as reported
from .domain.events import RecordedEvent
from .domain.geometry import MIN_QUAT_COMPONENT, Quat, Vec3
from .domain.payloads import ROUTE_MAX
from .domain.state import REPORTS, BeaconState, LabelState, NavigationState, NavigationStatus, audit_of

# Numbers are numbers: strict refuses true and "1.5" (an int is a number and is taken).
Finite = Annotated[float, Field(allow_inf_nan=False, strict=True)]


def _whole(value: object) -> object:
    """2.0 is the integer 2 in JSON Schema's eyes (and in many clients' JSON writers)."""
    return int(value) if isinstance(value, float) and value.is_integer() else value


# An integer is a number with no fraction: true, "2" and 2.5 are refused. A bounded one states its
# bounds before the validator, `Annotated[int, Field(strict=True, ge=0), WHOLE]`: bounds put after
# it (or on `StrictInt | None`) reach the schema as pydantic's own "ge", which JSON Schema does
# not know, and clients and schemathesis would not see them (tests/api/test_openapi.py).
WHOLE = BeforeValidator(_whole)
StrictInt = Annotated[int, Field(strict=True), WHOLE]

StrictBool = Annotated[bool, Field(strict=True)]

# a robot as requests name it (Go, routes, spoken commands, reports); None where any may be meant
RobotName = Annotated[str, Field(max_length=64)]


class _In(BaseModel):
    # An unknown field is more likely a typo than something to ignore silently.
    model_config = ConfigDict(extra="forbid")


class _Out(BaseModel):
    # An answer always carries every field, defaults included: the schema says so, and the
    # clients' generated types (clients/web/src/contract.ts) need not guard against absent ones.
    model_config = ConfigDict(json_schema_serialization_defaults_required=True)


class Vector3(_In):
    x: Finite
    y: Finite
    z: Finite

    def to_domain(self) -> Vec3:
        return Vec3(self.x, self.y, self.z)

    @classmethod
    def of(cls, v: Vec3) -> Vector3:
        return cls.model_construct(x=v.x, y=v.y, z=v.z)


def _not_zero(schema: dict[str, Any]) -> None:
    """Not every component within MIN_QUAT_COMPONENT of 0, as normalised() requires (a ``not``:
    generated clients read it as no constraint on the type, where an ``anyOf`` made a union)."""
    near = {"exclusiveMinimum": -MIN_QUAT_COMPONENT, "exclusiveMaximum": MIN_QUAT_COMPONENT}
    schema["not"] = {"properties": {axis: near for axis in "xyzw"}}


class Quaternion(_In):
    """Any non-zero finite quaternion is accepted and normalised."""

    model_config = ConfigDict(extra="forbid", json_schema_extra=_not_zero)

    x: Finite
    y: Finite
    z: Finite
    w: Finite

    def to_domain(self) -> Quat:
        return Quat(self.x, self.y, self.z, self.w)

    @classmethod
    def of(cls, q: Quat) -> Quaternion:
        return cls.model_construct(x=q.x, y=q.y, z=q.z, w=q.w)


class Audited(BaseModel):
    """What every stream's state says of its own history (the domain's ``Audited``)."""

    id: str
    version: int
    deleted: bool
    created_by: str
    created_at: str
    updated_at: str
    created_seq: int
    updated_seq: int


class Label(Audited):
    name: str
    aliases: list[str]
    position: Vector3

    @classmethod
    def of(cls, s: LabelState) -> Label:
        # model_construct: the domain state is already valid, and lists of these are hot paths
        return cls.model_construct(**audit_of(s), name=s.name, aliases=list(s.aliases), position=Vector3.of(s.position))


class Beacon(Audited):
    position: Vector3
    rotation: Quaternion
    label_id: str | None

    @classmethod
    def of(cls, s: BeaconState) -> Beacon:
        return cls.model_construct(
            **audit_of(s), position=Vector3.of(s.position), rotation=Quaternion.of(s.rotation), label_id=s.label_id
        )


class EventActor(BaseModel):
    name: str = Field(description="the token's name (or the local operator's, for CLI work)")
    role: str


class EventMetadata(BaseModel):
    actor: EventActor
    recorded_at: str = Field(description="ISO 8601, UTC")
    correlation_id: str | None = Field(description="events of one request share it")
    idempotency_key: str | None
    undoes: int | None = Field(description="the seq this compensating event takes back; null for an original change")


class Event(BaseModel):
    seq: int
    stream_id: str
    stream_type: str
    version: int
    type: str
    schema_version: int
    payload: dict[str, Any]
    metadata: EventMetadata

    @classmethod
    def of(cls, e: RecordedEvent) -> Event:
        return cls(**e.as_dict())


LOG_DESCRIPTION = (
    "the id of the event log: a database made anew starts a new log whose seqs begin again at 1, "
    "so a cursor kept from another log id must be dropped and the state read again"
)


class EventPage(BaseModel):
    log: str = Field(description=LOG_DESCRIPTION)
    events: list[Event]
    head: int = Field(description="seq of the latest event in the log")
    next_after: int | None = Field(description="pass as ?after= for the next page; null when this page is the end")


class State(BaseModel):
    log: str = Field(description=LOG_DESCRIPTION)
    seq: int = Field(description="the state is as it was right after this event")
    labels: list[Label]
    beacons: list[Beacon]


class Pose(BaseModel):
    position: Vector3
    rotation: Quaternion

    @classmethod
    def of(cls, position: Vec3, rotation: Quat) -> Pose:
        return cls.model_construct(position=Vector3.of(position), rotation=Quaternion.of(rotation))


class RouteStop(BaseModel):
    """One stop of a route, as the API shows it (the event's payload calls it a Waypoint)."""

    beacon_id: str
    pose: Pose = Field(description="the beacon's pose when the route was asked for, image-target frame")


class Navigation(BaseModel):
    id: str
    beacon_id: str
    robot_id: str | None
    goal: Pose = Field(description="the beacon's pose when Go was said, image-target frame; a route's last stop")
    waypoints: list[RouteStop] = Field(description="a route's stops in order; empty for a Go to one beacon")
    chosen: str | None = Field(
        None,
        description="how the server chose the robot where the request named none: the nearest free one, by the "
        "length of its path on its own map where that map is known, else in a straight line (which, and how far)",
    )
    status: NavigationStatus
    cancel_requested: bool
    feedback: dict[str, Any] | None = Field(
        description="the latest progress report: distance_remaining_m, eta_s, a route's waypoint (from 0), and "
        "recoveries (Nav2's count of recovery behaviours run so far in this drive)"
    )
    error_code: int | None
    error_msg: str | None
    version: int
    created_by: str
    created_at: str
    updated_at: str
    updated_seq: int

    @classmethod
    def of(cls, s: NavigationState) -> Navigation:
        return cls(
            id=s.id,
            beacon_id=s.beacon_id,
            robot_id=s.robot_id,
            goal=Pose.of(s.goal_position, s.goal_rotation),
            waypoints=[RouteStop(beacon_id=w.beacon_id, pose=Pose.of(w.position, w.rotation)) for w in s.waypoints],
            chosen=s.chosen,
            status=s.status,
            cancel_requested=s.cancel_requested,
            feedback=s.feedback,
            error_code=s.error_code,
            error_msg=s.error_msg,
            version=s.version,
            created_by=s.created_by,
            created_at=s.created_at,
            updated_at=s.updated_at,
            updated_seq=s.updated_seq,
        )


def _reported(status: NavigationStatus) -> NavigationStatus:
    if status not in REPORTS:
        raise ValueError(f"a report's status is one of {', '.join(REPORTS)}")
    return status


class NavigationReport(_In):
    status: Annotated[NavigationStatus, AfterValidator(_reported)] = Field(
        json_schema_extra={"enum": [s.value for s in REPORTS]}
    )
    robot_id: RobotName | None = Field(
        None, description="the robot that reports (the daemon names itself on every report)"
    )
    distance_remaining_m: Finite | None = None
    eta_s: Finite | None = None
    waypoint: Annotated[int, Field(strict=True, ge=0, lt=ROUTE_MAX), WHOLE] | None = Field(
        None, description="a route's stop being driven to, from 0"
    )
    recoveries: Annotated[int, Field(strict=True, ge=0, le=10000), WHOLE] | None = Field(
        None, description="recovery behaviours Nav2 ran so far in this drive (its feedback)"
    )
    error_code: Annotated[int, Field(strict=True, ge=0, le=65535), WHOLE] | None = None
    error_msg: str | None = Field(None, max_length=1000)
    replaced_by: UUID | None = Field(None, description="replaced: the navigation that took its place on the robot")

    # the service refuses a failed or rejected report without its error_msg: stated for clients
    model_config = ConfigDict(
        json_schema_extra={
            "if": {"properties": {"status": {"enum": ["failed", "rejected"]}}, "required": ["status"]},
            "then": {"properties": {"error_msg": {"type": "string", "minLength": 1}}, "required": ["error_msg"]},
        }
    )


class RobotPoseIn(_In):
    position: Vector3
    rotation: Quaternion


FrameId = Annotated[str, Field(min_length=1, max_length=128, pattern=r"^[A-Za-z0-9_./-]+$")]


class MapOrigin(_In):
    """Where cell (0, 0)'s outer corner lies in the map, and the grid's turn about z (radians)."""

    x: Finite
    y: Finite
    yaw: Finite


class RosTransform(_In):
    """A transform in ROS axes (REP 103): here the robot's map <- image-target frame."""

    translation: Vector3
    rotation: Quaternion


class RobotMapIn(_In):
    """A nav_msgs/OccupancyGrid: ``data`` is its int8 cells (row 0 at the origin, rows along +y;
    -1 unknown, 0..100 occupancy) zlib-compressed, base64; with the daemon's map <- target."""

    frame_id: FrameId = "map"
    # metres a cell; from 1 mm (a finer grid than any Nav2 map server writes, and cell sizes below
    # it make cell counts overflow to infinity for points a few metres off)
    resolution: Annotated[float, Field(ge=0.001, le=10, allow_inf_nan=False, strict=True)]
    width: Annotated[int, Field(strict=True, ge=1, le=8192), WHOLE]
    height: Annotated[int, Field(strict=True, ge=1, le=8192), WHOLE]
    origin: MapOrigin
    encoding: Literal["int8+zlib+base64"] = Field("int8+zlib+base64", description="the only encoding")
    data: Annotated[str, Field(min_length=1)]
    map_from_target: RosTransform
    footprint_radius_m: Annotated[float, Field(ge=0, le=5, allow_inf_nan=False)] = Field(
        0.0, description="how far the robot's centre keeps from obstacles: a Go closer to one is refused"
    )


class RobotMapInfo(BaseModel):
    """A robot's map without its cells (GET /v1/robots/{id}/map has them): clients fetch the map
    again when the digest changes."""

    digest: str
    frame_id: str
    resolution: float
    width: int
    height: int
    origin: MapOrigin
    map_from_target: RosTransform
    footprint_radius_m: float
    age_s: float


class RobotMap(RobotMapInfo):
    robot_id: str
    encoding: str
    data: str


class PathPoint(_In):
    x: Finite
    y: Finite


class RobotPathIn(_In):
    """A nav_msgs/Path's positions (Nav2's /plan), in ``frame_id``; an empty path: no plan now."""

    frame_id: FrameId = "map"
    poses: Annotated[list[PathPoint], Field(max_length=10_000)]


class RobotPath(BaseModel):
    frame_id: str
    poses: list[PathPoint]
    age_s: float


class Unreachable(_Out):
    beacon_id: str
    why: str


class RobotConditionIn(_In):
    """What the robot's stack says of itself; leave out what it does not say."""

    # strict: pydantic would take 0.0 or "yes" for a flag (schemathesis sent them; the schema says boolean)
    localised: bool | None = Field(
        None, strict=True, description="it knows where it is on its map (Nav2: AMCL's map -> odom)"
    )
    navigation_ready: bool | None = Field(None, strict=True, description="Nav2's bt_navigator lifecycle node is active")
    battery_pct: float | None = Field(None, ge=0, le=100, strict=True, allow_inf_nan=False)  # false is no number
    charging: bool | None = Field(None, strict=True)
    docked: bool | None = Field(None, strict=True)


class RobotCondition(_Out):
    localised: bool | None = Field(description="null: its stack does not say")
    navigation_ready: bool | None = Field(description="Nav2 active: a goal sent now would be taken")
    battery_pct: float | None
    charging: bool | None
    docked: bool | None
    age_s: float = Field(description="seconds since the daemon said so")

    @classmethod
    def of(cls, c: reported.RobotCondition, now: float) -> RobotCondition:
        fields = {k: v for k, v in asdict(c).items() if k not in ("robot_id", "reported_at")}
        return cls(**fields, age_s=max(0.0, now - c.reported_at))


class Robot(_Out):
    robot_id: str
    pose: Pose | None = Field(description="in the image-target frame; null: no pose yet (not localised)")
    age_s: float | None = Field(description="seconds since the daemon reported this pose; null: none yet")
    stale: bool = Field(
        description="no pose within MRPOS_ROBOT_STALE_S: the robot may be elsewhere by now (or nowhere known)"
    )
    condition: RobotCondition | None = Field(
        None, description="localised, Nav2 ready, battery, charging, docked, as its daemon last said"
    )
    navigation: Navigation | None = Field(description="the robot's latest navigation")
    map: RobotMapInfo | None = Field(None, description="the robot's map, when its daemon reported one")
    path: RobotPath | None = Field(None, description="the robot's latest planned path, map frame")
    unreachable: list[Unreachable] = Field(
        default_factory=list,
        description="the live beacons its map rules out, and why (a Go sending it there is refused): "
        "empty without a map",
    )
