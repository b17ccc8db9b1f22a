"""Where each robot is, as its daemon last said. Kept in memory: poses at 5 Hz are not history."""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass

from ..domain.geometry import Quat, Vec3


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
