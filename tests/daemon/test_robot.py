"""The daemon and the simulated robot as separate rclpy processes, with a real backend."""

import json
import math
import time

import pytest

from mrpos.daemon.frames import Colocalization, Transform, ros_yaw, yaw_quat_ros
from tests.support.ros import make_world, posed, stop_world, wait_for_pose

# A co-localization that is not the identity, so that every conversion is exercised.
TARGET = {"x": 0.5, "y": -0.25, "yaw_deg": 30.0}
COLO = Colocalization(Transform((TARGET["x"], TARGET["y"], 0.0), yaw_quat_ros(math.radians(TARGET["yaw_deg"]))))
COLO_ARGS = ["--target-x", str(TARGET["x"]), "--target-y", str(TARGET["y"]), "--target-yaw-deg", str(TARGET["yaw_deg"])]


@pytest.fixture
def world(tmp_path, ros_env):
    w = make_world(tmp_path, daemon_args=COLO_ARGS)
    yield w
    stop_world(w)


def unity_yaw(q):
    return math.degrees(math.atan2(2 * (q["x"] * q["z"] + q["w"] * q["y"]), 1 - 2 * (q["x"] ** 2 + q["y"] ** 2)))


def add_beacon(c, x, z, yaw_deg):
    half = math.radians(yaw_deg) / 2
    rot = {"x": 0.0, "y": math.sin(half), "z": 0.0, "w": math.cos(half)}
    return c.post("/v1/beacons", json={"position": {"x": x, "y": 0.0, "z": z}, "rotation": rot}).json()


def test_go_drives_the_robot_to_the_beacon_and_reports_back(world):
    with world.client() as c:
        b = add_beacon(c, 0.8, 1.2, 60.0)
        nav = c.post(f"/v1/beacons/{b['id']}/go").json()
        done = world.wait_status(c, nav["id"], {"succeeded", "failed", "rejected"})
        assert done["status"] == "succeeded" and done["robot_id"] == "sim-1"
        types = [e["type"] for e in c.get("/v1/events", params={"stream_id": nav["id"]}).json()["events"]]
        assert types[:2] == ["NavigationRequested", "NavigationAccepted"] and types[-1] == "NavigationSucceeded"
        assert "NavigationProgressed" in types

        # The goal the robot got is the beacon converted to the map through the co-localization.
        [goal] = world.goals()
        (gx, gy, _), gq = COLO.target_to_map((0.8, 0.0, 1.2), tuple(b["rotation"][k] for k in "xyzw"))
        assert (goal["x"], goal["y"]) == pytest.approx((gx, gy), abs=1e-6)
        assert math.degrees(goal["yaw"]) == pytest.approx(math.degrees(ros_yaw(gq)), abs=1e-6)

        # Its final pose, read from TF and converted back, is the beacon's pose in the target frame.
        # Poses arrive at 5 Hz, so the first reports after arrival may still be from the way there.
        deadline = time.monotonic() + 10
        while True:
            [robot] = c.get("/v1/robots").json()
            p, q = robot["pose"]["position"], robot["pose"]["rotation"]
            off_m, off_deg = math.hypot(p["x"] - 0.8, p["z"] - 1.2), abs(math.remainder(unity_yaw(q) - 60.0, 360))
            if (off_m < 0.05 and off_deg < 3.0) or time.monotonic() > deadline:
                break
            time.sleep(0.2)
        assert off_m < 0.05 and off_deg < 3.0
        assert robot["navigation"]["id"] == nav["id"] and robot["age_s"] < 5.0


def test_cancel_stops_the_robot(world):
    with world.client() as c:
        b = add_beacon(c, 6.0, 6.0, 0.0)  # far: several seconds away
        nav = c.post(f"/v1/beacons/{b['id']}/go").json()
        world.wait_status(c, nav["id"], {"active"})
        assert c.post(f"/v1/navigations/{nav['id']}/cancel").status_code == 202
        assert world.wait_status(c, nav["id"], {"canceled", "succeeded", "failed"})["status"] == "canceled"


