"""The `kachaka` navigation interface: the kachaka-api gRPC client straight to the robot, no ROS.

For Kachaka users without a ROS 2 bridge. Goals are `move_to_pose` commands in the robot's map
(x, y, yaw); status comes from the robot's command state and last command result; the robot's pose
from `get_robot_pose`. There are no TF frames in this mode.
"""

from __future__ import annotations

import logging
import math
import threading
import time

from .frames import ros_yaw, yaw_quat_ros
from .navigator import Goal, Report, TargetPose

log = logging.getLogger("mrpos.daemon")
POLL_S = 0.2


class KachakaNavigator:
    """A ``Navigator`` over kachaka-api's gRPC client. ``client`` is the test seam."""

    def __init__(self, settings, report: Report, client=None):
        self.client, self.settings, self._report = client, settings, report
        self._colo = settings.colocalization()
        self._lock = threading.Lock()
        self._current: str | None = None  # navigation id of the command we started last
        self._canceled: set[str] = set()

    def start(self) -> None:
        if self.client is None:
            from kachaka_api import KachakaApiClient

            self.client = KachakaApiClient(self.settings.kachaka_target)

    def close(self) -> None:
        """The client's channel closes with the process; there is nothing to hand back."""

    def set_beacons(self, beacons: dict[str, TargetPose]) -> None:
        """No frames to publish without ROS; the beacons live in the backend and the headset."""

    def navigate(self, goal: Goal) -> None:
        (x, y, _), rot = self._colo.target_to_map(goal.position, goal.rotation)
        yaw = ros_yaw(rot)
        nav_id = goal.navigation_id
        with self._lock:
            previous, self._current = self._current, nav_id
        if previous is not None:
            self._canceled.add(previous)  # cancel_all below replaces the robot's running command
        result = self.client.move_to_pose(x, y, yaw, wait_for_completion=False, cancel_all=True)
        if not result.success:
            self._report(
                nav_id,
                "rejected",
                error_code=int(result.error_code),
                error_msg=f"Kachaka refused move_to_pose (error {result.error_code})",
            )
            return
        self._report(nav_id, "accepted")
        threading.Thread(target=self._follow, args=(nav_id, x, y, yaw), daemon=True).start()

    def _follow(self, nav_id: str, x: float, y: float, yaw: float) -> None:
        last = 0.0
        while self.client.is_command_running():
            with self._lock:
                if self._current != nav_id:
                    break
            now = time.monotonic()
            if now - last >= 1.0 / self.settings.progress_rate_hz:
                last = now
                pose = self.client.get_robot_pose()
                self._report(nav_id, "active", distance_remaining_m=round(math.hypot(x - pose.x, y - pose.y), 3))
            time.sleep(POLL_S)
        if nav_id in self._canceled:
            self._report(nav_id, "canceled")
            return
        result, command = self.client.get_last_command_result()
        target = command.move_to_pose_command
        ours = command.HasField("move_to_pose_command") and math.isclose(target.x, x) and math.isclose(target.y, y)
        with self._lock:
            if self._current == nav_id:
                self._current = None
        if not ours:
            self._report(nav_id, "canceled")
        elif result.success:
            self._report(nav_id, "succeeded")
        else:
            self._report(
                nav_id,
                "failed",
                error_code=int(result.error_code),
                error_msg=f"Kachaka move_to_pose failed (error {result.error_code})",
            )

    def cancel(self, navigation_id: str) -> bool:
        with self._lock:
            if self._current != navigation_id:
                return False
            self._canceled.add(navigation_id)
        self.client.cancel_command()
        return True

    def robot_map(self) -> None:
        return None  # the Kachaka's own app shows its map; MRPoS draws none for it yet

    def robot_plan(self) -> None:
        return None

    def robot_pose(self) -> TargetPose | None:
        pose = self.client.get_robot_pose()
        return self._colo.map_to_target((pose.x, pose.y, 0.0), yaw_quat_ros(pose.theta))
