"""Two robots, two daemons, one backend, each robot under its own namespace with its own map <- target
transform (real rclpy processes): a Go for robot2 moves robot2 alone, and a Go that names no robot
is taken by exactly one — the nearest free robot."""

import math
import time

import pytest

from tests.support.ros import add_robot, make_world, namespaced, posed, stop_world, wait_for_daemon


@pytest.fixture
def fleet(tmp_path, ros_env):
    world = make_world(
        tmp_path,
        sim_args=["--ros-args", *namespaced("robot1")],
        daemon_args=["--ros-args", *namespaced("robot1"), "-p", "robot_id:=robot1"],
    )
    # robot2 starts at (0.5, 0.5) in its map, which has the image target 1 m along x, turned 90 degrees
    second = add_robot(world, "robot2", ["-x", "0.5", "-y", "0.5"], ["--target-x", "1.0", "--target-yaw-deg", "90"])
    try:
        wait_for_daemon(second)
        yield world, second
    finally:
        for p in (second.daemon, second.sim):
            p.stop()
        stop_world(world)


def _robots(c) -> dict[str, dict]:
    return {r["robot_id"]: r for r in posed(c)}


def _both_report(c) -> None:
    deadline = time.monotonic() + 20
    while not {"robot1", "robot2"} <= set(_robots(c)):
        assert time.monotonic() < deadline, f"both robots should report poses: {list(_robots(c))}"
        time.sleep(0.2)


def _beacon(c, x: float, z: float) -> dict:
    return c.post(
        "/v1/beacons", json={"position": {"x": x, "y": 0.0, "z": z}, "rotation": {"x": 0, "y": 0, "z": 0, "w": 1}}
    ).json()


def test_each_go_moves_one_robot_the_named_one_or_the_nearest_free(fleet):
    one, two = fleet
    with one.client() as c:
        _both_report(c)
        start1 = _robots(c)["robot1"]["pose"]["position"]

        target = _beacon(c, 0.6, 1.4)
        nav = c.post(f"/v1/beacons/{target['id']}/go", json={"robot_id": "robot2"}).json()
        done = one.wait_status(c, nav["id"], {"succeeded", "failed", "rejected"})
        assert done["status"] == "succeeded" and done["robot_id"] == "robot2"
        assert len(two.goals()) == 1 and one.goals() == []  # robot1 got nothing
        deadline = time.monotonic() + 10
        while True:  # robot2's pose, through its own map <- target, is the beacon's
            p = _robots(c)["robot2"]["pose"]["position"]
            off = math.hypot(p["x"] - 0.6, p["z"] - 1.4)
            if off < 0.05 or time.monotonic() > deadline:
                break
            time.sleep(0.2)
        assert off < 0.05
        p1 = _robots(c)["robot1"]["pose"]["position"]
        assert math.hypot(p1["x"] - start1["x"], p1["z"] - start1["z"]) < 0.01, "robot1 moved"

        # A Go naming no robot, on a beacon by robot1 (robot2 is 1.4 m away): robot1's, and only robot1's.
        near1 = _beacon(c, start1["x"] + 0.3, start1["z"] + 0.2)
        nav = c.post(f"/v1/beacons/{near1['id']}/go").json()
        assert nav["robot_id"] == "robot1"
        done = one.wait_status(c, nav["id"], {"succeeded", "failed", "rejected"})
        assert done["status"] == "succeeded" and done["robot_id"] == "robot1"
        time.sleep(1.0)  # a second taker would have sent its goal by now
        assert len(one.goals()) == 1 and len(two.goals()) == 1


def _standing(c, robot_id: str, within_s: float = 10.0) -> dict:
    """The robot's position once two reports 0.5 s apart agree (it stands). The pose read at the
    moment its cancel is reported can be a report older than the stop (the report period at 2 m/s:
    0.4 m seen once); a robot that drove on would never agree with itself."""
    deadline = time.monotonic() + within_s
    before = _robots(c)[robot_id]["pose"]["position"]
    while True:
        time.sleep(0.5)
        now = _robots(c)[robot_id]["pose"]["position"]
        if math.hypot(now["x"] - before["x"], now["z"] - before["z"]) < 0.02:
            return now
        assert time.monotonic() < deadline, f"{robot_id} does not stand: {before} then {now}"
        before = now


def test_a_preemption_or_a_cancel_stops_only_its_own_robot(fleet):
    one, two = fleet
    with one.client() as c:
        _both_report(c)
        # far enough (about 8 m at 2 m/s) that each is still driving while the others are handled
        nav1 = c.post(f"/v1/beacons/{_beacon(c, -6.0, 5.0)['id']}/go", json={"robot_id": "robot1"}).json()
        nav2 = c.post(f"/v1/beacons/{_beacon(c, 6.0, 5.0)['id']}/go", json={"robot_id": "robot2"}).json()
        for nav in (nav1, nav2):
            assert one.wait_status(c, nav["id"], {"active", "failed", "rejected"})["status"] == "active"

        # robot2's new goal takes the place of robot2's old one; robot1 drives on
        nav2b = c.post(f"/v1/beacons/{_beacon(c, 6.0, -5.0)['id']}/go", json={"robot_id": "robot2"}).json()
        assert one.wait_status(c, nav2["id"], {"canceled", "failed", "succeeded", "replaced"})["status"] == "replaced"
        assert one.wait_status(c, nav2b["id"], {"active", "failed", "rejected"})["status"] == "active"
        assert c.get(f"/v1/navigations/{nav1['id']}").json()["status"] == "active"

        # a cancel of robot2's goal stops robot2, where it is; robot1 still arrives
        assert c.post(f"/v1/navigations/{nav2b['id']}/cancel").status_code == 202
        assert one.wait_status(c, nav2b["id"], {"canceled", "failed", "succeeded"})["status"] == "canceled"
        assert c.get(f"/v1/navigations/{nav1['id']}").json()["status"] == "active"
        stopped = _standing(c, "robot2")
        done = one.wait_status(c, nav1["id"], {"succeeded", "failed", "canceled"})
        assert done["status"] == "succeeded" and done["robot_id"] == "robot1"
        still = _robots(c)["robot2"]["pose"]["position"]
        assert math.hypot(still["x"] - stopped["x"], still["z"] - stopped["z"]) < 0.1, "robot2 went on after cancel"
        assert len(one.goals()) == 1 and len(two.goals()) == 2
