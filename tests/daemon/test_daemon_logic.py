"""The daemon's decisions about events, with the backend behind httpx's MockTransport seam."""

import json
import time

import httpx

from mrpos.backend import wire
from mrpos.backend.domain.state import NavigationStatus
from mrpos.daemon.app import Daemon
from mrpos.daemon.backend import BackendClient
from mrpos.daemon.config import DaemonSettings, load
from mrpos.daemon.cursor import Cursor


class RecordingNavigator:
    """Stands in for a robot backend: these tests are about which events lead to goals."""

    def __init__(self):
        self.sent, self.beacons, self.canceled = [], {}, []

    def navigate(self, goal):
        self.sent.append(goal.navigation_id)

    def cancel(self, navigation_id):
        self.canceled.append(navigation_id)
        return True

    def set_beacons(self, beacons):
        self.beacons = dict(beacons)

    def goal_ref(self, navigation_id):
        return {"goal_id": f"goal-of-{navigation_id}"}

    def adopt(self, navigation_id, ref):
        self.adopted = (navigation_id, ref)
        return ref.get("alive", True)


# Every answer below is a whole one, as the server sends it: the daemon reads them through the
# backend's wire shapes, which refuse a missing field.
WHEN = "2026-01-01T10:00:00.000Z"
AUDIT = {"version": 1, "created_by": "t", "created_at": WHEN, "updated_at": WHEN}
POSE = {"position": {"x": 1, "y": 0, "z": 2}, "rotation": {"x": 0, "y": 0, "z": 0, "w": 1}}


def state(*beacons: dict, seq=0) -> dict:
    return {"log": "L1", "seq": seq, "labels": [], "beacons": list(beacons)}


def beacon(id_: str, pose: dict) -> dict:
    return {"id": id_, **pose, "label_id": None, "deleted": False, **AUDIT, "created_seq": 1, "updated_seq": 1}


def event(seq: int, type_: str, stream_id: str, payload: dict, recorded_at=WHEN) -> wire.Event:
    metadata = {"actor": {"name": "t", "role": "headset"}, "recorded_at": recorded_at}
    metadata |= {"correlation_id": None, "idempotency_key": None, "undoes": None}
    stream_type = "navigation" if type_.startswith("Navigation") else "beacon"
    return wire.Event.model_validate(
        {"seq": seq, "stream_id": stream_id, "stream_type": stream_type, "version": 1, "type": type_}
        | {"schema_version": 1, "payload": payload, "metadata": metadata}
    )


def backend(navigations: dict) -> BackendClient:
    def handle(request: httpx.Request) -> httpx.Response:
        if request.url.path.startswith("/v1/navigations/"):
            return httpx.Response(200, json=navigations[request.url.path.rsplit("/", 1)[1]])
        if request.url.path == "/v1/state":
            return httpx.Response(200, json=state())
        return httpx.Response(404)

    return BackendClient("http://backend", "t", transport=httpx.MockTransport(handle))


def nav(status="requested", robot_id=None, cancel=False, id_="n1"):
    return {
        "id": id_,
        "status": status,
        "cancel_requested": cancel,
        "beacon_id": "b1",
        "robot_id": robot_id,
        "goal": {"position": {"x": 0, "y": 0, "z": 1}, "rotation": {"x": 0, "y": 0, "z": 0, "w": 1}},
        "waypoints": [],
        "chosen": None,
        "feedback": None,
        "error_code": None,
        "error_msg": None,
        **AUDIT,
        "updated_seq": 5,
    }


def requested(robot_id=None, recorded_at=WHEN):
    payload = {"beacon_id": "b1", "robot_id": robot_id, **nav()["goal"]}
    return event(5, "NavigationRequested", "n1", payload, recorded_at)


def daemon(tmp_path, navigations, robot_id="r1"):
    return Daemon(
        DaemonSettings(robot_id=robot_id, cursor_file=tmp_path / "c.json"), backend(navigations), RecordingNavigator()
    )


def test_a_request_is_sent_once_and_recorded_before_sending(tmp_path):
    d = daemon(tmp_path, {"n1": nav()})
    d.handle(requested())
    assert d.navigator.sent == ["n1"]
    assert json.loads((tmp_path / "c.json").read_text())["handled"] == ["n1"]  # written ahead of the goal
    again = daemon(tmp_path, {"n1": nav()})  # a restart that replays the same event
    again.handle(requested())
    assert again.navigator.sent == []


