"""The kachaka navigation interface against a Kachaka gRPC server on loopback (no ROS involved)."""

import math
import time

import pytest

from tests.daemon.kachaka_sim import SimKachaka, serve
from tests.daemon.test_robot import COLO, COLO_ARGS, add_beacon, unity_yaw
from tests.support.ros import World, wait_for_pose
from tests.support.server import start_server


def kachaka_world(tmp_path, sim: SimKachaka):
    from mrpos.backend.store import migrate
    from mrpos.backend.store.engine import make_engine
    from mrpos.backend.store.tokens import TokenRepository
    from tests.support.server import bearer

    grpc_server, port = serve(sim)
    db = tmp_path / "k.db"
    migrate.upgrade(db)
    repo = TokenRepository(make_engine(db))
    headset, daemon = repo.create("hololens", "headset"), repo.create("kachaka", "daemon")
    server = start_server(db, extra_env={"MRPOS_PRELOAD_MODELS": "false"})
    args = [
        "daemon",
        "--backend",
        server.url,
        "--token",
        daemon,
        "--robot-id",
        "kachaka-1",
        "--navigation",
        "kachaka",
        "--kachaka-target",
        f"127.0.0.1:{port}",
        "--cursor-file",
        str(tmp_path / "c.json"),
        *COLO_ARGS,
    ]
    w = World(server.url, bearer(headset), daemon, db, tmp_path, server, None, None, tmp_path / "none", args)
    w.start_daemon()
    deadline = time.monotonic() + 30
    while "following the backend's events" not in w.daemon.text():
        assert time.monotonic() < deadline and w.daemon.popen.poll() is None, w.daemon.text()
        time.sleep(0.1)
    wait_for_pose(w)
    return w, grpc_server


@pytest.fixture
def kachaka(tmp_path):
    sim = SimKachaka()
    w, grpc_server = kachaka_world(tmp_path, sim)
    yield w, sim
    w.daemon.stop()
    w.server.process.terminate()
    w.server.process.wait(10)
    grpc_server.stop(0)


def test_go_becomes_move_to_pose_and_the_robot_pose_comes_back(kachaka):
    w, sim = kachaka
    with w.client() as c:
        b = add_beacon(c, 1.0, 2.0, -45.0)
        nav = c.post(f"/v1/beacons/{b['id']}/go").json()
        assert w.wait_status(c, nav["id"], {"succeeded", "failed"})["status"] == "succeeded"
        [cmd] = sim.commands
        (x, y, _), q = COLO.target_to_map((1.0, 0.0, 2.0), tuple(b["rotation"][k] for k in "xyzw"))
        goal = cmd.move_to_pose_command
        assert (goal.x, goal.y) == pytest.approx((x, y)) and goal.yaw == pytest.approx(
            math.atan2(2 * q[3] * q[2], 1 - 2 * q[2] ** 2)
        )
        types = [e["type"] for e in c.get("/v1/events", params={"stream_id": nav["id"]}).json()["events"]]
        assert types[:2] == ["NavigationRequested", "NavigationAccepted"] and types[-1] == "NavigationSucceeded"
        deadline = time.monotonic() + 5
        while True:
            robots = c.get("/v1/robots").json()
            p = robots[0]["pose"]["position"] if robots else {"x": 9, "z": 9}
            # the whole pose: a report can catch the robot at its spot while still turning to its heading
            there = math.hypot(p["x"] - 1.0, p["z"] - 2.0) < 0.05
            turned = robots and abs(math.remainder(unity_yaw(robots[0]["pose"]["rotation"]) + 45.0, 360)) < 3.0
            if (there and turned) or time.monotonic() > deadline:
                break
            time.sleep(0.2)
        assert math.hypot(p["x"] - 1.0, p["z"] - 2.0) < 0.05
        assert abs(math.remainder(unity_yaw(robots[0]["pose"]["rotation"]) + 45.0, 360)) < 3.0


def test_cancel_and_preemption_on_kachaka(kachaka):
    w, sim = kachaka
    sim.speed = 0.5
    with w.client() as c:
        far = add_beacon(c, 5.0, 5.0, 0.0)
        nav = c.post(f"/v1/beacons/{far['id']}/go").json()
        w.wait_status(c, nav["id"], {"active"})
        c.post(f"/v1/navigations/{nav['id']}/cancel")
        assert w.wait_status(c, nav["id"], {"canceled", "failed", "succeeded"})["status"] == "canceled"
        first = c.post(f"/v1/beacons/{far['id']}/go").json()
        w.wait_status(c, first["id"], {"active"})
        sim.speed = 5.0
        near = add_beacon(c, 0.5, 0.5, 0.0)
        second = c.post(f"/v1/beacons/{near['id']}/go").json()
        assert w.wait_status(c, second["id"], {"succeeded", "failed"})["status"] == "succeeded"
        assert w.wait_status(c, first["id"], {"canceled", "failed", "succeeded"})["status"] == "canceled"


def test_failed_command_reports_the_kachaka_error(tmp_path):
    sim = SimKachaka(fail_code=14606)
    w, grpc_server = kachaka_world(tmp_path, sim)
    try:
        with w.client() as c:
            b = add_beacon(c, 3.0, 3.0, 0.0)
            nav = c.post(f"/v1/beacons/{b['id']}/go").json()
            failed = w.wait_status(c, nav["id"], {"failed", "succeeded"})
            assert failed["status"] == "failed" and failed["error_code"] == 14606
    finally:
        w.daemon.stop()
        w.server.process.terminate()
        w.server.process.wait(10)
        grpc_server.stop(0)


