"""The daemon's ROS 2 side: Nav2 goals and routes (or /goal_pose), beacon frames on /tf_static, robot pose from TF."""

from __future__ import annotations

import logging
import threading
import time
import uuid
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from rclpy.action import ActionClient
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.clock import JumpThreshold
from rclpy.duration import Duration
from rclpy.node import Node

from mrpos.backend.domain.state import NavigationStatus

from . import nav2_codes, occupancy, ros_params
from .navigator import Goal, PlannedPath, Report, TargetPose
from .ros_common import MAP_QOS, TF_QOS, TF_STATIC_LISTENER_QOS, TF_STATIC_QOS, transform_stamped
from .tf_buffer import TfBuffer

DISCOVERY_S = 5.0  # how long a service may take to be discovered before its absence says something

if TYPE_CHECKING:
    from .config import DaemonSettings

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
    route: bool = False  # sent as NavigateThroughPoses (else NavigateToPose)
    replaced_by: str | None = None  # a newer navigation took its place on the robot
    ended: threading.Event = field(default_factory=threading.Event)  # its last report is made
    goal_id: bytes | None = None  # the action goal's UUID, set when it is sent


def log_through(node: Node) -> None:
    """The daemon process's log lines go out through its node's logger (console and /rosout), once."""
    logger = logging.getLogger("mrpos.daemon")
    if not any(isinstance(h, ros_params.RosLogHandler) for h in logger.handlers):
        logger.addHandler(ros_params.RosLogHandler(node))
        logger.propagate = False  # not printed a second time by the root handler
        if logger.getEffectiveLevel() == logging.NOTSET:
            logger.setLevel(logging.INFO)


