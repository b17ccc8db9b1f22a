"""The seam between the daemon and a robot: what any navigation backend offers, and how one is chosen.

A new robot backend is one new module with a class that has these methods, and one line in
``BACKENDS``. Backends are imported only when chosen, so the Kachaka backend runs without ROS.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

from mrpos.backend import wire
from mrpos.backend.domain.state import NavigationStatus

if TYPE_CHECKING:
    from .config import DaemonSettings
    from .occupancy import Grid

Position = tuple[float, float, float]
Rotation = tuple[float, float, float, float]
TargetPose = tuple[Position, Rotation]  # image-target frame, Unity axes (the API's frame)


class Report(Protocol):
    """How a navigation backend tells the server what happened to a navigation: its status, and
    details (distance_remaining_m, eta_s, waypoint, recoveries, error_code, error_msg, replaced_by)."""

    def __call__(self, navigation_id: str, status: NavigationStatus, **details: Any) -> None: ...


@dataclass(frozen=True)
class PlannedPath:
    """The robot's latest planned path: ``number`` grows with each new plan."""

    number: int
    frame_id: str
    points: tuple[tuple[float, float], ...]


def target_pose(pose: wire.Pose | wire.Beacon) -> TargetPose:
    """An API pose, or a beacon's, as navigators take it."""
    p, q = pose.position, pose.rotation
    return (p.x, p.y, p.z), (q.x, q.y, q.z, q.w)


@dataclass(frozen=True)
class Goal:
    """A navigation to send: the beacon's pose when Go was said, in the image-target frame; for a
    route, every stop in order too (the last is ``position``/``rotation``)."""

    navigation_id: str
    beacon_id: str
    position: Position
    rotation: Rotation
    waypoints: tuple[TargetPose, ...] = ()

    @property
    def stops(self) -> tuple[TargetPose, ...]:
        """Where the robot goes, in order: one pose for a Go, two or more for a route."""
        return self.waypoints or ((self.position, self.rotation),)

    @classmethod
    def of(cls, navigation: wire.Navigation) -> Goal:
        """From the API's navigation (GET /v1/navigations/{id})."""
        position, rotation = target_pose(navigation.goal)
        waypoints = tuple(target_pose(w.pose) for w in navigation.waypoints)
        return cls(navigation.id, navigation.beacon_id, position, rotation, waypoints)


class Navigator(Protocol):
    def start(self) -> None:
        """Connect to the robot (ROS init, a gRPC channel, ...)."""

    def navigate(self, goal: Goal) -> None:
        """Send the robot (through every stop of a route, in order); a goal sent while another runs
        replaces it. Reports come back through Report, a route's progress naming its stop (``waypoint``)."""

    def cancel(self, navigation_id: str) -> bool:
        """Stop that navigation if it is this robot's current one; False if it is not."""

    def goal_ref(self, navigation_id: str) -> dict[str, Any] | None:
        """How to find that navigation's goal on the robot again after a restart (JSON), or None."""

    def adopt(self, navigation_id: str, ref: dict[str, Any]) -> bool:
        """Follow a goal an earlier run of the daemon sent (``ref`` from goal_ref) to its end and
        report it; False where this backend cannot."""

    def set_beacons(self, beacons: dict[str, TargetPose]) -> None:
        """Every live beacon (e.g. to publish as frames); backends without frames ignore it."""

    def robot_pose(self) -> TargetPose | None:
        """Where the robot is, in the image-target frame, or None while that is not known."""

    def robot_map(self) -> Grid | None:
        """The robot's map (map frame), or None: not known yet, or a backend without maps."""

    def robot_plan(self) -> PlannedPath | None:
        """The robot's latest planned path (map frame), or None."""

    def condition(self) -> dict[str, Any] | None:
        """Localised, navigation ready, battery, charging, docked: what the robot says of each (a
        field left out where it does not), or None where this backend knows none of it."""

    def close(self) -> None:
        """Let go of the robot: a navigation still driving is cancelled (and reported) first."""


BACKENDS: dict[str, str] = {
    "nav2": "mrpos.daemon.ros_navigators:Nav2Navigator",
    "goal_pose": "mrpos.daemon.ros_navigators:GoalPoseNavigator",
    "kachaka": "mrpos.daemon.kachaka:KachakaNavigator",
}


def make_navigator(settings: DaemonSettings, report: Report) -> Navigator:
    module, _, name = BACKENDS[settings.navigation].partition(":")
    cls = getattr(importlib.import_module(module), name)
    navigator: Navigator = cls(settings, report)
    return navigator