END = {"succeeded", "failed", "canceled", "replaced", "rejected"}


def replaced_by(c, old_id):
    [ev] = c.get("/v1/events", params={"stream_id": old_id, "type": "NavigationReplaced"}).json()["events"]
    return ev["payload"]["replaced_by"]


def test_a_new_go_preempts_the_running_goal_which_reads_replaced_not_failed(world):
    """Nav2 Jazzy preempts a goal on the same action by aborting it (the sim does as
    SimpleActionServer does): the daemon sends the new goal without a cancel and reports the old
    one replaced."""
    with world.client() as c:
        far, near = add_beacon(c, 6.0, 6.0, 0.0), add_beacon(c, 0.3, 0.3, 0.0)
        first = c.post(f"/v1/beacons/{far['id']}/go").json()
        world.wait_status(c, first["id"], {"active"})
        second = c.post(f"/v1/beacons/{near['id']}/go").json()
        assert world.wait_status(c, second["id"], END)["status"] == "succeeded"
        assert world.wait_status(c, first["id"], END)["status"] == "replaced"
        assert replaced_by(c, first["id"]) == second["id"]
        assert len(world.goals()) == 2


def test_a_go_during_a_route_waits_for_the_route_to_be_cancelled_then_drives(world):
    """bt_navigator refuses a NavigateToPose while NavigateThroughPoses runs (one tree for both):
    sent at once, the Go would be accepted and then aborted. The daemon cancels the route first."""
    with world.client() as c:
        far = [add_beacon(c, 6.0, 0.0, 0.0), add_beacon(c, 6.0, 6.0, 0.0)]
        route = c.post("/v1/routes", json={"beacon_ids": [b["id"] for b in far]}).json()
        world.wait_status(c, route["id"], {"active"})
        near = add_beacon(c, 0.3, 0.3, 0.0)
        go = c.post(f"/v1/beacons/{near['id']}/go").json()
        assert world.wait_status(c, go["id"], END)["status"] == "succeeded"
        assert world.wait_status(c, route["id"], END)["status"] == "replaced"
        assert replaced_by(c, route["id"]) == go["id"]
        # and back: a route during a Go
        far_go = c.post(f"/v1/beacons/{far[1]['id']}/go").json()
        world.wait_status(c, far_go["id"], {"active"})
        back = c.post("/v1/routes", json={"beacon_ids": [near["id"], far[0]["id"]]}).json()
        assert world.wait_status(c, back["id"], END, timeout=40)["status"] == "succeeded"
        assert world.wait_status(c, far_go["id"], END)["status"] == "replaced"


def test_a_route_drives_through_its_beacons_in_one_navigate_through_poses_goal(world):
    stops = [(0.8, 0.4, 0.0), (1.6, 1.2, 90.0), (0.4, 2.0, -30.0)]
    with world.client() as c:
        beacons = [add_beacon(c, x, z, yaw) for x, z, yaw in stops]
        nav = c.post("/v1/routes", json={"beacon_ids": [b["id"] for b in beacons]}).json()
        done = world.wait_status(c, nav["id"], {"succeeded", "failed", "rejected"})
        assert done["status"] == "succeeded" and done["robot_id"] == "sim-1", done

        # one goal, every stop in order, each converted through the co-localization
        [goal] = world.goals()
        assert len(goal["poses"]) == 3
        for sent, b in zip(goal["poses"], beacons, strict=True):
            p = b["position"]
            (gx, gy, _), gq = COLO.target_to_map((p["x"], 0.0, p["z"]), tuple(b["rotation"][k] for k in "xyzw"))
            assert (sent["x"], sent["y"]) == pytest.approx((gx, gy), abs=1e-6)
            assert sent["yaw"] == pytest.approx(ros_yaw(gq), abs=1e-6)

        # progress names the stop being driven to, from the first to the last
        events = c.get("/v1/events", params={"stream_id": nav["id"]}).json()["events"]
        seen = [e["payload"]["waypoint"] for e in events if e["type"] == "NavigationProgressed"]
        assert seen == sorted(seen) and seen[0] == 0 and seen[-1] == 2, seen

        deadline = time.monotonic() + 10
        while True:  # it ends on the last stop, facing its heading
            [robot] = c.get("/v1/robots").json()
            p, q = robot["pose"]["position"], robot["pose"]["rotation"]
            off_m, off_deg = math.hypot(p["x"] - 0.4, p["z"] - 2.0), abs(math.remainder(unity_yaw(q) + 30.0, 360))
            if (off_m < 0.05 and off_deg < 3.0) or time.monotonic() > deadline:
                break
            time.sleep(0.2)
        assert off_m < 0.05 and off_deg < 3.0

        # a cancel stops a route on the way
        far = [add_beacon(c, 6.0, 0.0, 0.0), add_beacon(c, 6.0, 6.0, 0.0)]
        route = c.post("/v1/routes", json={"beacon_ids": [b["id"] for b in far]}).json()
        world.wait_status(c, route["id"], {"active"})
        assert c.post(f"/v1/navigations/{route['id']}/cancel").status_code == 202
        assert world.wait_status(c, route["id"], {"canceled", "succeeded", "failed"})["status"] == "canceled"


