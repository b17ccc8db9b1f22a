"""Where each robot is, as its daemon last said. Kept in memory: poses at 5 Hz are not history."""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass

from ..domain.geometry import Quat, Vec3
from ..domain.state import NavigationState
from ..store import projector
from ..store.event_store import Tx


@dataclass(frozen=True)
class RobotPose:
    robot_id: str
    position: Vec3  # image-target frame, Unity axes
    rotation: Quat
    received_at: float  # time.monotonic()


class RobotRegistry:
    def __init__(self) -> None:
        self._poses: dict[str, RobotPose] = {}
        self._lock = threading.Lock()

    def report(self, robot_id: str, position: Vec3, rotation: Quat) -> RobotPose:
        pose = RobotPose(robot_id, position, rotation, time.monotonic())
        with self._lock:
            self._poses[robot_id] = pose
        return pose

    def all(self) -> list[RobotPose]:
        with self._lock:
            return sorted(self._poses.values(), key=lambda p: p.robot_id)


@dataclass(frozen=True)
class RobotView:
    pose: RobotPose
    age_s: float
    navigation: NavigationState | None


def robots(tx: Tx, registry: RobotRegistry) -> list[RobotView]:
    """Every robot that reported a pose, with the age of that pose and its newest navigation."""
    now = time.monotonic()
    poses = registry.all()
    latest = projector.latest_navigations(tx.conn, (p.robot_id for p in poses))
    return [RobotView(p, now - p.received_at, latest.get(p.robot_id)) for p in poses]
