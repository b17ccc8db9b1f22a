"""Where each robot is, as its daemon last said, and what its navigation stack shows: its map
(an occupancy grid) and its planned path. Robot-side data is not history: not events, but the
latest of each per robot, in memory for one server or in tables that replicas share."""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from typing import Protocol

from ..domain.decisions import FleetRobot
from ..domain.geometry import Quat, Vec3
from ..domain.robots import RobotMap, RobotPath, RobotPose
from ..domain.state import TERMINAL_STATUSES, NavigationState
from ..store import queries
from ..store.event_store import Tx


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
    latest = queries.latest_navigations(tx.conn, (p.robot_id for p in poses))
    maps, paths = registry.map_digests(), registry.paths()
    views = []
    for p in poses:
        age = max(0.0, now - p.reported_at)
        views.append(
            RobotView(p, age, age > stale_after_s, latest.get(p.robot_id), maps.get(p.robot_id), paths.get(p.robot_id))
        )
    return views