def test_daemon_killed_and_restarted_sends_no_duplicate_goal_and_follows_the_drive_to_its_end(world):
    """kill -9 mid-drive: the robot drives on; the restarted daemon finds the goal by the id its
    cursor kept and reports how it ended, so the navigation is not left active for ever."""
    import signal

    with world.client() as c:
        b = add_beacon(c, 6.0, 6.0, 0.0)
        nav = c.post(f"/v1/beacons/{b['id']}/go").json()
        world.wait_status(c, nav["id"], {"active"})
        world.daemon.stop(signal.SIGKILL)
        world.start_daemon()
        deadline = time.monotonic() + 30
        while world.daemon.text().count("following the backend's events") < 2 and time.monotonic() < deadline:
            time.sleep(0.1)
        time.sleep(1.0)
        assert len(world.goals()) == 1  # nothing was sent twice
        resumed = world.daemon.text().split("following the backend's events after seq ")[2].split()[0]
        assert int(resumed) >= 2  # from the persisted cursor, past the Go, not from the start
        assert world.wait_status(c, nav["id"], END, timeout=30)["status"] == "succeeded"
        assert "following the goal the robot was driving before the restart" in world.daemon.text()
        other = add_beacon(c, 0.2, 0.2, 0.0)
        # a Go naming no robot goes to one heard from lately (else 409): under load the restarted
        # daemon's first pose report can come after the drive's end (seen once in CI)
        deadline = time.monotonic() + 15
        while not [r for r in posed(c) if r["age_s"] < 0.5] and time.monotonic() < deadline:
            time.sleep(0.1)
        answer = c.post(f"/v1/beacons/{other['id']}/go")
        assert answer.status_code == 202, answer.text
        assert world.wait_status(c, answer.json()["id"], {"succeeded", "failed"})["status"] == "succeeded"
        assert len(world.goals()) == 2


