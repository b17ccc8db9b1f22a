"""A simulated robot for demos and tests: NavigateToPose and NavigateThroughPoses action servers
over a unicycle model.

It is not Nav2, but it behaves like a robot that runs it: given a map it publishes it on /map
(transient local, as map_server does), plans around the obstacles (A*, daemon/planner.py) and
publishes the plan on /plan (nav_msgs/Path, as Nav2's planner server does); without a map it
drives straight. It turns toward each waypoint, drives to it, turns to the goal's heading, sends
feedback on the way, honours cancel and preemption, and broadcasts map -> odom -> base_link on /tf.
Through several poses it passes each but the last without stopping to turn, as Nav2 does, and counts
the poses not yet passed in its feedback.

Goals meet Nav2 Jazzy's rules (navigation2, branch jazzy), which the daemon must live with:
- a new goal on the action being driven preempts it: the old goal ends ABORTED with an empty
  result (nav2_util's SimpleActionServer: accept_pending_goal aborts the current handle);
- a goal on the other action while one runs is accepted and then ABORTED at once, and the running
  one goes on (bt_navigator's navigators share one tree: "Requested navigation from ... while
  another navigator is processing, rejecting request");
- a failure carries the tree's error code (a planner's ComputePathToPose code, nav2_codes) and an
  empty ``error_msg``, as bt_action_server's populateErrorCode leaves it;
- with ``needs_initial_pose`` it is not localised until a pose comes on ``initialpose`` (RViz's
  "2D Pose Estimate", as AMCL takes it): no map -> odom on /tf, and a goal is aborted at once
  (navigate_to_pose.cpp's initializeGoalPose: "Initial robot pose is not available").
"""

from __future__ import annotations

import json
import math
import signal
import threading
import time
from functools import partial
from typing import Any