def test_requests_for_other_robots_or_no_longer_pending_are_left_alone(tmp_path):
    d = daemon(tmp_path, {"n1": nav()})
    d.handle(requested(robot_id="someone-else"))
    for i, state in enumerate((nav(status="canceled"), nav(cancel=True), nav(status="accepted"))):
        sub = tmp_path / str(i)
        sub.mkdir()
        other = daemon(sub, {"n1": state})
        other.handle(requested())
        assert other.navigator.sent == []
    assert d.navigator.sent == []


def test_beacon_events_update_the_frames_and_cancel_reaches_the_node(tmp_path):
    d = daemon(tmp_path, {})
    d.handle(event(1, "BeaconCreated", "b1", POSE))
    assert d.navigator.beacons == {"b1": ((1, 0, 2), (0, 0, 0, 1))}
    d.handle(event(2, "BeaconDeleted", "b1", {}))
    assert d.navigator.beacons == {}
    d.handle(event(3, "NavigationCancelRequested", "n9", {}))
    assert d.navigator.canceled == ["n9"]


def test_cursor_survives_restart_and_only_moves_forward(tmp_path):
    c = Cursor(tmp_path / "cur.json")
    assert c.seq is None
    c.advance(7)
    c.advance(3)
    assert Cursor(tmp_path / "cur.json").seq == 7


def test_settings_from_flags_then_env_then_file(tmp_path, monkeypatch):
    from mrpos.backend.cli import build_parser

    f = tmp_path / "daemon.toml"
    f.write_text(
        'robot_id = "from-file"\nbackend = "http://file:8000/"\ntarget_yaw_deg = 90.0\nnavigation = "kachaka"\n'
    )
    monkeypatch.setenv("MRPOS_BACKEND", "http://env:8000")
    s = load(f, robot_id=None, token="tok")
    assert (s.robot_id, s.backend, s.token, s.target_yaw_deg) == ("from-file", "http://env:8000", "tok", 90.0)
    args = build_parser().parse_args(["daemon", "--config", str(f), "--robot-id", "flag", "--target-x", "1.5"])
    s = load(f, cli=args.settings(parsed_args=args))
    assert (s.robot_id, s.target_x, s.backend, s.navigation) == ("flag", 1.5, "http://env:8000", "kachaka")
    json_file = tmp_path / "daemon.json"
    json_file.write_text('{"robot_id": "from-json"}')
    assert load(json_file).robot_id == "from-json"
    assert load().robot_id == "robot-1"  # no file: the defaults


def test_cursor_reset_forgets_the_old_log(tmp_path):
    c = Cursor(tmp_path / "cur.json")
    c.advance(40)
    c.mark_handled("n1")
    c.reset(3)
    again = Cursor(tmp_path / "cur.json")
    assert again.seq == 3 and not again.was_handled("n1")


def test_a_cursor_is_of_one_log_and_one_kept_before_logs_had_ids_is_judged_by_its_seq(tmp_path):
    c = Cursor(tmp_path / "cur.json")
    assert c.of_another_log("L1", 10)  # nothing followed yet
    c.reset(12, "L1")
    again = Cursor(tmp_path / "cur.json")
    assert (again.log, again.seq) == ("L1", 12)
    assert not again.of_another_log("L1", 12) and again.of_another_log("L2", 50)  # a higher head is no excuse
    legacy = Cursor(tmp_path / "legacy.json")
    legacy.advance(30)  # no log recorded
    legacy.mark_handled("n1")
    assert not legacy.of_another_log("L1", 40) and legacy.of_another_log("L1", 20)
    assert not again.of_another_log(None, 12) and again.of_another_log(None, 11)  # a backend naming no log
    # a daemon started on it against a backend that names its log: the cursor learns the log and
    # keeps its place and what it handled (a goal sent before the upgrade is not sent again)
    d = Daemon(DaemonSettings(robot_id="r1", cursor_file=tmp_path / "legacy.json"), backend({}), RecordingNavigator())
    d._follow_from("L1", 40)
    kept = Cursor(tmp_path / "legacy.json")
    assert (kept.log, kept.seq, kept.was_handled("n1")) == ("L1", 30, True)


