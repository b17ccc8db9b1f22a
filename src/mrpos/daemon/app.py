"""The daemon: backend events in, ROS goals and frames out, robot pose and status back."""

from __future__ import annotations

import logging
import signal
import threading
import time
from collections.abc import Callable
from datetime import datetime
from typing import Any

from mrpos.backend import wire
from mrpos.backend.domain import payloads as P
from mrpos.backend.domain.events import EventType
from mrpos.backend.domain.state import TERMINAL_STATUSES, NavigationStatus

from .backend import BackendClient, LogStartedOver
from .config import DaemonSettings
from .cursor import Cursor
from .navigator import Goal, Navigator, TargetPose, make_navigator, target_pose
from .reports import Reports

log = logging.getLogger("mrpos.daemon")


CONDITION_EVERY_S = 2.0  # how often the robot's condition is read (it changes slowly)
CONDITION_RESEND_S = 10.0  # sent unchanged this often all the same


class Daemon:
    def __init__(
        self, settings: DaemonSettings, backend: BackendClient | None = None, navigator: Navigator | None = None
    ):
        """``backend`` and ``navigator`` are the seams for tests; by default they follow the settings."""
        self.settings = settings
        self.backend = backend or BackendClient(settings.backend, settings.token, ca_file=settings.ca_file)
        self.cursor = Cursor(settings.cursor_file)
        self._stop = threading.Event()
        self.reports = Reports(self._send_report)
        self.navigator: Navigator = navigator or make_navigator(settings, self._report)
        self._beacons: dict[str, TargetPose] = {}
        # what the backend was last sent of the robot's map (our digest, and the backend's) and plan
        self._sent_map: str | None = None
        self._held_map: str | None = None
        self._map_checked = 0.0
        self._sent_plan = 0
        self._requests_after: float | None = None  # set when the backend's log started over (run)
        self._sent_condition: dict[str, Any] | None = None
        self._condition_sent_at = float("-inf")

    def _report(self, navigation_id: str, status: NavigationStatus, **details: Any) -> None:
        """What the navigator says of a navigation: queued for the backend, and the goal the robot
        drives kept in the cursor from when it is taken until it ends (for a restart)."""
        if status == NavigationStatus.ACCEPTED:
            ref = self.navigator.goal_ref(navigation_id)
            if ref is not None:
                self.cursor.drive(navigation_id, ref)
        elif status in TERMINAL_STATUSES:
            self.cursor.ended(navigation_id)
        self.reports(navigation_id, status, **details)

    def _reconcile(self) -> None:
        """After a restart: what the backend holds open for this robot against what the robot
        drives. The goal the cursor says was driving is followed to its end; any other open
        navigation of this robot ended with the daemon that sent it, and is reported so."""
        me, running = self.settings.robot_id, self.cursor.running
        for nav in self.backend.navigations(["requested", "accepted", "active"]):
            nav_id = nav.id
            if nav.robot_id != me and not (nav.robot_id is None and self.cursor.was_handled(nav_id)):
                continue
            if nav.status == "requested" and not self.cursor.was_handled(nav_id):
                continue  # not taken yet: the event stream brings it, or it predates this daemon
            if running is not None and running["navigation_id"] == nav_id:
                if self.navigator.adopt(nav_id, running["goal"]):
                    log.info("navigation %s: following the goal the robot was driving before the restart", nav_id)
                    running = None
                    continue
            log.warning("navigation %s was open when the daemon stopped; reporting it failed", nav_id)
            self._report(
                nav_id,
                NavigationStatus.FAILED,
                error_code=0,
                error_msg="the robot's daemon restarted during this navigation; say Go again",
            )
        if running is not None:  # ended while the daemon was away, or reported failed above
            self.cursor.ended(running["navigation_id"])

    def _send_report(self, navigation_id: str, status: NavigationStatus, details: dict[str, Any]) -> None:
        # every report names the robot, so the navigation knows who drove it even if "accepted" was lost
        self.backend.report(navigation_id, status, **{"robot_id": self.settings.robot_id, **details})

    def _load_beacons(self) -> tuple[str | None, int]:
        """The beacons as the backend holds them now; returns its log and the seq they are of."""
        state = self.backend.state()
        self._beacons = {b.id: target_pose(b) for b in state.beacons}
        self.navigator.set_beacons(self._beacons)
        return state.log, state.seq

    def _follow_from(self, log_id: str | None, head: int) -> None:
        """Resume at the persisted cursor where it is of the backend's log; else start at its end.
        A first start acts on what happens from now on, not on old requests; a cursor of another log
        (the backend's database made anew) names nothing there, and following it would skip events."""
        if self.cursor.of_another_log(log_id, head):
            if self.cursor.seq is not None:
                log.warning(
                    "cursor %d is of another event log than the backend's (%s, last event %d); starting at %d",
                    self.cursor.seq,
                    log_id or "a backend that names none",
                    head,
                    head,
                )
            self.cursor.reset(head, log_id)
        elif log_id is not None and self.cursor.log is None:
            self.cursor.learn_log(log_id)

    def handle(self, event: wire.Event) -> None:
        try:
            kind = EventType(event.type)
        except ValueError:
            return  # a newer backend's event type: nothing this daemon acts on
        stream_id = event.stream_id
        match kind:
            case EventType.BEACON_CREATED | EventType.BEACON_MOVED:  # they carry the whole pose
                beacon = P.decode(kind, event.payload)
                if isinstance(beacon, P.BeaconCreated | P.BeaconMoved):
                    p, q = beacon.position, beacon.rotation
                    self._beacons[stream_id] = ((p.x, p.y, p.z), (q.x, q.y, q.z, q.w))
                    self.navigator.set_beacons(self._beacons)
            case EventType.BEACON_DELETED:
                self._beacons.pop(stream_id, None)
                self.navigator.set_beacons(self._beacons)
            case EventType.BEACON_RESTORED:
                self._load_beacons()  # a restore carries no pose; the backend's state has it (and this republishes)
            case EventType.NAVIGATION_REQUESTED:
                asked = P.decode(kind, event.payload)
                if isinstance(asked, P.NavigationRequested) and asked.robot_id in (None, self.settings.robot_id):
                    if self._before_we_lost_the_old_log(event):
                        log.info("navigation %s is older than this daemon's last word from the old log", stream_id)
                        return
                    self._navigate(stream_id)
            case EventType.NAVIGATION_CANCEL_REQUESTED:
                if not self.navigator.cancel(stream_id):
                    log.info("cancel of %s: not this robot's current goal", stream_id)

    def _before_we_lost_the_old_log(self, event: wire.Event) -> bool:
        if self._requests_after is None:
            return False
        recorded = datetime.fromisoformat(event.metadata.recorded_at.replace("Z", "+00:00")).timestamp()
        return recorded < self._requests_after

    def _navigate(self, nav_id: str) -> None:
        if self.cursor.was_handled(nav_id):
            log.info("navigation %s was sent before this restart; not sending it again", nav_id)
            return
        navigation = self.backend.navigation(nav_id)
        if navigation.status != "requested" or navigation.cancel_requested:
            log.info("navigation %s is %s; nothing to send", nav_id, navigation.status)
            return
        self.cursor.mark_handled(nav_id)
        log.info("navigation %s: sending the robot to beacon %s", nav_id, navigation.beacon_id)
        self.navigator.navigate(Goal.of(navigation))

    def _every(self, rate_hz: float, work: Callable[[], None], what: str) -> None:
        """``work`` at ``rate_hz`` until stopped. While it fails (the backend gone away) the wait
        doubles up to reconnect_max_s, so that a daemon whose backend is gone costs next to nothing."""
        period = wait = 1.0 / rate_hz
        while not self._stop.wait(wait):
            try:
                work()
                wait = period
            except Exception as exc:  # the robot or the backend away: try again, later each time
                log.debug("%s failed: %s", what, exc)
                wait = min(wait * 2, max(period, self.settings.reconnect_max_s))

    def _report_pose(self) -> None:
        pose = self.navigator.robot_pose()
        if pose is not None:
            self.backend.robot_pose(self.settings.robot_id, *pose)

    def report_condition(self, now: float) -> None:
        """Localised, Nav2 ready, battery: sent when it changes, and again every CONDITION_RESEND_S
        so that a restarted backend hears it (it keeps conditions in memory)."""
        condition = self.navigator.condition()
        if condition is None:
            return
        if condition != self._sent_condition or now - self._condition_sent_at >= CONDITION_RESEND_S:
            self.backend.robot_condition(self.settings.robot_id, condition)
            self._sent_condition, self._condition_sent_at = condition, now

    def report_map_and_plan(self, now: float) -> None:
        """The map when it changes, or when the backend no longer holds it (a restart); a new plan once."""
        s = self.settings
        grid = self.navigator.robot_map()
        if grid is not None:
            digest = grid.digest
            recheck = now - self._map_checked >= s.map_check_s
            if recheck:
                self._map_checked = now
            if digest != self._sent_map or (recheck and self.backend.held_map_digest(s.robot_id) != self._held_map):
                t, q = (c := s.colocalization().map_from_target).translation, c.rotation
                frame = {
                    "translation": {"x": t[0], "y": t[1], "z": t[2]},
                    "rotation": {"x": q[0], "y": q[1], "z": q[2], "w": q[3]},
                }
                body = {**grid.packed(), "map_from_target": frame, "footprint_radius_m": s.footprint_radius_m}
                self._held_map = self.backend.robot_map(s.robot_id, body)
                self._sent_map = digest
                log.info("map of %d x %d cells sent (digest %s)", grid.width, grid.height, self._held_map)
        plan = self.navigator.robot_plan()
        if plan is not None and plan.number != self._sent_plan:
            self.backend.robot_path(s.robot_id, plan.frame_id, plan.points)
            self._sent_plan = plan.number

    def run(self) -> None:
        self.navigator.start()
        loops = [
            (self.settings.pose_rate_hz, self._report_pose, "pose report"),
            (self.settings.path_rate_hz, lambda: self.report_map_and_plan(time.monotonic()), "map or path report"),
            (1.0 / CONDITION_EVERY_S, lambda: self.report_condition(time.monotonic()), "condition report"),
        ]
        for loop in loops:
            threading.Thread(target=self._every, args=loop, daemon=True).start()
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):  # a closed terminal stops it cleanly too
            signal.signal(sig, lambda *_: self.stop())
        try:
            while not self._stop.is_set():
                try:
                    log_id, head = self._load_beacons()
                    break
                except Exception as exc:
                    log.warning("backend unreachable at start (%s); retrying", exc)
                    self._stop.wait(1.0)
            if self._stop.is_set():
                return
            try:
                self._reconcile()
            except Exception as exc:  # the backend gone again: its navigations stay as they were
                log.warning("could not reconcile open navigations: %s", exc)
            self._follow_from(log_id, head)
            log.info(
                "daemon for robot %s: %s via %s",
                self.settings.robot_id,
                self.settings.backend,
                self.settings.navigation,
            )
            while not self._stop.is_set():
                try:
                    self._follow()
                except LogStartedOver as new:
                    # Met while following: its events came while this daemon was away from the old
                    # log, as missed events of one log do, so it is read from its start; a Go
                    # recorded before the old log was last heard is history, not a request to us.
                    log.warning("%s: its beacons read anew, following it from its start", new)
                    self._requests_after = self.backend.last_heard
                    self._start_over()
        finally:
            self.navigator.close()
            self.reports.close(timeout_s=3.0)
            self.backend.close()

    def _start_over(self) -> None:
        while not self._stop.is_set():
            try:
                log_id, _head = self._load_beacons()
                self.cursor.reset(0, log_id)
                return
            except Exception as exc:
                log.warning("backend unreachable (%s); retrying", exc)
                self._stop.wait(1.0)

    def _follow(self) -> None:
        after, log_id = self.cursor.seq or 0, self.cursor.log
        for event in self.backend.events(after, self._stop.is_set, self.settings.reconnect_max_s, log_id):
            try:
                self.handle(event)
            except Exception:
                log.exception("handling event %s failed", event.seq)
            self.cursor.advance(event.seq)

    def stop(self) -> None:
        self._stop.set()
        self.backend.interrupt()  # unblocks the stream read; the last reports still go out