import rclpy
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from . import nav2_codes, occupancy, planner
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
        from nav2_msgs.action import NavigateThroughPoses, NavigateToPose
        from tf2_msgs.msg import TFMessage

        self.cfg = config
        self.x, self.y, self.yaw = config.x, config.y, config.yaw
        self._lock = threading.Lock()
        self._current = None  # the goal handle being driven
        self._current_action: Any = None  # the action (type) it came on
        self._refused: set[bytes] = set()  # goals of the other action, accepted while one ran
        self._goals = 0
        self._numbers: dict[bytes, int] = {}  # goal id -> its place in arrival order
        self._halting = threading.Event()  # stopping: goals being driven are aborted
        self._driving = threading.Condition(self._lock)
        self._drives = 0  # execute callbacks running
        group = ReentrantCallbackGroup()
        self._servers = [
            ActionServer(
                self,
                action,
                name,
                execute_callback=partial(self._execute, action),
                goal_callback=self._on_goal,
                handle_accepted_callback=partial(self._on_accepted, action),
                cancel_callback=lambda _goal: CancelResponse.ACCEPT,
                callback_group=group,
            )
            for action, name in (
                (NavigateToPose, config.action_name),
                (NavigateThroughPoses, config.through_poses_action_name),
            )
        ]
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
        self.localised = not config.needs_initial_pose
        if config.needs_initial_pose:
            from geometry_msgs.msg import PoseWithCovarianceStamped

            self.create_subscription(PoseWithCovarianceStamped, "initialpose", self._on_initial_pose, 1)
        self.create_timer(1.0 / config.rate_hz, self._broadcast, callback_group=group)
        # What Nav2 and a robot driver also offer: bt_navigator's lifecycle state (a lifecycle node's
        # get_state service) and the battery (sensor_msgs/BatteryState, percentage 0..1), relative
        # names so that they follow a namespace as Nav2's multi-robot bringup does.
        from lifecycle_msgs.srv import GetState
        from sensor_msgs.msg import BatteryState

        self.create_service(GetState, "bt_navigator/get_state", self._get_state, callback_group=group)
        self._battery_pub = self.create_publisher(BatteryState, "battery_state", 10)
        self._BatteryState = BatteryState
        self.create_timer(1.0, self._publish_battery, callback_group=group)
        self.get_logger().info(
            f"sim robot at ({self.x:.2f}, {self.y:.2f}) serving '{config.action_name}' and "
            f"'{config.through_poses_action_name}' ({ros_env_summary()})"
        )

    def _get_state(self, request: Any, response: Any) -> Any:
        from lifecycle_msgs.msg import State

        active = self.cfg.lifecycle_active
        response.current_state.id = State.PRIMARY_STATE_ACTIVE if active else State.PRIMARY_STATE_INACTIVE
        response.current_state.label = "active" if active else "inactive"
        return response

    def _publish_battery(self) -> None:
        msg = self._BatteryState()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.percentage = self.cfg.battery_pct / 100.0
        msg.power_supply_status = self._BatteryState.POWER_SUPPLY_STATUS_DISCHARGING
        msg.present = True
        self._battery_pub.publish(msg)

    def _on_initial_pose(self, msg: Any) -> None:
        p, o = msg.pose.pose.position, msg.pose.pose.orientation
        with self._lock:
            self.x, self.y, self.yaw = p.x, p.y, ros_yaw((o.x, o.y, o.z, o.w))
            self.localised = True
        self.get_logger().info(f"initial pose ({p.x:.2f}, {p.y:.2f}): localised")

    def _broadcast(self) -> None:
        stamp = self.get_clock().now().to_msg()
        with self._lock:
            pose = (self.x, self.y, 0.0), yaw_quat_ros(self.yaw)
            localised = self.localised
        msg = self._TFMessage()
        msg.transforms = [transform_stamped(stamp, self.cfg.odom_frame, self.cfg.base_frame, *pose)]
        if localised:  # AMCL publishes map -> odom only once it has a pose to start from
            msg.transforms.insert(
                0, transform_stamped(stamp, self.cfg.map_frame, self.cfg.odom_frame, (0, 0, 0), (0, 0, 0, 1))
            )
        self._tf.publish(msg)

    @staticmethod
    def _stamped(request: Any) -> list[Any]:
        """The poses a goal asks for, in order: one (NavigateToPose) or several (NavigateThroughPoses)."""
        return list(request.poses) if hasattr(request, "poses") else [request.pose]

    @classmethod
    def _stops(cls, request: Any) -> list[tuple[float, float, float]]:
        """Those poses as (x, y, yaw) in the map."""
        stops = []
        for p in (stamped.pose for stamped in cls._stamped(request)):
            o = p.orientation
            stops.append((p.position.x, p.position.y, ros_yaw((o.x, o.y, o.z, o.w))))
        return stops

    def _on_goal(self, goal: Any) -> GoalResponse:
        if not self.cfg.lifecycle_active:  # nav2_util's SimpleActionServer: "Action server is inactive"
            self.get_logger().warning("Action server is inactive. Rejecting the goal.")
            return GoalResponse.REJECT
        stops = self._stamped(goal)
        if not stops:
            self.get_logger().warning("rejecting a goal with no poses")
            return GoalResponse.REJECT
        for stop in stops:
            frame = stop.header.frame_id
            if frame and frame != self.cfg.map_frame:
                self.get_logger().warning(
                    f"rejecting a goal in frame '{frame}': this robot drives in '{self.cfg.map_frame}'"
                )
                return GoalResponse.REJECT
        if self.cfg.accept_delay_s:
            time.sleep(self.cfg.accept_delay_s)  # a reentrant group: other callbacks go on meanwhile
        return GoalResponse.ACCEPT

    def _on_accepted(self, action: Any, handle: Any) -> None:  # action: the ROS action type
        with self._lock:
            self._goals += 1
            number = self._goals
            running = self._current is not None and self._current.is_active
            if running and self._current_action is not action:
                self._refused.add(bytes(handle.goal_id.uuid))  # the other navigator is processing
            else:
                self._current, self._current_action = handle, action  # preempts the one being driven
        if self.cfg.goal_log:
            stops = [dict(zip(("x", "y", "yaw"), stop, strict=True)) for stop in self._stops(handle.request)]
            line: dict[str, object] = {"n": number, "t": time.time(), **stops[-1]}
            if len(stops) > 1:
                line["poses"] = stops
            with open(self.cfg.goal_log, "a") as f:
                f.write(json.dumps(line) + "\n")
        with self._lock:
            self._numbers[bytes(handle.goal_id.uuid)] = number
        handle.execute()

    def halt(self, timeout_s: float = 1.0) -> None:
        """Aborts the goals being driven, while ROS can still tell their clients so, and waits
        (up to ``timeout_s``) for them to end: a process stopping in the middle of a drive, as
        Nav2's navigator aborts its goal when it is deactivated."""
        self._halting.set()
        with self._driving:
            self._driving.wait_for(lambda: self._drives == 0, timeout_s)

    def _execute(self, action: Any, handle: Any) -> Any:
        with self._driving:
            self._drives += 1
        try:
            return self._drive(action, handle)
        finally:
            with self._driving:
                self._drives -= 1
                self._driving.notify_all()

    def _drive(self, action: Any, handle: Any) -> Any:
        Result = action.Result
        stops = self._stops(handle.request)
        dt = 1.0 / self.cfg.rate_hz
        started = time.monotonic()
        last_feedback = 0.0
        fed_index = -1  # the stop the last feedback was about
        with self._lock:
            number = self._numbers.get(bytes(handle.goal_id.uuid), 0)
            refused = bytes(handle.goal_id.uuid) in self._refused
            self._refused.discard(bytes(handle.goal_id.uuid))
        if refused:
            self.get_logger().error("Requested navigation while another navigator is processing, rejecting request.")
            handle.abort()
            return Result()
        with self._lock:
            localised = self.localised
        if not localised:
            self.get_logger().error("Initial robot pose is not available.")
            handle.abort()
            return Result()
        for index, (tx, ty, tyaw) in enumerate(stops):
            last = index == len(stops) - 1
            with self._lock:
                here = (self.x, self.y)
            try:
                waypoints = self._plan(here, (tx, ty))
            except planner.NoPath as no:
                self.get_logger().warning(str(no))
                handle.abort()
                # ComputePathThroughPoses' codes are ComputePathToPose's a hundred higher
                code = no.code + (nav2_codes.THROUGH_POSES if len(stops) > 1 else 0)
                return Result(error_code=code, error_msg="")
            # beyond this stop: the straight legs between the stops still ahead
            beyond = planner.length([stop[:2] for stop in stops[index:]])
            while True:
                if self._halting.is_set():
                    handle.abort()
                    return Result()
                if not rclpy.ok():  # ROS is gone: nobody can be told
                    return Result()
                with self._lock:
                    preempted = self._current is not handle
                if preempted:
                    handle.abort()
                    return Result()
                if handle.is_cancel_requested:
                    handle.canceled()
                    return Result()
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
                    elif not last:  # a stop on the way: pass through it, as Nav2 passes a route's poses
                        heading = math.atan2(stops[index + 1][1] - ty, stops[index + 1][0] - tx)
                        _, remaining, eta = self._step(tx, ty, heading, dt)
                        done = remaining < 0.05
                    else:
                        done, remaining, eta = self._step(tx, ty, tyaw, dt)
                now = time.monotonic()
                # at 5 Hz, and at once on a new stop of a route: Nav2's navigator sends feedback every
                # tick of its tree, so no stop of a route goes by unreported however short its leg
                if now - last_feedback >= 0.2 or (done and last) or index != fed_index:
                    last_feedback, fed_index = now, index
                    fb = self._feedback(action, remaining + beyond, eta, now - started)
                    if hasattr(fb, "number_of_poses_remaining"):
                        fb.number_of_poses_remaining = len(stops) - index
                    handle.publish_feedback(fb)
                if done:
                    break
                time.sleep(dt)
        self._publish_plan([])
        handle.succeed()
        return Result()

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

    def _feedback(self, action: Any, remaining: float, eta: float, elapsed: float) -> Any:
        fb = action.Feedback()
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
    # Our own handlers, not rclpy's: its SIGINT handler shuts the context down at once, and a goal
    # being driven could then not be aborted ("feedback publisher is invalid", an ERROR and a
    # traceback on every Ctrl-C mid-drive). SIGTERM and SIGHUP stop it the same way.
    rclpy.init(args=["mrpos", *(ros_args or [])], signal_handler_options=SignalHandlerOptions.NO)
    node = SimRobot(config)
    executor = MultiThreadedExecutor(num_threads=4)
    executor.add_node(node)
    stop = threading.Event()
    for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(signum, lambda *_: stop.set())

    def spin() -> None:
        try:
            executor.spin()
        except rclpy.executors.ExternalShutdownException:
            pass
        finally:
            stop.set()  # the executor ended without a signal (ROS shut down): the process ends too

    threading.Thread(target=spin, name="ros-executor", daemon=True).start()
    try:
        stop.wait()
        node.halt()
    finally:
        executor.shutdown(timeout_sec=1.0)
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