def test_after_the_log_started_over_a_go_older_than_the_old_logs_last_word_is_history(tmp_path):
    """The new log is read from its start; a request in it recorded before this daemon last heard
    the old log was not made to it (a database with a past swapped in), one recorded after was."""
    d = daemon(tmp_path, {"n1": nav()})
    d._requests_after = time.time()
    d.handle(requested(recorded_at="2026-01-01T10:00:00.000Z"))
    assert d.navigator.sent == []
    d.handle(requested(recorded_at="2099-01-01T10:00:00.000Z"))
    assert d.navigator.sent == ["n1"]


def test_a_restored_beacon_comes_back_with_its_pose_from_the_backend(tmp_path):
    def handle(request):
        return httpx.Response(200, json=state(beacon("b1", POSE), seq=3))

    d = Daemon(
        DaemonSettings(cursor_file=tmp_path / "c.json"),
        BackendClient("http://backend", "t", transport=httpx.MockTransport(handle)),
        RecordingNavigator(),
    )
    d.handle(event(3, "BeaconRestored", "b1", {}))
    assert d.navigator.beacons == {"b1": ((1, 0, 2), (0, 0, 0, 1))}


def test_a_report_survives_a_busy_backend_and_is_sent_under_one_key(tmp_path):
    seen = []

    def handle(request):
        seen.append((request.headers.get("Idempotency-Key"), json.loads(request.content)))
        if len(seen) == 1:
            raise httpx.ConnectError("backend restarting")
        return httpx.Response(503) if len(seen) == 2 else httpx.Response(200, json={})

    d = Daemon(
        DaemonSettings(robot_id="r1", cursor_file=tmp_path / "c.json"),
        BackendClient("http://backend", "t", transport=httpx.MockTransport(handle)),
        RecordingNavigator(),
    )
    d.reports("n1", "succeeded")
    assert d.reports.flush(timeout_s=10)
    assert len(seen) == 3 and len({key for key, _ in seen}) == 1 and seen[0][0]
    assert seen[-1][1] == {"status": "succeeded", "robot_id": "r1"}  # the robot names itself on every report


def test_a_report_the_backend_refuses_is_not_retried(tmp_path):
    calls = []

    def handle(request):
        calls.append(request)
        return httpx.Response(409, json={"detail": "navigation n1 is succeeded; it cannot become canceled"})

    BackendClient("http://backend", "t", transport=httpx.MockTransport(handle)).report("n1", "canceled")
    assert len(calls) == 1


def test_each_backend_is_a_navigator_and_kachaka_needs_no_ros():
    import subprocess
    import sys

    from tests.support.corpus import REPO

    code = (
        "import sys, inspect\n"
        "from mrpos.daemon.config import DaemonSettings\n"
        "from mrpos.daemon.navigator import BACKENDS, Navigator, make_navigator\n"
        "n = make_navigator(DaemonSettings(navigation='kachaka'), print)\n"
        "assert 'rclpy' not in sys.modules, 'kachaka mode imported rclpy'\n"
        "import mrpos.daemon.ros_navigators\n"
        "wanted = [m for m in dir(Navigator) if not m.startswith('_')]\n"
        "for name in BACKENDS:\n"
        "    cls = type(make_navigator(DaemonSettings(navigation=name), print))\n"
        "    missing = [m for m in wanted if not callable(getattr(cls, m, None))]\n"
        "    assert not missing, (name, missing)\n"
        "from typing import get_args\n"
        "assert set(get_args(DaemonSettings.model_fields['navigation'].annotation)) == set(BACKENDS)\n"
        "print('ok', sorted(BACKENDS))\n"
    )
    r = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and r.stdout.startswith("ok"), r.stdout + r.stderr


class MappingNavigator(RecordingNavigator):
    """A robot whose stack publishes a map and plans, as Nav2 does on /map and /plan."""

    def __init__(self):
        super().__init__()
        import numpy as np

        from mrpos.daemon.occupancy import Grid

        self.grid = Grid(0.05, 4, 3, (0.0, 0.0, 0.0), np.zeros((3, 4), np.int8))
        self.plan = None

    def robot_map(self):
        return self.grid

    def robot_plan(self):
        return self.plan


