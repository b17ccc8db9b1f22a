"""ROS 2 backends: Nav2's NavigateToPose action, or a PoseStamped on /goal_pose. Both publish the
beacons as frames on /tf_static and read the robot's pose from TF."""

from __future__ import annotations

import threading
from typing import TYPE_CHECKING, Any

import rclpy
from rclpy.executors import MultiThreadedExecutor

from .navigator import Goal, PlannedPath, Report, TargetPose
from .occupancy import Grid
from .ros_node import DaemonNode, log_through

if TYPE_CHECKING:
    from .config import DaemonSettings


class _RosNavigator:
    """Owns ROS for the daemon: init, the node, an executor thread, and shutdown."""

    def __init__(self, settings: DaemonSettings, report: Report):
        self.settings, self._report = settings, report
        self._node: DaemonNode | None = None
        self._executor: MultiThreadedExecutor | None = None

    @property
    def node(self) -> DaemonNode:
        if self._node is None:
            raise RuntimeError("start() the navigator first")
        return self._node

    def start(self) -> None:
        if not rclpy.ok():  # mrpos daemon started ROS already, with its --ros-args, to read the parameters
            rclpy.init()
        self._node = DaemonNode(self.settings, self._report)
        log_through(self._node)
        self._executor = MultiThreadedExecutor(num_threads=4)
        self._executor.add_node(self._node)
        threading.Thread(target=self._executor.spin, daemon=True, name="ros-executor").start()

    def set_beacons(self, beacons: dict[str, TargetPose]) -> None:
        self.node.set_beacons(beacons)

    def robot_pose(self) -> TargetPose | None:
        return self.node.robot_pose_in_target()

    def robot_map(self) -> Grid | None:
        return self.node.robot_map

    def robot_plan(self) -> PlannedPath | None:
        return self.node.robot_plan

    def condition(self) -> dict[str, Any] | None:
        self.node.ask_lifecycle()  # answered by the time of the next report
        return self.node.condition()

    def cancel(self, navigation_id: str) -> bool:
        return self.node.cancel(navigation_id)

    def goal_ref(self, navigation_id: str) -> dict[str, Any] | None:
        return self.node.goal_ref(navigation_id)

    def adopt(self, navigation_id: str, ref: dict[str, Any]) -> bool:
        return self.node.adopt(navigation_id, ref)

    def close(self) -> None:
        if self._executor is not None:
            self.node.stop_driving(timeout_s=3.0)
            self._executor.shutdown(timeout_sec=1.0)
            self.node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()


class Nav2Navigator(_RosNavigator):
    def navigate(self, goal: Goal) -> None:
        self.node.send_goal(goal)


class GoalPoseNavigator(_RosNavigator):
    """For stacks that take a goal on a topic: nothing comes back, so the navigation ends as "sent"."""

    def navigate(self, goal: Goal) -> None:
        self.node.publish_goal(goal)

    def goal_ref(self, navigation_id: str) -> dict[str, Any] | None:
        return None  # a topic's goal has no id and no end

    def adopt(self, navigation_id: str, ref: dict[str, Any]) -> bool:
        return False
