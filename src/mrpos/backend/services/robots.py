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
from ..domain.robots import RobotCondition, RobotMap, RobotPath, RobotPose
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

    def report_condition(self, condition: RobotCondition) -> None: ...

    def conditions(self) -> dict[str, RobotCondition]: ...

    def map_digests(self) -> dict[str, RobotMap]:
        """Each robot's map without its cells (data empty): what GET /v1/robots says of it."""
        ...


class MemoryRobotRegistry:
    """One server's registry (SQLite): nobody else answers for these robots."""

    def __init__(self) -> None:
        self._poses: dict[str, RobotPose] = {}
        self._maps: dict[str, RobotMap] = {}
        self._paths: dict[str, RobotPath] = {}
        self._conditions: dict[str, RobotCondition] = {}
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

    def report_condition(self, condition: RobotCondition) -> None:
        with self._lock:
            self._conditions[condition.robot_id] = condition

    def conditions(self) -> dict[str, RobotCondition]:
        with self._lock:
            return dict(self._conditions)


@dataclass(frozen=True)
class RobotView:
    robot_id: str
    pose: RobotPose | None  # None: only its condition came (not localised: no pose in the target frame)
    age_s: float | None  # of the pose
    stale: bool  # no pose lately: the robot may be elsewhere by now, or nowhere known
    navigation: NavigationState | None
    map: RobotMap | None = None  # without its cells: GET /v1/robots/{id}/map has them
    path: RobotPath | None = None
    condition: RobotCondition | None = None


def fleet(tx: Tx, registry: RobotRegistry, stale_after_s: float) -> list[FleetRobot]:
    """The robots a Go may go to: those whose daemons reported a pose lately, free or driving."""
    return [
        FleetRobot(v.robot_id, v.pose.position, v.navigation is None or v.navigation.status in TERMINAL_STATUSES)
        for v in robots(tx, registry, stale_after_s)
        if v.pose is not None and not v.stale
    ]


def robots(tx: Tx, registry: RobotRegistry, stale_after_s: float) -> list[RobotView]:
    """Every robot that reported a pose or its condition, with the age of that pose (stale past
    ``stale_after_s``: its daemon or its robot has gone quiet), its newest navigation and condition."""
    now = time.time()
    poses = {p.robot_id: p for p in registry.all()}
    conditions = registry.conditions()
    ids = sorted(set(poses) | set(conditions))
    latest = queries.latest_navigations(tx.conn, ids)
    maps, paths = registry.map_digests(), registry.paths()
    views = []
    for robot_id in ids:
        pose = poses.get(robot_id)
        age = max(0.0, now - pose.reported_at) if pose else None
        stale = age is None or age > stale_after_s
        views.append(
            RobotView(
                robot_id,
                pose,
                age,
                stale,
                latest.get(robot_id),
                maps.get(robot_id),
                paths.get(robot_id),
                conditions.get(robot_id),
            )
        )
    return views