def map_info(digest: str, sent: dict) -> dict:
    """The server's RobotMapInfo for a map the daemon sent."""
    kept = ("frame_id", "resolution", "width", "height", "origin", "map_from_target", "footprint_radius_m")
    return {"digest": digest, **{k: sent[k] for k in kept}, "age_s": 0.0}


def test_the_map_is_sent_when_it_changes_or_the_backend_lost_it_and_each_plan_once(tmp_path):
    import numpy as np

    from mrpos.daemon.navigator import PlannedPath
    from mrpos.daemon.occupancy import Grid

    sent, held = [], {"digest": None}

    def handle(request: httpx.Request) -> httpx.Response:
        if request.method == "PUT":
            sent.append((request.url.path, json.loads(request.content)))
            if request.url.path.endswith("/map"):
                held["digest"] = f"d{len(sent)}"
                return httpx.Response(200, json=map_info(held["digest"], sent[-1][1]))
            return httpx.Response(204)
        if request.url.path == "/v1/robots":
            robot = {"robot_id": "robot-1", "pose": None, "age_s": None, "stale": True, "condition": None}
            robot |= {"navigation": None, "path": None, "unreachable": []}
            return httpx.Response(200, json=[robot | {"map": held["digest"] and map_info(held["digest"], sent[-1][1])}])
        return httpx.Response(404)

    nav = MappingNavigator()
    settings = DaemonSettings(cursor_file=tmp_path / "c.json", map_check_s=10.0, target_x=1.5)
    d = Daemon(settings, BackendClient("http://b", "t", transport=httpx.MockTransport(handle)), nav)
    d.report_map_and_plan(100.0)
    assert [p for p, _ in sent] == ["/v1/robots/robot-1/map"]
    body = sent[0][1]
    assert body["width"] == 4 and body["map_from_target"]["translation"] == {"x": 1.5, "y": 0.0, "z": 0.0}
    d.report_map_and_plan(100.5)
    d.report_map_and_plan(111.0)  # the check: the backend still holds it
    assert len(sent) == 1
    changed = np.zeros((3, 4), np.int8)
    changed[1, 1] = 100
    nav.grid = Grid(0.05, 4, 3, (0.0, 0.0, 0.0), changed)
    d.report_map_and_plan(112.0)
    assert len(sent) == 2
    held["digest"] = None  # the backend restarted and forgot it
    d.report_map_and_plan(115.0)
    assert len(sent) == 2  # not checked again before map_check_s
    d.report_map_and_plan(122.5)
    assert len(sent) == 3
    nav.plan = PlannedPath(1, "map", ((0.0, 0.0), (1.0, 1.0)))
    d.report_map_and_plan(123.0)
    d.report_map_and_plan(123.5)
    paths = [b for p, b in sent if p.endswith("/path")]
    assert paths == [{"frame_id": "map", "poses": [{"x": 0.0, "y": 0.0}, {"x": 1.0, "y": 1.0}]}]


def test_reports_leave_the_caller_at_once_and_are_sent_in_order(tmp_path):
    """A ROS callback that reports must not wait on HTTP (it would starve TF): the report is queued
    and one sender keeps the order, however slow the backend."""
    import threading

    from mrpos.daemon.reports import Reports

    sent, gate = [], threading.Event()

    def slow(nav_id, status, details):
        gate.wait(5)
        sent.append((nav_id, status, details))

    reports = Reports(slow)
    t0 = time.monotonic()
    reports("n1", "active", waypoint=2)
    reports("n1", "succeeded")
    assert time.monotonic() - t0 < 0.1 and sent == []
    assert not reports.flush(timeout_s=0.05)
    gate.set()
    assert reports.flush(timeout_s=5)
    assert sent == [("n1", "active", {"waypoint": 2}), ("n1", "succeeded", {})]
    reports.close(timeout_s=1)


def _reconciling(tmp_path, running, alive=True):
    reports = []

    def handle(request):
        if request.url.path == "/v1/navigations":
            assert set(request.url.params.get_list("status")) == {"requested", "accepted", "active"}
            open_ = [("A", "active", "r1"), ("B", "accepted", "r1"), ("C", "active", "r2")]
            open_ += [("D", "requested", None), ("E", "requested", "r1"), ("F", "requested", None)]
            return httpx.Response(200, json=[nav(status=s, robot_id=r, id_=i) for i, s, r in open_])
        reports.append((request.url.path.split("/")[3], json.loads(request.content)))
        return httpx.Response(200, json={})

    cursor = tmp_path / "c.json"
    cursor.write_text(json.dumps({"seq": 5, "handled": ["A", "B", "E", "F"], "running": running}))
    navigator = RecordingNavigator()
    d = Daemon(
        DaemonSettings(robot_id="r1", cursor_file=cursor),
        BackendClient("http://b", "t", httpx.MockTransport(handle)),
        navigator,
    )
    d._reconcile()
    assert d.reports.flush(timeout_s=5)
    return d, navigator, reports


