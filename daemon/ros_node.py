"""The daemon's ROS 2 side: Nav2 goals and routes (or /goal_pose), beacon frames on /tf_static, robot pose from TF."""

from __future__ import annotations

import logging
import threading
import time
from dataclasses import dataclass, field
from typing import Any

from rclpy.action import ActionClient
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.node import Node

from . import occupancy, ros_params
from .navigator import Goal, Plan, Report, TargetPose
from .ros_common import MAP_QOS, TF_QOS, TF_STATIC_QOS, transform_stamped
from .tf_buffer import TfBuffer

log = logging.getLogger("mrpos.daemon")


@dataclass
class _Running:
    navigation_id: str
    handle: Any = None  # rclpy's ClientGoalHandle once the server accepted
    last_progress: float = 0.0
    cancel_asked: bool = False
    # "accepted" is reported once, before any progress: callbacks run in parallel (a reentrant
    # group), so the server's first feedback can be handled before its goal response is.
    accepted: bool = False
    reporting: threading.Lock = field(default_factory=threading.Lock)
    stops: int = 1  # poses of the goal: more than one for a route
    waypoint: int | None = None  # the stop last reported as being driven to (routes)
    finished: bool = False  # its result is in: no progress is reported after it


def log_through(node: Node) -> None:
    """The daemon process's log lines go out through its node's logger (console and /rosout), once."""
    logger = logging.getLogger("mrpos.daemon")
    if not any(isinstance(h, ros_params.RosLogHandler) for h in logger.handlers):
        logger.addHandler(ros_params.RosLogHandler(node))
        logger.propagate = False  # not printed a second time by the root handler
        if logger.getEffectiveLevel() == logging.NOTSET:
            logger.setLevel(logging.INFO)


