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
from typing import TYPE_CHECKING, Any

from mrpos.backend.domain.state import NavigationStatus

from . import planner
from .frames import ros_yaw, yaw_quat_ros
from .navigator import Goal, Report, TargetPose

if TYPE_CHECKING:
    from .config import DaemonSettings

log = logging.getLogger("mrpos.daemon")
POLL_S = 0.2
REACHED, STOPPED = -1, -2  # how a stop's command ended, besides the robot's own error codes
UNKNOWN_ERROR = 1  # a failed result that carries no code of its own


class KachakaNavigator:
    """A ``Navigator`` over kachaka-api's gRPC client. ``client`` is the test seam."""

    def __init__(self, settings: DaemonSettings, report: Report, client: Any = None):  # kachaka_api is untyped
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

    def goal_ref(self, navigation_id: str) -> dict[str, Any] | None:
        return None  # not followed across restarts yet: the command is reported failed then

    def adopt(self, navigation_id: str, ref: dict[str, Any]) -> bool:
        return False

    def set_beacons(self, beacons: dict[str, TargetPose]) -> None:
        """No frames to publish without ROS; the beacons live in the backend and the headset."""

    def navigate(self, goal: Goal) -> None:
        """A Go is one move_to_pose; a route is one after another (the Kachaka has no through-poses
        command), each stop started when the robot is within ``kachaka_pass_m`` of the one before
        (so it drives through it instead of halting and turning to that stop's heading), the last
        driven to its end."""
        stops = []
        for position, rotation in goal.stops:
            (x, y, _), rot = self._colo.target_to_map(position, rotation)
            stops.append((x, y, ros_yaw(rot)))
        nav_id = goal.navigation_id
        with self._lock:
            previous, self._current = self._current, nav_id
        if previous is not None:
            self._canceled.add(previous)  # cancel_all below replaces the robot's running command
        command_id, refused = self._move(stops[0])
        if command_id is None:
            self._report(
                nav_id,
                NavigationStatus.REJECTED,
                error_code=refused,
                error_msg=f"Kachaka refused move_to_pose (error {refused})",
            )
            return
        self._report(nav_id, NavigationStatus.ACCEPTED)
        threading.Thread(target=self._follow, args=(nav_id, stops, command_id), daemon=True).start()

    def _move(self, stop: tuple[float, float, float]) -> tuple[str | None, int]:
        """Start a move_to_pose: (its command id, 0), or (None, the error code) if the robot refused it.
        Started through the API's StartCommand so that its id comes back: its result is then known
        by that id, as kachaka-api's own wait knows it, not by where it was going (a second Go to
        the same spot would otherwise read the first one's result)."""
        from kachaka_api.generated import kachaka_api_pb2 as pb2

        x, y, yaw = stop
        command = pb2.Command(move_to_pose_command=pb2.MoveToPoseCommand(x=x, y=y, yaw=yaw))
        answer = self.client.stub.StartCommand(pb2.StartCommandRequest(command=command, cancel_all=True))
        if not answer.result.success:
            return None, int(answer.result.error_code)
        return answer.command_id, 0

    def _follow(self, nav_id: str, stops: list[tuple[float, float, float]], command_id: str) -> None:
        """The navigation to its end; a lost connection ends it too, reported, never left active."""
        try:
            self._drive(nav_id, stops, command_id)
        except Exception as exc:  # grpc.RpcError and the like: the robot is out of reach
            self._end(nav_id)
            log.warning("navigation %s: lost contact with the Kachaka: %s", nav_id, exc)
            detail = getattr(exc, "details", lambda: None)() or type(exc).__name__
            self._report(
                nav_id,
                NavigationStatus.FAILED,
                error_code=0,
                error_msg=f"lost contact with the Kachaka ({detail})"[:300],
            )

    def _drive(self, nav_id: str, stops: list[tuple[float, float, float]], command_id: str) -> None:
        for index, stop in enumerate(stops):
            if index > 0:
                started, refused = self._move(stop)
                if started is None:
                    self._end(nav_id)
                    where = f"stop {index + 1} of {len(stops)}"
                    self._report(
                        nav_id,
                        NavigationStatus.FAILED,
                        error_code=refused,
                        error_msg=f"Kachaka refused move_to_pose to {where} (error {refused})",
                    )
                    return
                command_id = started
            outcome = self._until_done(nav_id, stops, index, command_id)
            if outcome == STOPPED:
                break
            if outcome != REACHED:  # the robot's error code
                self._end(nav_id)
                where = f" at stop {index + 1} of {len(stops)}" if len(stops) > 1 else ""
                self._report(
                    nav_id,
                    NavigationStatus.FAILED,
                    error_code=outcome,
                    error_msg=f"Kachaka move_to_pose failed{where} (error {outcome})",
                )
                return
        else:
            self._end(nav_id)
            self._report(nav_id, NavigationStatus.SUCCEEDED)
            return
        self._end(nav_id)
        self._report(nav_id, NavigationStatus.CANCELED)

    def _until_done(self, nav_id: str, stops: list[tuple[float, float, float]], index: int, command_id: str) -> int:
        """Follow command ``command_id`` to stop ``index``: REACHED (or passed, on a route's way to its
        next stop), STOPPED (cancelled, replaced, or another command took the robot), or the
        robot's error code."""
        from kachaka_api.generated import kachaka_api_pb2 as pb2

        x, y, _ = stops[index]
        through = index < len(stops) - 1 and self.settings.kachaka_pass_m > 0
        beyond = planner.length([stop[:2] for stop in stops[index:]])
        last = 0.0
        while True:
            with self._lock:
                if self._current != nav_id or nav_id in self._canceled:
                    return STOPPED
            state = self.client.stub.GetCommandState(pb2.GetRequest())
            running = state.state == pb2.CommandState.COMMAND_STATE_RUNNING
            if running and state.command_id == command_id:
                pose = self.client.get_robot_pose()
                remaining = math.hypot(x - pose.x, y - pose.y)
                if through and remaining <= self.settings.kachaka_pass_m:
                    return REACHED  # the next stop's command replaces this one: no halt, no turn here
                now = time.monotonic()
                if now - last >= 1.0 / self.settings.progress_rate_hz:
                    last = now
                    details = {"distance_remaining_m": round(remaining + beyond, 3)}
                    if len(stops) > 1:
                        details["waypoint"] = index
                    self._report(nav_id, NavigationStatus.ACTIVE, **details)
            else:
                ended = self.client.stub.GetLastCommandResult(pb2.GetRequest())
                if (
                    running
                    and state.command_id != command_id
                    and (ended.command_id != command_id or not ended.result.success)
                ):
                    return STOPPED  # another command (the app, a button) took the robot: ours ended cancelled
                if ended.command_id == command_id:
                    return REACHED if ended.result.success else int(ended.result.error_code) or UNKNOWN_ERROR
                # started but not yet reported running: ask again
            time.sleep(POLL_S)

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

    def condition(self) -> dict[str, Any] | None:
        """The Kachaka's own stack is always up while it answers; it charges only on its dock, so
        charging (or full, still on the dock) says docked. Its pose is known whenever it answers
        (it localises itself)."""
        percentage, supply = self.client.get_battery_info()
        from kachaka_api.generated import kachaka_api_pb2 as pb2

        status = pb2.PowerSupplyStatus
        return {
            "localised": True,
            "navigation_ready": True,
            "battery_pct": round(float(percentage), 1),
            "charging": supply == status.POWER_SUPPLY_STATUS_CHARGING,
            "docked": supply in (status.POWER_SUPPLY_STATUS_CHARGING, status.POWER_SUPPLY_STATUS_FULL),
        }

    def robot_map(self) -> None:
        return None  # the Kachaka's own app shows its map; MRPoS draws none for it yet

    def robot_plan(self) -> None:
        return None

    def robot_pose(self) -> TargetPose | None:
        pose = self.client.get_robot_pose()
        return self._colo.map_to_target((pose.x, pose.y, 0.0), yaw_quat_ros(pose.theta))