@pytest.mark.parametrize("sig", ["SIGTERM", "SIGINT"])
def test_a_daemon_stopped_mid_drive_cancels_the_drive_and_says_so(world, sig):
    import signal

    with world.client() as c:
        b = add_beacon(c, 6.0, 6.0, 0.0)
        nav = c.post(f"/v1/beacons/{b['id']}/go").json()
        world.wait_status(c, nav["id"], {"active"})
        world.daemon.stop(getattr(signal, sig))
        assert world.daemon.popen.returncode is not None
        assert c.get(f"/v1/navigations/{nav['id']}").json()["status"] == "canceled"
        # the robot stands: seen again through a daemon started anew, it does not move. (Compared
        # with the last pose before the stop it moved up to ~1.5 m: the pose reports' period and
        # the cancel's round trip at 2 m/s; still driving to (6, 6) it would be metres on.)
        world.start_daemon()
        deadline = time.monotonic() + 30
        while world.daemon.text().count("following the backend's events") < 2 and time.monotonic() < deadline:
            time.sleep(0.1)
        deadline = time.monotonic() + 15
        while not (fresh := [r for r in posed(c) if r["age_s"] < 0.5]) and time.monotonic() < deadline:
            time.sleep(0.1)  # until the daemon started again has found TF and reports
        [robot] = fresh
        first = robot["pose"]["position"]
        time.sleep(1.0)
        then = c.get("/v1/robots").json()[0]["pose"]["position"]
        moved = math.hypot(then["x"] - first["x"], then["z"] - first["z"])
        assert moved < 0.05, moved  # driving, it would have gone 2 m in that second
        assert c.get(f"/v1/navigations/{nav['id']}").json()["status"] == "canceled"  # and nobody revived it


def test_backend_restart_the_daemon_reconnects(world):
    from tests.support.server import start_server

    port = int(world.url.rsplit(":", 1)[1])
    world.server.process.terminate()
    world.server.process.wait(10)
    time.sleep(1.5)
    world.server = start_server(world.db, port=port, extra_env={"MRPOS_PRELOAD_MODELS": "false"})
    wait_for_pose(world)  # robot poses live in the server's memory: the daemon reports again
    with world.client() as c:
        b = add_beacon(c, 0.4, 0.4, 0.0)
        nav = c.post(f"/v1/beacons/{b['id']}/go").json()
        assert world.wait_status(c, nav["id"], {"succeeded", "failed"}, timeout=40)["status"] == "succeeded"
    assert "backend unreachable" in world.daemon.text()


def test_a_backend_on_a_database_made_anew_is_followed_from_its_own_start(world):
    """The backend comes back on a new database: another log, whose seqs start again at 1. The
    daemon's cursor is past them; following it would skip every event up to it (the Go below)."""
    from sqlalchemy import select

    from mrpos.backend.store import migrate
    from mrpos.backend.store.engine import make_engine
    from mrpos.backend.store.schema import tokens
    from tests.support.server import start_server

    with world.client() as c:
        for i in range(8):  # the old log runs ahead of where the new one will be
            add_beacon(c, 0.2 * i, 0.5, 0.0)
        old_head = c.get("/v1/state").json()["seq"]
    deadline = time.monotonic() + 15
    while json.loads((world.tmp / "cursor.json").read_text())["seq"] < old_head and time.monotonic() < deadline:
        time.sleep(0.1)
    port = int(world.url.rsplit(":", 1)[1])
    world.server.process.terminate()
    world.server.process.wait(10)
    fresh = world.tmp / "fresh.db"
    migrate.upgrade(fresh)
    with make_engine(world.db).connect() as old, make_engine(fresh).begin() as new:
        new.execute(tokens.insert(), [dict(r) for r in old.execute(select(tokens)).mappings()])  # same credentials
    world.server = start_server(fresh, port=port, extra_env={"MRPOS_PRELOAD_MODELS": "false"})
    wait_for_pose(world)
    with world.client() as c:
        b = add_beacon(c, 0.4, 0.4, 0.0)
        answer = c.post(f"/v1/beacons/{b['id']}/go")
        assert answer.status_code == 202, answer.text
        assert c.get("/v1/state").json()["seq"] < old_head  # the Go is behind the old cursor
        assert world.wait_status(c, answer.json()["id"], {"succeeded", "failed"}, timeout=40)["status"] == "succeeded"
    assert "holds another event log now" in world.daemon.text()


def test_aborting_robot_reports_navigation_failed_with_navs_error(tmp_path, ros_env):
    # Jazzy leaves error_msg empty and gives the tree's code (105: FollowPath's FAILED_TO_MAKE_PROGRESS)
    w = make_world(tmp_path, sim_args=["--abort-every", "1"])
    try:
        with w.client() as c:
            b = add_beacon(c, 5.0, 5.0, 0.0)
            nav = c.post(f"/v1/beacons/{b['id']}/go").json()
            failed = w.wait_status(c, nav["id"], {"failed", "succeeded"})
            assert (failed["status"], failed["error_code"]) == ("failed", 105)
            assert failed["error_msg"] == "the robot made no progress (blocked?) (Nav2 error 105)"
    finally:
        stop_world(w)