class DaemonNode(Node):
    def __init__(self, settings, report: Report):
        super().__init__(ros_params.NODE_NAME)
        ros_params.declare(self, settings)  # what mrpos daemon resolved; here for ros2 param to read
        from geometry_msgs.msg import PoseStamped
        from nav2_msgs.action import NavigateThroughPoses, NavigateToPose
        from tf2_msgs.msg import TFMessage

        self.settings = settings
        self._report = report
        self._colo = settings.colocalization()
        self._NavigateToPose, self._TFMessage, self._PoseStamped = NavigateToPose, TFMessage, PoseStamped
        self._NavigateThroughPoses = NavigateThroughPoses
        group = ReentrantCallbackGroup()
        self._action = ActionClient(self, NavigateToPose, settings.action_name, callback_group=group)
        self._through = ActionClient(
            self, NavigateThroughPoses, settings.through_poses_action_name, callback_group=group
        )
        # Both publishers and the client exist in either mode: they cost nothing until used.
        self._goal_pub = self.create_publisher(PoseStamped, settings.goal_topic, 10)
        self._static = self.create_publisher(TFMessage, "/tf_static", TF_STATIC_QOS)
        self.tf = TfBuffer()
        self.create_subscription(TFMessage, "/tf", self.tf.add, TF_QOS, callback_group=group)
        self.create_subscription(TFMessage, "/tf_static", self.tf.add_static, TF_STATIC_QOS, callback_group=group)
        self._lock = threading.Lock()
        self._current: _Running | None = None
        self._beacons: dict[str, TargetPose] = {}
        self.robot_map: occupancy.Grid | None = None
        self.robot_plan: Plan | None = None
        if settings.map_topic or settings.plan_topic:
            from nav_msgs.msg import OccupancyGrid
            from nav_msgs.msg import Path as PathMsg

            if settings.map_topic:
                self.create_subscription(OccupancyGrid, settings.map_topic, self._on_map, MAP_QOS, callback_group=group)
            if settings.plan_topic:
                self.create_subscription(PathMsg, settings.plan_topic, self._on_plan, 10, callback_group=group)

    # --- the robot's map and plan, for the backend to show ------------------------------------

    def _on_map(self, msg) -> None:
        self.robot_map = occupancy.from_message(msg)

    def _on_plan(self, msg) -> None:
        number = self.robot_plan.number + 1 if self.robot_plan else 1
        points = tuple((float(p.pose.position.x), float(p.pose.position.y)) for p in msg.poses)
        self.robot_plan = Plan(number, msg.header.frame_id or self.settings.map_frame, points)

    # --- beacons on /tf_static ---------------------------------------------------------------

    def set_beacons(self, beacons: dict[str, TargetPose]) -> None:
        with self._lock:
            self._beacons = dict(beacons)
        self.publish_static()

    def publish_static(self) -> None:
        """map -> target and target -> every live beacon, as one latched message (deleted ones vanish)."""
        from .frames import unity_to_ros_position, unity_to_ros_rotation

        s, colo = self.settings, self._colo.map_from_target
        stamp = self.get_clock().now().to_msg()
        msg = self._TFMessage()
        msg.transforms = [transform_stamped(stamp, s.map_frame, s.target_frame, colo.translation, colo.rotation)]
        with self._lock:
            beacons = list(self._beacons.items())
        for beacon_id, (p, q) in beacons:
            msg.transforms.append(
                transform_stamped(
                    stamp, s.target_frame, beacon_frame(beacon_id), unity_to_ros_position(p), unity_to_ros_rotation(q)
                )
            )
        self._static.publish(msg)

    # --- navigation --------------------------------------------------------------------------

    def pose_msg(self, goal: Goal):
        return self.stop_msg((goal.position, goal.rotation))

    def stop_msg(self, pose: TargetPose):
        position, rotation = self._colo.target_to_map(*pose)
        msg = self._PoseStamped()
        msg.header.frame_id = self.settings.map_frame
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = position
        o = msg.pose.orientation
        o.x, o.y, o.z, o.w = rotation
        return msg

    def publish_goal(self, goal: Goal) -> None:
        """goal_pose mode: one PoseStamped on the goal topic; the robot's stack says nothing back."""
        if goal.waypoints:  # one topic message cannot say "then the next": refuse rather than drop stops
            self._report(
                goal.navigation_id,
                "rejected",
                error_code=3,
                error_msg="goal_pose mode sends one pose; a route needs the nav2 or kachaka mode",
            )
            return
        self._goal_pub.publish(self.pose_msg(goal))
        self._report(goal.navigation_id, "sent")

    def send_goal(self, goal: Goal) -> None:
        """Nav2's NavigateToPose; a new goal preempts the running one."""
        nav_id = goal.navigation_id
        with self._lock:
            previous, current = self._current, _Running(nav_id, stops=len(goal.stops))
            self._current = current
        if previous is not None and previous.handle is not None:
            log.info("navigation %s preempts %s", nav_id, previous.navigation_id)
            previous.cancel_asked = True
            previous.handle.cancel_goal_async()
        if goal.waypoints:  # a route: Nav2 drives through the poses in order
            client, name = self._through, self.settings.through_poses_action_name
            request = self._NavigateThroughPoses.Goal(poses=[self.stop_msg(stop) for stop in goal.stops])
        else:
            client, name = self._action, self.settings.action_name
            request = self._NavigateToPose.Goal(pose=self.pose_msg(goal))
        if not client.wait_for_server(timeout_sec=5.0):
            self._report(nav_id, "rejected", error_code=2, error_msg=f"no action server '{name}'")
            return
        future = client.send_goal_async(request, feedback_callback=lambda fb: self._on_feedback(current, fb))
        future.add_done_callback(lambda f: self._on_goal_response(current, f))

    def cancel(self, navigation_id: str) -> bool:
        with self._lock:
            goal = self._current if self._current and self._current.navigation_id == navigation_id else None
        if goal is None or goal.handle is None:
            return False
        goal.cancel_asked = True
        goal.handle.cancel_goal_async()
        return True

    def _on_goal_response(self, goal: _Running, future) -> None:
        handle = future.result()
        if not handle.accepted:
            self._report(
                goal.navigation_id, "rejected", error_code=1, error_msg="the navigation server rejected the goal"
            )
            return
        goal.handle = handle
        self._report_accepted(goal)
        handle.get_result_async().add_done_callback(lambda f: self._on_result(goal, f))
        if goal.cancel_asked:
            handle.cancel_goal_async()

    def _report_accepted(self, goal: _Running) -> None:
        with goal.reporting:
            if not goal.accepted:
                goal.accepted = True
                self._report(goal.navigation_id, "accepted")

    def _on_feedback(self, goal: _Running, message) -> None:
        self._report_accepted(goal)  # a server sends feedback only for a goal it accepted
        fb = message.feedback
        waypoint = None
        if goal.stops > 1:  # Nav2 counts the poses not yet passed, the one being driven to among them
            waypoint = min(goal.stops - 1, max(0, goal.stops - int(fb.number_of_poses_remaining)))
        now = time.monotonic()
        # progress at its rate, but a route's next stop at once: a short leg must not go unreported
        if now - goal.last_progress < 1.0 / self.settings.progress_rate_hz and waypoint == goal.waypoint:
            return
        eta = fb.estimated_time_remaining.sec + fb.estimated_time_remaining.nanosec * 1e-9
        details = {"distance_remaining_m": round(float(fb.distance_remaining), 3), "eta_s": round(eta, 2)}
        if waypoint is not None:
            details["waypoint"] = waypoint
        # callbacks run in parallel: the result's report must not overtake a route's last stop
        with goal.reporting:
            if goal.finished:
                return
            goal.last_progress, goal.waypoint = now, waypoint
            self._report(goal.navigation_id, "active", **details)

    def _on_result(self, goal: _Running, future) -> None:
        from action_msgs.msg import GoalStatus

        wrapped = future.result()
        status, result = wrapped.status, wrapped.result
        with self._lock:
            if self._current is goal:
                self._current = None
        with goal.reporting:
            goal.finished = True
            last = goal.stops - 1
            if status == GoalStatus.STATUS_SUCCEEDED and goal.stops > 1 and goal.waypoint != last:
                # a route that succeeded reached its last stop, whether or not a feedback said so in time
                self._report(goal.navigation_id, "active", distance_remaining_m=0.0, eta_s=0.0, waypoint=last)
        if status == GoalStatus.STATUS_SUCCEEDED:
            self._report(goal.navigation_id, "succeeded")
        elif status == GoalStatus.STATUS_CANCELED:
            self._report(goal.navigation_id, "canceled")
        else:
            self._report(
                goal.navigation_id,
                "failed",
                error_code=int(result.error_code),
                error_msg=result.error_msg or f"navigation ended with status {status}",
            )

    # --- robot pose --------------------------------------------------------------------------

    def robot_pose_in_target(self) -> TargetPose | None:
        """The robot's pose as the API speaks it (target frame, Unity axes), or None without TF."""
        found = self.tf.lookup(self.settings.map_frame, self.settings.base_frame)  # at the chain's latest common time
        if found is None:
            return None
        return self._colo.map_to_target(found.transform.translation, found.transform.rotation)


def beacon_frame(beacon_id: str) -> str:
    return f"mrpos_beacon_{beacon_id.replace('-', '')[:8]}"