def test_a_restart_follows_the_goal_the_robot_drives_and_ends_the_other_open_navigations(tmp_path):
    d, nav, reports = _reconciling(tmp_path, {"navigation_id": "A", "goal": {"goal_id": "g"}})
    assert nav.adopted == ("A", {"goal_id": "g"})
    # B was taken and E sent before the restart, F (no robot named) was this daemon's too; C is
    # another robot's, D was never taken by this daemon: left alone
    assert sorted(n for n, _ in reports) == ["B", "E", "F"]
    assert all(r["status"] == "failed" and "restarted" in r["error_msg"] for _, r in reports)
    assert d.cursor.running == {"navigation_id": "A", "goal": {"goal_id": "g"}}  # still driving


def test_a_goal_the_robot_no_longer_runs_is_reported_and_forgotten(tmp_path):
    d, nav, reports = _reconciling(tmp_path, {"navigation_id": "A", "goal": {"goal_id": "g", "alive": False}})
    assert sorted(n for n, _ in reports) == ["A", "B", "E", "F"] and d.cursor.running is None


def test_the_goal_the_robot_takes_is_kept_in_the_cursor_until_it_ends(tmp_path):
    d = Daemon(
        DaemonSettings(robot_id="r1", cursor_file=tmp_path / "c.json"),
        BackendClient("http://b", "t", httpx.MockTransport(lambda r: httpx.Response(200, json={}))),
        RecordingNavigator(),
    )
    d._report("n1", NavigationStatus.ACCEPTED)
    assert json.loads((tmp_path / "c.json").read_text())["running"] == {
        "navigation_id": "n1",
        "goal": {"goal_id": "goal-of-n1"},
    }
    d._report("n1", NavigationStatus.ACTIVE, distance_remaining_m=1.0)
    assert d.cursor.running is not None
    d._report("n1", NavigationStatus.REPLACED, replaced_by="n2")
    assert json.loads((tmp_path / "c.json").read_text())["running"] is None
    assert d.reports.flush(timeout_s=5)


def test_a_backend_gone_away_is_tried_less_and_less_often_and_at_full_rate_once_back(tmp_path):
    import threading

    d = Daemon(
        DaemonSettings(robot_id="r1", cursor_file=tmp_path / "c.json", reconnect_max_s=10.0),
        BackendClient("http://b", "t", httpx.MockTransport(lambda r: httpx.Response(200, json={}))),
        RecordingNavigator(),
    )
    tries, back = [], threading.Event()

    def report():
        tries.append(time.monotonic())
        if not back.is_set():
            raise httpx.ConnectError("backend gone")

    loop = threading.Thread(target=d._every, args=(20.0, report, "pose report"))
    loop.start()
    time.sleep(2.0)
    gone = len(tries)  # at 20 Hz that would be 40; doubling from 0.05 s: about 6
    back.set()
    time.sleep(3.0)  # the wait in progress (up to 1.6 s) ends, then 20 Hz again
    d._stop.set()
    loop.join(2)
    assert gone <= 8, gone
    recent = [t for t in tries if t > tries[-1] - 1.0]
    assert len(recent) >= 15, len(recent)


def test_contributing_names_every_navigator_method():
    """A new robot's author reads CONTRIBUTING for what to write: it must list the protocol as it is."""
    import re

    from mrpos.daemon.navigator import Navigator
    from tests.support.corpus import REPO

    text = (REPO / "CONTRIBUTING.md").read_text()
    section = text[text.index("## Add a navigation backend") :].split("\n## ", 1)[0]
    named = set(re.findall(r"`([a-z_]+)(?:\([A-Za-z]*\))?`", section))
    wanted = {m for m in dir(Navigator) if not m.startswith("_")}
    assert wanted <= named, wanted - named
