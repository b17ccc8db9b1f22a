"""Where each robot is, as its daemon last said, and what its navigation stack shows: its map
(an occupancy grid) and its planned path. Robot-side data is not history: not events, but the
latest of each per robot, in memory for one server or in tables that replicas share."""

from __future__ import annotations

import base64
import hashlib
import threading
import time
import zlib
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..domain.decisions import FleetRobot
from ..domain.errors import InvalidInput
from ..domain.geometry import Quat, Vec3
from ..domain.state import TERMINAL_STATUSES, NavigationState
from ..store import projector
from ..store.event_store import Tx


@dataclass(frozen=True)
class RobotPose:
    robot_id: str
    position: Vec3  # image-target frame, Unity axes
    rotation: Quat
    reported_at: float  # Unix time: replicas on several machines compare it


ENCODING = "int8+zlib+base64"  # the cells as nav_msgs/OccupancyGrid's int8 data, zlib-compressed, base64
MAX_CELLS = 16_000_000  # 4000 x 4000: a 200 m square building at 5 cm


@dataclass(frozen=True)
class RobotMap:
    """The robot's map as its stack publishes it (nav_msgs/OccupancyGrid, map frame, ROS axes), with
    the robot's map <- target transform, so that a client can lay the grid on the target's floor."""

    robot_id: str
    frame_id: str
    resolution: float  # metres per cell
    width: int
    height: int
    origin: tuple[float, float, float]  # x, y, yaw of cell (0, 0)'s corner in the map
    data: str  # ENCODING; kept as sent: clients decode it, the server only checks it
    map_from_target: tuple[Vec3, Quat]  # translation and rotation, ROS axes
    digest: str
    reported_at: float


@dataclass(frozen=True)
class RobotPath:
    """The robot's planned path (Nav2's /plan), map frame: where it means to drive."""

    robot_id: str
    frame_id: str
    points: tuple[tuple[float, float], ...]
    reported_at: float


def checked_cells(encoding: str, data: str, width: int, height: int) -> bytes:
    """The cells of a reported map, refused with a reason when they are not width x height int8
    values in -1..100 (a zip bomb stops at width x height + 1 bytes)."""
    if encoding != ENCODING:
        raise InvalidInput(f"encoding must be '{ENCODING}'")
    if width * height > MAX_CELLS:
        raise InvalidInput(f"a map of {width} x {height} cells is more than {MAX_CELLS:,} cells")
    try:
        packed = base64.b64decode(data, validate=True)
        raw = zlib.decompressobj().decompress(packed, width * height + 1)
    except (ValueError, zlib.error) as exc:  # binascii.Error, and a str that is not ASCII at all
        raise InvalidInput(f"data is not {ENCODING}: {exc}") from exc
    if len(raw) != width * height:
        raise InvalidInput(f"data holds {len(raw)} cells, not width x height = {width * height}")
    cells = np.frombuffer(raw, np.uint8)
    if ((cells > 100) & (cells != 255)).any():  # int8 -1 is byte 255
        raise InvalidInput("cells must be -1 (unknown) or 0..100 (occupancy, percent)")
    return raw


def map_digest(
    frame_id: str, resolution: float, width: int, height: int, origin: tuple[float, float, float], raw: bytes
) -> str:
    h = hashlib.sha256(f"{frame_id} {resolution!r} {width} {height} {tuple(origin)!r}".encode())
    h.update(raw)
    return h.hexdigest()[:16]


class RobotRegistry(Protocol):
    def report(self, robot_id: str, position: Vec3, rotation: Quat) -> None: ...

    def all(self) -> list[RobotPose]: ...

    def report_map(self, robot_map: RobotMap) -> None: ...

    def map(self, robot_id: str) -> RobotMap | None: ...

    def report_path(self, path: RobotPath) -> None: ...

    def paths(self) -> dict[str, RobotPath]: ...

    def map_digests(self) -> dict[str, RobotMap]:
        """Each robot's map without its cells (data empty): what GET /v1/robots says of it."""
        ...


class MemoryRobotRegistry:
    """One server's registry (SQLite): nobody else answers for these robots."""

    def __init__(self) -> None:
        self._poses: dict[str, RobotPose] = {}
        self._maps: dict[str, RobotMap] = {}
        self._paths: dict[str, RobotPath] = {}
        self._lock = threading.Lock()

    def report(self, robot_id: str, position: Vec3, rotation: Quat) -> None:
        with self._lock:
            self._poses[robot_id] = RobotPose(robot_id, position, rotation, time.time())

    def all(self) -> list[RobotPose]:
        with self._lock:
            return sorted(self._poses.values(), key=lambda p: p.robot_id)

    def report_map(self, robot_map: RobotMap) -> None:
        with self._lock:
            self._maps[robot_map.robot_id] = robot_map

    def map(self, robot_id: str) -> RobotMap | None:
        with self._lock:
            return self._maps.get(robot_id)

    def map_digests(self) -> dict[str, RobotMap]:
        with self._lock:
            return dict(self._maps)

    def report_path(self, path: RobotPath) -> None:
        with self._lock:
            self._paths[path.robot_id] = path

    def paths(self) -> dict[str, RobotPath]:
        with self._lock:
            return dict(self._paths)


@dataclass(frozen=True)
class RobotView:
    pose: RobotPose
    age_s: float
    stale: bool
    navigation: NavigationState | None
    map: RobotMap | None = None  # without its cells: GET /v1/robots/{id}/map has them
    path: RobotPath | None = None


def fleet(tx: Tx, registry: RobotRegistry, stale_after_s: float) -> list[FleetRobot]:
    """The robots a Go may go to: those whose daemons reported a pose lately, free or driving."""
    return [
        FleetRobot(v.pose.robot_id, v.pose.position, v.navigation is None or v.navigation.status in TERMINAL_STATUSES)
        for v in robots(tx, registry, stale_after_s)
        if not v.stale
    ]


def robots(tx: Tx, registry: RobotRegistry, stale_after_s: float) -> list[RobotView]:
    """Every robot that reported a pose, with the age of that pose (stale past ``stale_after_s``:
    its daemon or its robot has gone quiet) and its newest navigation."""
    now = time.time()
    poses = registry.all()
    latest = projector.latest_navigations(tx.conn, (p.robot_id for p in poses))
    maps, paths = registry.map_digests(), registry.paths()
    views = []
    for p in poses:
        age = max(0.0, now - p.reported_at)
        views.append(
            RobotView(p, age, age > stale_after_s, latest.get(p.robot_id), maps.get(p.robot_id), paths.get(p.robot_id))
        )
    return views