class DaemonNode(Node):
    def __init__(self, settings: DaemonSettings, report: Report):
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
        # tf2 cannot forget a static frame: a deleted beacon's stays in every running buffer (until
        # that node restarts), though the next latched message no longer carries it. Markers can be
        # deleted, so RViz shows exactly the live beacons from this topic.
        self._markers = None
        if settings.markers_topic:
            from visualization_msgs.msg import Marker, MarkerArray

            self._Marker, self._MarkerArray = Marker, MarkerArray
            self._markers = self.create_publisher(MarkerArray, settings.markers_topic, TF_STATIC_QOS)
        # Under use_sim_time the clock reads 0 until /clock is heard, and jumps back when a bag
        # loops: the frames are sent again then, so their stamps follow the simulator's time.
        self._clock_jumps = self.get_clock().create_jump_callback(
            JumpThreshold(min_forward=Duration(seconds=1), min_backward=Duration(nanoseconds=-1)),
            post_callback=lambda _jump: self.publish_static(),
        )
        self.tf = TfBuffer()
        self.create_subscription(TFMessage, "/tf", self.tf.add, TF_QOS, callback_group=group)
        self.create_subscription(
            TFMessage, "/tf_static", self.tf.add_static, TF_STATIC_LISTENER_QOS, callback_group=group
        )
        self._lock = threading.Lock()
        self._current: _Running | None = None
        # a goal of the other action than the one running: sent once that one's result is in
        self._queued: tuple[Goal, _Running] | None = None
        self._beacons: dict[str, TargetPose] = {}
        self.robot_map: occupancy.Grid | None = None
        self.robot_plan: PlannedPath | None = None
        if settings.map_topic or settings.plan_topic:
            from nav_msgs.msg import OccupancyGrid
            from nav_msgs.msg import Path as PathMsg

            if settings.map_topic:
                self.create_subscription(OccupancyGrid, settings.map_topic, self._on_map, MAP_QOS, callback_group=group)
            if settings.plan_topic:
                self.create_subscription(PathMsg, settings.plan_topic, self._on_plan, 10, callback_group=group)
        self._battery = None  # the latest sensor_msgs/BatteryState
        if settings.battery_topic:
            from sensor_msgs.msg import BatteryState

            self._charging = BatteryState.POWER_SUPPLY_STATUS_CHARGING
            self.create_subscription(BatteryState, settings.battery_topic, self._on_battery, 10, callback_group=group)
        # Nav2's lifecycle: bt_navigator (a lifecycle node) answers get_state; only "active" takes goals.
        # Asked now and then without waiting on the executor: a Nav2 not up yet must not stall TF.
        self._lifecycle = None
        self._active: bool | None = None
        self._looked_since = time.monotonic()  # a service is found by discovery, which takes a moment
        if settings.lifecycle_node and settings.navigation == "nav2":
            from lifecycle_msgs.srv import GetState

            self._lifecycle = self.create_client(GetState, f"{settings.lifecycle_node}/get_state", callback_group=group)
            self._GetState = GetState

    # --- the robot's condition: localised, Nav2 active, battery ------------------------------

    def _on_battery(self, msg: Any) -> None:
        self._battery = msg

    def ask_lifecycle(self) -> None:
        """Ask bt_navigator its lifecycle state; the answer lands in ``condition`` later. No service
        (Nav2 not started, or its node named otherwise): not active, as far as anyone can tell."""
        if self._lifecycle is None:
            return
        if not self._lifecycle.service_is_ready():
            # unknown while discovery may still find it (a daemon started beside Nav2 would say
            # "not ready", then "ready"); after that, not active as far as anyone can tell
            if self._active is not None or time.monotonic() - self._looked_since >= DISCOVERY_S:
                self._active = False
            return
        future = self._lifecycle.call_async(self._GetState.Request())
        future.add_done_callback(self._on_lifecycle)

    def _on_lifecycle(self, future: Any) -> None:
        from lifecycle_msgs.msg import State

        answer = future.result()
        self._active = answer is not None and answer.current_state.id == State.PRIMARY_STATE_ACTIVE

    def condition(self) -> dict[str, Any]:
        """What the backend shows of the robot besides its pose; a field is left out where the
        robot's stack does not say it."""
        out: dict[str, Any] = {"localised": self.robot_pose_in_target() is not None}
        if self._active is not None:
            out["navigation_ready"] = self._active
        b = self._battery
        if b is not None:
            # BatteryState.percentage is 0..1, NaN where the driver does not know it
            if b.percentage == b.percentage:
                out["battery_pct"] = round(max(0.0, min(1.0, float(b.percentage))) * 100, 1)
            out["charging"] = b.power_supply_status == self._charging
        return out

    # --- the robot's map and plan, for the backend to show ------------------------------------

    def _on_map(self, msg: Any) -> None:
        self.robot_map = occupancy.from_message(msg)

    def _on_plan(self, msg: Any) -> None:
        number = self.robot_plan.number + 1 if self.robot_plan else 1
        points = tuple((float(p.pose.position.x), float(p.pose.position.y)) for p in msg.poses)
        self.robot_plan = PlannedPath(number, msg.header.frame_id or self.settings.map_frame, points)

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
        self._publish_markers(stamp, beacons)

    def _publish_markers(self, stamp: Any, beacons: list[tuple[str, TargetPose]]) -> None:
        """Every live beacon as an arrow along its facing and its frame's name above it, after a
        DELETEALL: one latched message is the whole set, so a deleted beacon disappears in RViz."""
        if self._markers is None:
            return
        from .frames import unity_to_ros_position, unity_to_ros_rotation

        Marker = self._Marker
        clear = Marker(action=Marker.DELETEALL, ns="mrpos_beacons")
        clear.header.frame_id = self.settings.target_frame
        out = [clear]
        for k, (beacon_id, (p, q)) in enumerate(beacons):
            (x, y, z), (qx, qy, qz, qw) = unity_to_ros_position(p), unity_to_ros_rotation(q)
            for shape, offset in ((Marker.ARROW, 0.0), (Marker.TEXT_VIEW_FACING, 0.3)):
                m = Marker(ns="mrpos_beacons", id=2 * k + (shape == Marker.TEXT_VIEW_FACING), type=shape)
                m.header.frame_id, m.header.stamp, m.action = self.settings.target_frame, stamp, Marker.ADD
                m.pose.position.x, m.pose.position.y, m.pose.position.z = x, y, z + offset
                o = m.pose.orientation
                o.x, o.y, o.z, o.w = qx, qy, qz, qw
                m.scale.x, m.scale.y, m.scale.z = (0.4, 0.05, 0.05) if shape == Marker.ARROW else (0.1, 0.1, 0.1)
                m.color.r, m.color.g, m.color.b, m.color.a = 0.18, 0.49, 0.96, 1.0
                m.text = beacon_frame(beacon_id) if shape == Marker.TEXT_VIEW_FACING else ""
                out.append(m)
        self._markers.publish(self._MarkerArray(markers=out))

    # --- navigation --------------------------------------------------------------------------

    def pose_msg(self, goal: Goal) -> Any:
        return self.stop_msg((goal.position, goal.rotation))

    def stop_msg(self, pose: TargetPose) -> Any:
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
                NavigationStatus.REJECTED,
                error_code=3,
                error_msg="goal_pose mode sends one pose; a route needs the nav2 or kachaka mode",
            )
            return
        self._goal_pub.publish(self.pose_msg(goal))
        self._report(goal.navigation_id, NavigationStatus.SENT)

    def send_goal(self, goal: Goal) -> None:
        """Nav2's NavigateToPose (NavigateThroughPoses for a route). A goal replaces the running one
        as Nav2 Jazzy allows: on the same action it is sent at once and Nav2 preempts (the old goal
        ends aborted, reported ``replaced``); on the other action Nav2 would refuse it while the
        first runs ("another navigator is processing"), so the first is cancelled and the new goal
        sent once its result is in."""
        nav_id = goal.navigation_id
        current = _Running(nav_id, stops=len(goal.stops), route=bool(goal.waypoints))
        cancel = None
        with self._lock:
            queued, self._queued = self._queued, None
            running = self._current if self._current is not None and not self._current.finished else None
            if running is not None:
                running.replaced_by = nav_id
            other_navigator = running is not None and running.route != current.route
            if running is not None and other_navigator:
                self._queued = (goal, current)
                if not running.cancel_asked:
                    running.cancel_asked = True  # a goal whose response is still coming is cancelled then
                    cancel = running.handle
            else:
                self._current = current
        if queued is not None:  # it never left: nothing to cancel on the robot
            self._report(queued[1].navigation_id, NavigationStatus.REPLACED, replaced_by=nav_id)
        if running is not None and other_navigator:
            log.info("navigation %s waits for %s to end (another navigator)", nav_id, running.navigation_id)
            if cancel is not None:
                cancel.cancel_goal_async()
            return
        if running is not None:
            log.info("navigation %s preempts %s", nav_id, running.navigation_id)
        self._send(goal, current)

    def _ended(self, goal: _Running) -> None:
        """``goal`` has its result (or was never taken): the goal waiting on it is sent now. A goal
        that was preempted ends after its successor took its place: the queue waits on that one."""
        with self._lock:
            if self._current is not goal:
                return
            waiting, self._queued = self._queued, None
            self._current = waiting[1] if waiting is not None else None
        if waiting is not None:
            # _ended runs in an action client's callback: sending waits for the server (up to 5 s),
            # which must not hold one of the executor's threads, those that keep TF coming
            threading.Thread(target=self._send, args=waiting, name="mrpos-send", daemon=True).start()

    def _send(self, goal: Goal, current: _Running) -> None:
        nav_id = goal.navigation_id
        if goal.waypoints:  # a route: Nav2 drives through the poses in order
            client, name = self._through, self.settings.through_poses_action_name
            request = self._NavigateThroughPoses.Goal(poses=[self.stop_msg(stop) for stop in goal.stops])
        else:
            client, name = self._action, self.settings.action_name
            request = self._NavigateToPose.Goal(pose=self.pose_msg(goal))
        if not client.wait_for_server(timeout_sec=5.0):
            current.finished = True
            self._report(nav_id, NavigationStatus.REJECTED, error_code=2, error_msg=f"no action server '{name}'")
            self._ended(current)
            return
        from unique_identifier_msgs.msg import UUID

        # the goal's id is ours, so that it is known before the goal response (which a first
        # feedback can overtake) and a restarted daemon can find the goal by it
        current.goal_id = uuid.uuid4().bytes
        future = client.send_goal_async(
            request,
            feedback_callback=lambda fb: self._on_feedback(current, fb),
            goal_uuid=UUID(uuid=list(current.goal_id)),
        )
        future.add_done_callback(lambda f: self._on_goal_response(current, f))

    def goal_ref(self, navigation_id: str) -> dict[str, Any] | None:
        with self._lock:
            goal = self._current if self._current and self._current.navigation_id == navigation_id else None
        if goal is None or goal.goal_id is None:
            return None
        return {"goal_id": goal.goal_id.hex(), "route": goal.route, "stops": goal.stops}

    def adopt(self, navigation_id: str, ref: dict[str, Any]) -> bool:
        """Follow a goal sent by an earlier run of the daemon: any client may ask an action server
        for a goal's result by its id (and cancel it so), so a goal handle is made for that id."""
        from rclpy.action.client import ClientGoalHandle
        from unique_identifier_msgs.msg import UUID

        route = bool(ref.get("route"))
        client = self._through if route else self._action
        if not client.wait_for_server(timeout_sec=5.0):
            return False
        response = (self._NavigateThroughPoses if route else self._NavigateToPose).Impl.SendGoalService.Response()
        response.accepted = True
        goal_id = bytes.fromhex(ref["goal_id"])
        handle = ClientGoalHandle(client, UUID(uuid=list(goal_id)), response)
        goal = _Running(navigation_id, handle, stops=int(ref.get("stops", 1)), route=route, accepted=True)
        goal.goal_id = goal_id
        with self._lock:
            self._current = goal
        handle.get_result_async().add_done_callback(lambda f: self._on_result(goal, f))
        return True

    def stop_driving(self, timeout_s: float) -> None:
        """Cancel what the robot is driving and wait (``timeout_s``) for the result to be reported."""
        with self._lock:
            goal, queued, self._queued = self._current, self._queued, None
        if queued is not None:
            self._report(queued[1].navigation_id, NavigationStatus.CANCELED)
        if goal is None or goal.finished or goal.handle is None:
            return
        log.info("cancelling navigation %s: the daemon stops", goal.navigation_id)
        goal.cancel_asked, goal.replaced_by = True, None
        goal.handle.cancel_goal_async()
        goal.ended.wait(timeout_s)

    def cancel(self, navigation_id: str) -> bool:
        with self._lock:
            goal = self._current if self._current and self._current.navigation_id == navigation_id else None
            queued = self._queued if self._queued and self._queued[1].navigation_id == navigation_id else None
            if queued is not None:
                self._queued = None
        if queued is not None:  # still waiting for the goal before it to end: it never leaves
            self._report(navigation_id, NavigationStatus.CANCELED)
            return True
        if goal is None:
            return False
        # Sent but not yet answered: no handle to cancel with, so the answer does it
        # (_on_goal_response); dropping the cancel here let the robot drive the whole way.
        goal.cancel_asked = True
        if goal.handle is not None:
            goal.handle.cancel_goal_async()
        return True

    def _on_goal_response(self, goal: _Running, future: Any) -> None:
        handle = future.result()
        if not handle.accepted:
            goal.finished = True
            self._report(
                goal.navigation_id,
                NavigationStatus.REJECTED,
                error_code=1,
                error_msg="the navigation server rejected the goal",
            )
            self._ended(goal)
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
                self._report(goal.navigation_id, NavigationStatus.ACCEPTED)

    def _on_feedback(self, goal: _Running, message: Any) -> None:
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
        details: dict[str, float | int] = {
            "distance_remaining_m": round(float(fb.distance_remaining), 3),
            "eta_s": round(eta, 2),
        }
        if fb.number_of_recoveries > 0:  # spinning, backing up, clearing costmaps: a person wants to know
            details["recoveries"] = int(fb.number_of_recoveries)
        if waypoint is not None:
            details["waypoint"] = waypoint
        # callbacks run in parallel: the result's report must not overtake a route's last stop
        with goal.reporting:
            if goal.finished:
                return
            goal.last_progress, goal.waypoint = now, waypoint
            self._report(goal.navigation_id, NavigationStatus.ACTIVE, **details)

    def _on_result(self, goal: _Running, future: Any) -> None:
        from action_msgs.msg import GoalStatus

        wrapped = future.result()
        status, result = wrapped.status, wrapped.result
        with goal.reporting:
            goal.finished = True
            last = goal.stops - 1
            if status == GoalStatus.STATUS_SUCCEEDED and goal.stops > 1 and goal.waypoint != last:
                # a route that succeeded reached its last stop, whether or not a feedback said so in time
                self._report(
                    goal.navigation_id, NavigationStatus.ACTIVE, distance_remaining_m=0.0, eta_s=0.0, waypoint=last
                )
        if status == GoalStatus.STATUS_SUCCEEDED:
            self._report(goal.navigation_id, NavigationStatus.SUCCEEDED)
        elif status == GoalStatus.STATUS_UNKNOWN:  # an adopted goal the server no longer knows
            self._report(
                goal.navigation_id,
                NavigationStatus.FAILED,
                error_code=0,
                error_msg="the daemon restarted during the drive and the robot no longer knows the goal",
            )
        elif goal.replaced_by is not None:  # aborted by Nav2's preemption, or cancelled by us for it
            self._report(goal.navigation_id, NavigationStatus.REPLACED, replaced_by=goal.replaced_by)
        elif status == GoalStatus.STATUS_CANCELED:
            self._report(goal.navigation_id, NavigationStatus.CANCELED)
        else:
            code = int(result.error_code)
            self._report(
                goal.navigation_id,
                NavigationStatus.FAILED,
                error_code=code,
                error_msg=failure_text(code, result.error_msg),
            )
        goal.ended.set()
        self._ended(goal)

    # --- robot pose --------------------------------------------------------------------------

    def robot_pose_in_target(self) -> TargetPose | None:
        """The robot's pose as the API speaks it (target frame, Unity axes), or None without TF."""
        found = self.tf.lookup(self.settings.map_frame, self.settings.base_frame)  # at the chain's latest common time
        if found is None:
            return None
        return self._colo.map_to_target(found.transform.translation, found.transform.rotation)


def failure_text(code: int, message: str) -> str:
    """What a person reads of a failed navigation: Nav2's message, else its code's meaning."""
    if message:
        return message
    meaning = nav2_codes.describe(code)
    if meaning is not None:
        return f"{meaning} (Nav2 error {code})"
    return "the navigation server aborted the goal" + (f" (error {code})" if code else "")


def beacon_frame(beacon_id: str) -> str:
    return f"mrpos_beacon_{beacon_id.replace('-', '')[:8]}"