def test_a_route_is_one_move_to_pose_after_another_and_cancel_stops_it(kachaka):
    w, sim = kachaka
    sim.speed = 0.6  # about a Kachaka's top speed: 0.12 m between the daemon's looks at it
    with w.client() as c:
        stops = [add_beacon(c, 1.0, 0.5, 0.0), add_beacon(c, 1.5, 1.5, 90.0), add_beacon(c, 0.5, 2.0, -90.0)]
        nav = c.post("/v1/routes", json={"beacon_ids": [b["id"] for b in stops]}).json()
        done = w.wait_status(c, nav["id"], {"succeeded", "failed", "canceled"})
        assert done["status"] == "succeeded", done
        assert len(sim.commands) == 3
        for cmd, b in zip(sim.commands, stops, strict=True):
            (x, y, _), _q = COLO.target_to_map(
                (b["position"]["x"], 0.0, b["position"]["z"]), tuple(b["rotation"][k] for k in "xyzw")
            )
            assert (cmd.move_to_pose_command.x, cmd.move_to_pose_command.y) == pytest.approx((x, y))
        events = c.get("/v1/events", params={"stream_id": nav["id"]}).json()["events"]
        seen = [e["payload"].get("waypoint") for e in events if e["type"] == "NavigationProgressed"]
        assert seen and seen == sorted(seen) and set(seen) <= {0, 1, 2}, seen
        # through the stops without halting: each stop's command was replaced by the next one's
        # within kachaka_pass_m of it (cancel_all), not driven to its end and its heading
        outcomes = list(sim.outcomes.values())[-3:]
        assert [o.success for o in outcomes] == [False, False, True], outcomes

        sim.speed = 0.3  # slow enough to be caught on the way
        far = [add_beacon(c, 3.0, 0.0, 0.0), add_beacon(c, 3.0, 3.0, 0.0)]
        nav = c.post("/v1/routes", json={"beacon_ids": [b["id"] for b in far]}).json()
        w.wait_status(c, nav["id"], {"active"})
        before = len(sim.commands)
        c.post(f"/v1/navigations/{nav['id']}/cancel")
        assert w.wait_status(c, nav["id"], {"canceled", "failed", "succeeded"})["status"] == "canceled"
        time.sleep(0.6)
        assert len(sim.commands) == before, "a canceled route must not go on to its next stop"


def test_results_are_known_by_command_id_and_the_robots_condition_comes_back(kachaka):
    """A second Go to the spot the robot stands on reads its own command's result, not the first's
    (kachaka-api's own wait matches by id); a command someone else starts ends ours as canceled;
    the battery and the dock as the Kachaka reports them reach GET /v1/robots."""
    from kachaka_api import KachakaApiClient

    w, sim = kachaka
    with w.client() as c:
        deadline = time.monotonic() + 10
        while not (c.get("/v1/robots").json()[0].get("condition")) and time.monotonic() < deadline:
            time.sleep(0.2)
        condition = c.get("/v1/robots").json()[0]["condition"]
        assert (condition["battery_pct"], condition["charging"], condition["docked"]) == (64.0, False, False)
        assert condition["localised"] is True and condition["navigation_ready"] is True
        b = add_beacon(c, 0.8, 0.8, 0.0)
        for _ in range(2):
            nav = c.post(f"/v1/beacons/{b['id']}/go").json()
            assert w.wait_status(c, nav["id"], {"succeeded", "failed", "canceled"})["status"] == "succeeded"
        assert len(sim.outcomes) == 2 and all(o.success for o in sim.outcomes.values())

        sim.speed = 0.3
        far = add_beacon(c, 3.0, 3.0, 0.0)
        nav = c.post(f"/v1/beacons/{far['id']}/go").json()
        w.wait_status(c, nav["id"], {"active"})
        other = KachakaApiClient(w.daemon_args[w.daemon_args.index("--kachaka-target") + 1])
        other.move_to_pose(0.0, 0.0, 0.0, wait_for_completion=False)  # the Kachaka app, say
        assert w.wait_status(c, nav["id"], {"canceled", "failed", "succeeded"})["status"] == "canceled"


def test_a_kachaka_lost_mid_drive_ends_the_navigation_failed_with_the_reason(tmp_path):
    """A gRPC error used to end the follower thread silently, the navigation active for ever."""
    sim = SimKachaka(speed=0.2)  # 4 m at 0.2 m/s: still driving when the robot drops out
    w, grpc_server = kachaka_world(tmp_path, sim)
    try:
        with w.client() as c:
            b = add_beacon(c, 3.0, 3.0, 0.0)
            nav = c.post(f"/v1/beacons/{b['id']}/go").json()
            w.wait_status(c, nav["id"], {"active"})
            grpc_server.stop(0)
            failed = w.wait_status(c, nav["id"], {"failed", "succeeded", "canceled"}, timeout=30)
            assert failed["status"] == "failed" and failed["error_msg"].startswith("lost contact with the Kachaka")
    finally:
        w.daemon.stop()
        w.server.process.terminate()
        w.server.process.wait(10)
        grpc_server.stop(0)