def test_feedback_handled_before_the_goal_response_is_reported_after_accepted(ros_env):
    """The action client's callbacks run in parallel, so the server's first feedback can be handled
    before its goal response: the navigation must still read accepted, then progressed."""
    import rclpy
    from nav2_msgs.action import NavigateToPose

    from mrpos.daemon.config import DaemonSettings
    from mrpos.daemon.ros_node import DaemonNode, _Running

    reports: list[tuple[str, str]] = []
    rclpy.init()
    node = DaemonNode(DaemonSettings(), lambda nav_id, status, **_: reports.append((nav_id, status)))
    try:
        goal = _Running("nav-1")
        message = NavigateToPose.Impl.FeedbackMessage()
        message.feedback.distance_remaining = 1.5
        node._on_feedback(goal, message)
        node._report_accepted(goal)  # the goal response, handled after the feedback
        assert reports == [("nav-1", "accepted"), ("nav-1", "active")]
    finally:
        node.destroy_node()
        rclpy.shutdown()


def test_a_robot_waiting_for_its_initial_pose_is_sent_nowhere_until_it_has_one(tmp_path, ros_env):
    """Before AMCL has an initial pose there is no map -> odom: no pose reaches the backend (the
    robot is listed as not localised, with its battery), a Go naming no robot is refused, and a goal
    sent anyway is aborted by Nav2 (the sim does the same)."""
    import rclpy
    from geometry_msgs.msg import PoseWithCovarianceStamped

    w = make_world(tmp_path, sim_args=["--needs-initial-pose", "true", "--battery-pct", "37"], localised=False)
    try:
        with w.client() as c:
            b = add_beacon(c, 0.6, 0.6, 0.0)
            deadline = time.monotonic() + 20
            # the lifecycle's answer comes with the report after the one that asked it, once
            # discovery has found the service
            while time.monotonic() < deadline:
                listed = c.get("/v1/robots").json()
                if listed and (listed[0]["condition"] or {}).get("navigation_ready"):
                    break
                time.sleep(0.2)
            [lost] = listed
            assert lost["pose"] is None and lost["stale"]
            assert lost["condition"]["localised"] is False and lost["condition"]["navigation_ready"] is True
            assert lost["condition"]["battery_pct"] == 37.0 and lost["condition"]["charging"] is False
            refused = c.post(f"/v1/beacons/{b['id']}/go")
            assert refused.status_code == 409 and "no robot has reported a pose" in refused.json()["detail"]
            named = c.post(f"/v1/beacons/{b['id']}/go", json={"robot_id": "sim-1"}).json()
            failed = w.wait_status(c, named["id"], END)
            assert failed["status"] == "failed" and failed["error_msg"] == "the navigation server aborted the goal"

            rclpy.init()
            node = rclpy.create_node("initial_pose_giver")
            pub = node.create_publisher(PoseWithCovarianceStamped, "initialpose", 1)
            deadline = time.monotonic() + 20
            msg = PoseWithCovarianceStamped()
            msg.header.frame_id = "map"
            msg.pose.pose.position.x, msg.pose.pose.orientation.w = 1.0, 1.0
            while c.get("/v1/robots").json()[0]["pose"] is None and time.monotonic() < deadline:
                pub.publish(msg)  # as RViz's "2D Pose Estimate" does
                time.sleep(0.2)
            node.destroy_node()
            rclpy.shutdown()
            [robot] = c.get("/v1/robots").json()
            assert robot["pose"]["position"]["z"] == pytest.approx(1.0, abs=0.01)  # map x is target z here
            nav = c.post(f"/v1/beacons/{b['id']}/go").json()
            assert w.wait_status(c, nav["id"], END)["status"] == "succeeded" and nav["robot_id"] == "sim-1"
    finally:
        stop_world(w)


