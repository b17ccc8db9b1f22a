"""The `kachaka` navigation interface: the kachaka-api gRPC client straight to the robot, no ROS.

For Kachaka users without a ROS 2 bridge. Goals are `move_to_pose` commands in the robot's map
(x, y, yaw), a route's stops one after another; status comes from the robot's command state and
last command result; the robot's pose from `get_robot_pose`. There are no TF frames in this mode.
"""

from __future__ import annotations

import logging
import math
import threading
import time

from . import planner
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
        """A command still running is cancelled (its follower reports it); the channel closes
        with the process."""
        with self._lock:
            current = self._current
        if current is not None and self.client is not None:
            self.cancel(current)

    def goal_ref(self, navigation_id: str) -> dict | None:
        return None  # not followed across restarts yet: the command is reported failed then

    def adopt(self, navigation_id: str, ref: dict) -> bool:
        return False

    def set_beacons(self, beacons: dict[str, TargetPose]) -> None:
        """No frames to publish without ROS; the beacons live in the backend and the headset."""

    def navigate(self, goal: Goal) -> None:
        """A Go is one move_to_pose; a route is one after another (the Kachaka has no through-poses
        command), each stop started when the robot reports the one before it done."""
        stops = []
        for position, rotation in goal.stops:
            (x, y, _), rot = self._colo.target_to_map(position, rotation)
            stops.append((x, y, ros_yaw(rot)))
        nav_id = goal.navigation_id
        with self._lock:
            previous, self._current = self._current, nav_id
        if previous is not None:
            self._canceled.add(previous)  # cancel_all below replaces the robot's running command
        refused = self._move(stops[0])
        if refused is not None:
            self._report(
                nav_id, "rejected", error_code=refused, error_msg=f"Kachaka refused move_to_pose (error {refused})"
            )
            return
        self._report(nav_id, "accepted")
        threading.Thread(target=self._follow, args=(nav_id, stops), daemon=True).start()

    def _move(self, stop: tuple[float, float, float]) -> int | None:
        """Start a move_to_pose; its error code if the robot refused it."""
        result = self.client.move_to_pose(*stop, wait_for_completion=False, cancel_all=True)
        return None if result.success else int(result.error_code)

    def _follow(self, nav_id: str, stops: list[tuple[float, float, float]]) -> None:
        """The navigation to its end; a lost connection ends it too, reported, never left active."""
        try:
            self._drive(nav_id, stops)
        except Exception as exc:  # grpc.RpcError and the like: the robot is out of reach
            self._end(nav_id)
            log.warning("navigation %s: lost contact with the Kachaka: %s", nav_id, exc)
            detail = getattr(exc, "details", lambda: None)() or type(exc).__name__
            self._report(nav_id, "failed", error_code=0, error_msg=f"lost contact with the Kachaka ({detail})"[:300])

    def _drive(self, nav_id: str, stops: list[tuple[float, float, float]]) -> None:
        last = 0.0
        for index, (x, y, _) in enumerate(stops):
            if index > 0:
                with self._lock:
                    if self._current != nav_id or nav_id in self._canceled:
                        break
                refused = self._move(stops[index])
                if refused is not None:
                    self._end(nav_id)
                    self._report(
                        nav_id,
                        "failed",
                        error_code=refused,
                        error_msg=f"Kachaka refused move_to_pose to stop {index + 1} of {len(stops)} (error {refused})",
                    )
                    return
            beyond = planner.length([stop[:2] for stop in stops[index:]])
            while self.client.is_command_running():
                with self._lock:
                    if self._current != nav_id:
                        break
                now = time.monotonic()
                if now - last >= 1.0 / self.settings.progress_rate_hz:
                    last = now
                    pose = self.client.get_robot_pose()
                    details = {"distance_remaining_m": round(math.hypot(x - pose.x, y - pose.y) + beyond, 3)}
                    if len(stops) > 1:
                        details["waypoint"] = index
                    self._report(nav_id, "active", **details)
                time.sleep(POLL_S)
            if nav_id in self._canceled:
                break
            result, command = self.client.get_last_command_result()
            target = command.move_to_pose_command
            ours = command.HasField("move_to_pose_command") and math.isclose(target.x, x) and math.isclose(target.y, y)
            if not ours:
                break  # another command took the robot: this navigation is over
            if not result.success:
                self._end(nav_id)
                where = f" at stop {index + 1} of {len(stops)}" if len(stops) > 1 else ""
                self._report(
                    nav_id,
                    "failed",
                    error_code=int(result.error_code),
                    error_msg=f"Kachaka move_to_pose failed{where} (error {result.error_code})",
                )
                return
        else:
            self._end(nav_id)
            self._report(nav_id, "succeeded")
            return
        self._end(nav_id)
        self._report(nav_id, "canceled")

    def _end(self, nav_id: str) -> None:
        with self._lock:
            if self._current == nav_id:
                self._current = None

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
