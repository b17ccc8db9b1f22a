"""Where each robot is, as its daemon last said. Poses at 5 Hz are not history: not events, but
the latest pose per robot, in memory for one server or in a table that replicas share."""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from typing import Protocol

from ..domain.geometry import Quat, Vec3
from ..domain.state import NavigationState
from ..store import projector
from ..store.event_store import Tx


@dataclass(frozen=True)
class RobotPose:
    robot_id: str
    position: Vec3  # image-target frame, Unity axes
    rotation: Quat
    reported_at: float  # Unix time: replicas on several machines compare it


class RobotRegistry(Protocol):
    def report(self, robot_id: str, position: Vec3, rotation: Quat) -> None: ...

    def all(self) -> list[RobotPose]: ...


class MemoryRobotRegistry:
    """One server's registry (SQLite): nobody else answers for these robots."""

    def __init__(self) -> None:
        self._poses: dict[str, RobotPose] = {}
        self._lock = threading.Lock()

    def report(self, robot_id: str, position: Vec3, rotation: Quat) -> None:
        with self._lock:
            self._poses[robot_id] = RobotPose(robot_id, position, rotation, time.time())

    def all(self) -> list[RobotPose]:
        with self._lock:
            return sorted(self._poses.values(), key=lambda p: p.robot_id)


@dataclass(frozen=True)
class RobotView:
    pose: RobotPose
    age_s: float
    stale: bool
    navigation: NavigationState | None


def robots(tx: Tx, registry: RobotRegistry, stale_after_s: float) -> list[RobotView]:
    """Every robot that reported a pose, with the age of that pose (stale past ``stale_after_s``:
    its daemon or its robot has gone quiet) and its newest navigation."""
    now = time.time()
    poses = registry.all()
    latest = projector.latest_navigations(tx.conn, (p.robot_id for p in poses))
    views = []
    for p in poses:
        age = max(0.0, now - p.reported_at)
        views.append(RobotView(p, age, age > stale_after_s, latest.get(p.robot_id)))
    return views