def test_a_late_result_of_a_preempted_goal_does_not_release_a_goal_waiting_on_its_successor(ros_env):
    """Go A, Go B (preempts A), then a route R (waits for B's cancel): A's aborted result, arriving
    after that, must not send R while B still runs (bt_navigator would refuse R)."""
    import rclpy

    from mrpos.daemon.config import DaemonSettings
    from mrpos.daemon.navigator import Goal
    from mrpos.daemon.ros_node import DaemonNode, _Running

    rclpy.init()
    node = DaemonNode(DaemonSettings(), lambda *a, **k: None)
    sent = []
    node._send = lambda goal, running: sent.append(goal.navigation_id)  # the robot is not needed
    try:
        a, b = _Running("A"), _Running("B")
        node._current = b  # B took A's place
        route = Goal("R", "x", (0, 0, 0), (0, 0, 0, 1), waypoints=(((0, 0, 0), (0, 0, 0, 1)),) * 2)
        node._queued = (route, _Running("R", route=True))
        node._ended(a)  # A's late result
        assert sent == [] and node._queued is not None and node._current is b
        node._ended(b)  # B's result: now R goes
        assert sent == ["R"] and node._current.navigation_id == "R"
    finally:
        node.destroy_node()
        rclpy.shutdown()


def test_a_nav2_whose_lifecycle_is_not_active_is_shown_so_and_its_goals_are_rejected(tmp_path, ros_env):
    """bt_navigator's lifecycle state (get_state) is what says Nav2 would take a goal: inactive,
    the robot reads "Nav2 not active" and a Go ends rejected, as nav2_util's action server does."""
    w = make_world(tmp_path, sim_args=["--lifecycle-active", "false"])
    try:
        with w.client() as c:
            deadline = time.monotonic() + 20
            while (c.get("/v1/robots").json()[0].get("condition") or {}).get("navigation_ready") is not False:
                assert time.monotonic() < deadline, c.get("/v1/robots").json()
                time.sleep(0.2)
            assert c.get("/v1/robots").json()[0]["condition"]["localised"] is True
            b = add_beacon(c, 0.6, 0.6, 0.0)
            nav = c.post(f"/v1/beacons/{b['id']}/go").json()
            assert w.wait_status(c, nav["id"], END)["status"] == "rejected"
    finally:
        stop_world(w)


def test_a_cancel_that_comes_before_nav2_answers_the_goal_still_stops_the_robot(tmp_path, ros_env):
    """The goal is sent, Nav2 has not yet accepted it, and the cancel arrives: there is no goal
    handle to cancel with yet, so the daemon cancels once the answer comes. (It dropped the cancel,
    'not this robot's current goal', and the robot drove the whole way: a web e2e test's tap later
    met the robot parked on a beacon.)"""
    w = make_world(tmp_path, sim_args=["--accept-delay-s", "1.5"], daemon_args=COLO_ARGS)
    try:
        with w.client() as c:
            b = add_beacon(c, 6.0, 6.0, 0.0)  # far: several seconds away
            nav = c.post(f"/v1/beacons/{b['id']}/go").json()
            sent = f"navigation {nav['id']}: sending the robot"
            log = w.tmp / "daemon.log"
            deadline = time.monotonic() + 10
            while sent not in log.read_text() and time.monotonic() < deadline:
                time.sleep(0.02)
            assert sent in log.read_text(), "the daemon never sent the goal"
            # the sim answers the goal 1.5 s after it arrives: the cancel comes well before that
            assert c.get(f"/v1/navigations/{nav['id']}").json()["status"] == "requested"
            assert c.post(f"/v1/navigations/{nav['id']}/cancel").status_code == 202
            assert w.wait_status(c, nav["id"], {"canceled", "succeeded", "failed"})["status"] == "canceled"
    finally:
        stop_world(w)
