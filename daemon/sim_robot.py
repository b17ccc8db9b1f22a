"""A simulated robot for demos and tests: a NavigateToPose action server over a unicycle model.

It is not Nav2, but it behaves like a robot that runs it: given a map it publishes it on /map
(transient local, as map_server does), plans around the obstacles (A*, daemon/planner.py) and
publishes the plan on /plan (nav_msgs/Path, as Nav2's planner server does); without a map it
drives straight. It turns toward each waypoint, drives to it, turns to the goal's heading, sends
feedback on the way, honours cancel and preemption, and broadcasts map -> odom -> base_link on /tf.
"""

from __future__ import annotations

import json
import math
import threading
import time

import rclpy
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node

from . import occupancy, planner
from .frames import ros_yaw, yaw_quat_ros
from .ros_common import MAP_QOS, TF_QOS, ros_env_summary, transform_stamped
from .sim_config import SimConfig

POSITION_TOLERANCE_M = 0.005
YAW_TOLERANCE_RAD = math.radians(0.5)
HEADING_BEFORE_DRIVING_RAD = math.radians(10)


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


class SimRobot(Node):
    def __init__(self, config: SimConfig):
        super().__init__("mrpos_sim_robot")
        from nav2_msgs.action import NavigateToPose
        from tf2_msgs.msg import TFMessage

        self.cfg = config
        self.x, self.y, self.yaw = config.x, config.y, config.yaw
        self._lock = threading.Lock()
        self._current = None  # the goal handle being driven
        self._goals = 0
        self._numbers: dict[bytes, int] = {}  # goal id -> its place in arrival order
        self._NavigateToPose = NavigateToPose
        group = ReentrantCallbackGroup()
        self._server = ActionServer(
            self,
            NavigateToPose,
            config.action_name,
            execute_callback=self._execute,
            goal_callback=self._on_goal,
            handle_accepted_callback=self._on_accepted,
            cancel_callback=lambda _goal: CancelResponse.ACCEPT,
            callback_group=group,
        )
        self._tf = self.create_publisher(TFMessage, "/tf", TF_QOS)
        self._TFMessage = TFMessage
        self._grid: occupancy.Grid | None = None
        if config.map_file:
            from nav_msgs.msg import OccupancyGrid
            from nav_msgs.msg import Path as PathMsg

            self._grid = occupancy.load(config.map_file)
            self._blocked = planner.inflate(self._grid, config.radius_m)
            from geometry_msgs.msg import PoseStamped

            self._PathMsg, self._PoseStamped = PathMsg, PoseStamped
            self._map_pub = self.create_publisher(OccupancyGrid, "map", MAP_QOS)  # relative: under a namespace
            self._map_pub.publish(occupancy.to_message(self._grid, self.get_clock().now().to_msg(), OccupancyGrid))
            self._plan_pub = self.create_publisher(PathMsg, "plan", 1)
        self.create_timer(1.0 / config.rate_hz, self._broadcast, callback_group=group)
        self.get_logger().info(
            f"sim robot at ({self.x:.2f}, {self.y:.2f}) serving '{config.action_name}' ({ros_env_summary()})"
        )

    def _broadcast(self) -> None:
        stamp = self.get_clock().now().to_msg()
        with self._lock:
            pose = (self.x, self.y, 0.0), yaw_quat_ros(self.yaw)
        msg = self._TFMessage()
        msg.transforms = [
            transform_stamped(stamp, self.cfg.map_frame, self.cfg.odom_frame, (0, 0, 0), (0, 0, 0, 1)),
            transform_stamped(stamp, self.cfg.odom_frame, self.cfg.base_frame, *pose),
        ]
        self._tf.publish(msg)

    def _on_goal(self, goal) -> GoalResponse:
        frame = goal.pose.header.frame_id
        if frame and frame != self.cfg.map_frame:
            self.get_logger().warning(
                f"rejecting a goal in frame '{frame}': this robot drives in '{self.cfg.map_frame}'"
            )
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def _on_accepted(self, handle) -> None:
        with self._lock:
            self._goals += 1
            self._current = handle  # a newer goal preempts the one being driven
            number = self._goals
        p = handle.request.pose.pose
        if self.cfg.goal_log:
            line = {
                "n": number,
                "t": time.time(),
                "x": p.position.x,
                "y": p.position.y,
                "yaw": ros_yaw((p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w)),
            }
            with open(self.cfg.goal_log, "a") as f:
                f.write(json.dumps(line) + "\n")
        with self._lock:
            self._numbers[bytes(handle.goal_id.uuid)] = number
        handle.execute()

    def _execute(self, handle):
        Result = self._NavigateToPose.Result
        goal = handle.request.pose.pose
        tx, ty = goal.position.x, goal.position.y
        tyaw = ros_yaw((goal.orientation.x, goal.orientation.y, goal.orientation.z, goal.orientation.w))
        with self._lock:
            here = (self.x, self.y)
        try:
            waypoints = self._plan(here, (tx, ty))
        except planner.NoPath as no:
            handle.abort()
            return Result(error_code=Result.UNKNOWN, error_msg=str(no))  # what NavigateToPose says of a planner failure
        dt = 1.0 / self.cfg.rate_hz
        started = time.monotonic()
        last_feedback = 0.0
        with self._lock:
            number = self._numbers.get(bytes(handle.goal_id.uuid), 0)
        while rclpy.ok():
            with self._lock:
                preempted = self._current is not handle
            if preempted:
                handle.abort()
                return Result(error_code=Result.UNKNOWN, error_msg="preempted by a newer goal")
            if handle.is_cancel_requested:
                handle.canceled()
                return Result(error_code=Result.NONE, error_msg="canceled")
            if self.cfg.abort_every and number % self.cfg.abort_every == 0 and time.monotonic() - started > 0.3:
                handle.abort()
                return Result(error_code=self.cfg.abort_code, error_msg=self.cfg.abort_msg)
            with self._lock:
                while len(waypoints) > 1 and math.hypot(waypoints[0][0] - self.x, waypoints[0][1] - self.y) < 0.05:
                    waypoints.pop(0)  # passed: on to the next corner of the plan
                wx, wy = waypoints[0]
                if len(waypoints) > 1:  # a corner: drive through it, the heading is the next leg's
                    done, remaining, eta = self._step(
                        wx, wy, math.atan2(waypoints[1][1] - wy, waypoints[1][0] - wx), dt
                    )
                    done = False
                    remaining += planner.length(waypoints)
                else:
                    done, remaining, eta = self._step(tx, ty, tyaw, dt)
            now = time.monotonic()
            if now - last_feedback >= 0.2 or done:
                last_feedback = now
                handle.publish_feedback(self._feedback(remaining, eta, now - started))
            if done:
                self._publish_plan([])
                handle.succeed()
                return Result(error_code=Result.NONE, error_msg="")
            time.sleep(dt)
        handle.abort()
        return Result(error_code=Result.UNKNOWN, error_msg="shutting down")

    def _plan(self, start: tuple[float, float], goal: tuple[float, float]) -> list[tuple[float, float]]:
        """The corners to drive through, the goal last; published on /plan (map frame) as Nav2 does."""
        if self._grid is None:
            return [goal]
        points = planner.plan(self._grid, self._blocked, start, goal)
        self._publish_plan(points)
        return points[1:]

    def _publish_plan(self, points: list[tuple[float, float]]) -> None:
        if self._grid is None:
            return
        msg = self._PathMsg()
        msg.header.frame_id = self.cfg.map_frame
        msg.header.stamp = self.get_clock().now().to_msg()
        for x, y in points:
            p = self._PoseStamped()
            p.header = msg.header
            p.pose.position.x, p.pose.position.y = float(x), float(y)
            p.pose.orientation.w = 1.0
            msg.poses.append(p)
        self._plan_pub.publish(msg)

    def _step(self, tx: float, ty: float, tyaw: float, dt: float) -> tuple[bool, float, float]:
        """One control step of the unicycle; returns (arrived, distance remaining, eta)."""
        dx, dy = tx - self.x, ty - self.y
        dist = math.hypot(dx, dy)
        v_max, w_max = self.cfg.linear_speed, self.cfg.angular_speed
        if dist > POSITION_TOLERANCE_M:
            err = _wrap(math.atan2(dy, dx) - self.yaw)
            turn = max(-w_max * dt, min(w_max * dt, err))
            self.yaw = _wrap(self.yaw + turn)
            if abs(err) < HEADING_BEFORE_DRIVING_RAD:
                step = min(v_max * dt, dist)
                self.x += step * math.cos(self.yaw)
                self.y += step * math.sin(self.yaw)
            dist = math.hypot(tx - self.x, ty - self.y)
            return False, dist, dist / v_max + abs(_wrap(tyaw - self.yaw)) / w_max
        err = _wrap(tyaw - self.yaw)
        if abs(err) > YAW_TOLERANCE_RAD:
            self.yaw = _wrap(self.yaw + max(-w_max * dt, min(w_max * dt, err)))
            return False, dist, abs(err) / w_max
        return True, dist, 0.0

    def _feedback(self, remaining: float, eta: float, elapsed: float):
        fb = self._NavigateToPose.Feedback()
        fb.current_pose.header.frame_id = self.cfg.map_frame
        fb.current_pose.header.stamp = self.get_clock().now().to_msg()
        with self._lock:
            fb.current_pose.pose.position.x, fb.current_pose.pose.position.y = self.x, self.y
            q = yaw_quat_ros(self.yaw)
        o = fb.current_pose.pose.orientation
        o.x, o.y, o.z, o.w = q
        fb.distance_remaining = float(remaining)
        fb.navigation_time.sec, fb.navigation_time.nanosec = int(elapsed), int((elapsed % 1) * 1e9)
        fb.estimated_time_remaining.sec = int(eta)
        fb.estimated_time_remaining.nanosec = int((eta % 1) * 1e9)
        return fb


def run(config: SimConfig, ros_args: list[str] | None = None) -> None:
    """``ros_args``: ``--ros-args …`` (a namespace, remaps) as ``ros2 run`` passes them."""
    rclpy.init(args=["mrpos", *(ros_args or [])])
    node = SimRobot(config)
    executor = MultiThreadedExecutor(num_threads=4)
    executor.add_node(node)
    try:
        executor.spin()
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
