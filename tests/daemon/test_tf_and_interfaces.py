"""Beacon frames on /tf_static as a separate rclpy listener sees them; interface type hashes."""

import json
import math
import subprocess
import sys
import time
from pathlib import Path

import pytest
from builtin_interfaces.msg import Time

from mrpos.daemon.ros_node import beacon_frame
from tests.daemon.test_robot import COLO, COLO_ARGS, add_beacon
from tests.support.corpus import REPO
from tests.support.ros import make_world, stop_world


def listen(frames: int, wait_s: float = 15.0, what: tuple[str, ...] = ()) -> list[dict]:
    out = subprocess.run(
        [sys.executable, "-m", "tests.daemon.tf_listener", *what, str(wait_s), str(frames)],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=wait_s + 30,
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_every_live_beacon_is_a_frame_under_the_target_on_tf_static(tmp_path, ros_env):
    w = make_world(tmp_path, daemon_args=COLO_ARGS)
    try:
        with w.client() as c:
            a, b, gone = add_beacon(c, 1.0, 2.0, 45.0), add_beacon(c, -1.0, 0.5, -90.0), add_beacon(c, 3, 3, 0)
            c.delete(f"/v1/beacons/{gone['id']}")
            c.patch(f"/v1/beacons/{b['id']}", json={"position": {"x": -1.5, "y": 0.0, "z": 0.5}})
            time.sleep(1.0)
        frames = {
            f["child"]: f for f in listen(3)
        }  # the target and two live beacons: latched, so late joiners see them
        assert set(frames) == {"mrpos_target", beacon_frame(a["id"]), beacon_frame(b["id"])}
        target = frames["mrpos_target"]
        assert target["parent"] == "map"
        assert target["t"] == pytest.approx(list(COLO.map_from_target.translation))
        fa = frames[beacon_frame(a["id"])]
        assert fa["parent"] == "mrpos_target"
        assert fa["t"] == pytest.approx([2.0, -1.0, 0.0])  # Unity (1, 0, 2) in ROS axes
        yaw = math.degrees(math.atan2(2 * (fa["q"][3] * fa["q"][2]), 1 - 2 * fa["q"][2] ** 2))
        assert yaw == pytest.approx(-45.0, abs=1e-6)  # ROS yaw = -Unity yaw
        assert frames[beacon_frame(b["id"])]["t"] == pytest.approx([0.5, 1.5, 0.0])
        # tf2 keeps a static frame once heard (the deleted one stays in a buffer that heard it);
        # the markers for RViz are the live set exactly: DELETEALL, then an arrow and a name per beacon
        from visualization_msgs.msg import Marker

        shown = listen(5, what=("markers",))
        assert shown[0]["action"] == Marker.DELETEALL
        arrows = {m["t"][0]: m for m in shown[1:] if m["type"] == Marker.ARROW}
        names = sorted(m["text"] for m in shown[1:] if m["type"] == Marker.TEXT_VIEW_FACING)
        assert names == sorted([beacon_frame(a["id"]), beacon_frame(b["id"])])
        assert sorted(arrows) == pytest.approx([0.5, 2.0]) and all(m["frame"] == "mrpos_target" for m in shown)
    finally:
        stop_world(w)


def test_use_sim_time_stamps_the_daemons_frames_with_the_simulators_clock(tmp_path, ros_env):
    """``-p use_sim_time:=true``, as under Gazebo or a bag: the daemon's clock is /clock's."""
    import threading

    import rclpy
    from rosgraph_msgs.msg import Clock

    w = make_world(tmp_path, daemon_args=[*COLO_ARGS, "--ros-args", "-p", "use_sim_time:=true"])
    rclpy.init()
    node = rclpy.create_node("mrpos_test_clock")
    clock = node.create_publisher(Clock, "/clock", 10)
    stop = threading.Event()

    def tick() -> None:  # simulated time 4242.5 s on, 10 Hz
        t = 4242.5
        while not stop.is_set():
            clock.publish(Clock(clock=Time(sec=int(t), nanosec=round((t % 1) * 1e9))))
            t += 0.1
            stop.wait(0.1)

    try:
        with w.client() as c:
            add_beacon(c, 1.0, 2.0, 0.0)
        assert [f["stamp"] for f in listen(2)] == [0.0, 0.0]  # no /clock yet: simulated time 0
        threading.Thread(target=tick, daemon=True).start()
        # How soon the daemon hears /clock is discovery's affair (seconds under load); once it
        # does, it sends its frames again stamped with the simulator's time, not 0 or the wall's.
        deadline = time.monotonic() + 30.0
        while True:
            frames = listen(2)
            assert len(frames) == 2
            stamps = [f["stamp"] for f in frames]
            if all(s > 0.0 for s in stamps) or time.monotonic() > deadline:
                break
            time.sleep(0.5)
        assert all(4242.0 < s < 4300.0 for s in stamps), stamps
    finally:
        stop.set()
        node.destroy_node()
        rclpy.shutdown()
        stop_world(w)


# Built from the upstream Jazzy definitions, the interfaces must hash as on a real Jazzy system.
EXPECTED = {
    ("tf2_msgs", "msg/TFMessage"): {
        "tf2_msgs/msg/TFMessage": "RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087",
    },
    ("nav2_msgs", "action/NavigateToPose"): {
        "nav2_msgs/action/NavigateToPose_Goal": "RIHS01_22a9dffbd6733011220460bd52edbc7843c8fc86282d40bc7ad3ca176a9dec10",
        "nav2_msgs/action/NavigateToPose_SendGoal_Request": "RIHS01_e9381f2acfe9fa8c4838a277d0cde28a93c483564827b9f13496b9c2092e4f09",
        "nav2_msgs/action/NavigateToPose_Result": "RIHS01_ddbff7fc6d1e51d774d5defdb8398a57cb23fa8709355002d676408bb4860b85",
        "nav2_msgs/action/NavigateToPose_Feedback": "RIHS01_9ebc544c7d41bd8c6060b191bf9f5e4ddca6c2f61ee9e04fcb62ed5d67218a33",
    },
}


@pytest.mark.parametrize("pkg, name", list(EXPECTED))
def test_interface_type_hashes_equal_upstream_jazzy(pkg, name):
    found = json.loads((Path(sys.prefix) / "share" / pkg / f"{name}.json").read_text())
    hashes = {h["type_name"]: h["hash_string"] for h in found["type_hashes"]}
    for type_name, expected in EXPECTED[pkg, name].items():
        assert hashes[type_name] == expected


def test_interfaces_import_and_build_messages():
    from nav2_msgs.action import NavigateToPose
    from tf2_msgs.msg import TFMessage

    goal = NavigateToPose.Goal()
    goal.pose.header.frame_id = "map"
    assert NavigateToPose.Result.NONE == 0 and TFMessage().transforms == []
    # Jazzy's result has no other constant (9000-9003 came later): code that names one fails there
    assert not hasattr(NavigateToPose.Result, "UNKNOWN") and not hasattr(NavigateToPose.Result, "TIMEOUT")


# The .action files are upstream's text: sha256 of ros-navigation/navigation2's files at the jazzy
# branch's commit f4108e5b1c2bce804a1aa0c7be6673a8eb4a1501 (nav2_msgs 1.3.13), taken with
# `git show jazzy:nav2_msgs/action/NAME.action | sha256sum`.
UPSTREAM_JAZZY_SHA256 = {
    "NavigateToPose": "656fdf8f14c825b0fe6419d8a647793ea78564442c9ca2a026238bbf7f7e8f91",
    "NavigateThroughPoses": "a39ff53f44082609a8a7864131a9a16086e3af6dd080b6f769a09d8b529adf01",
}


@pytest.mark.parametrize("name", list(UPSTREAM_JAZZY_SHA256))
def test_action_definitions_are_jazzys_text_byte_for_byte(name):
    import hashlib

    path = (
        Path(__file__).resolve().parents[2] / "ops" / "ros" / "interfaces" / "nav2_msgs" / "action" / f"{name}.action"
    )
    assert hashlib.sha256(path.read_bytes()).hexdigest() == UPSTREAM_JAZZY_SHA256[name]


def test_navigate_through_poses_has_jazzys_fields():
    """Jazzy's fields (Kilted turned ``poses`` into nav_msgs/Goals); no published hash was at hand to
    compare, and a type hash covers exactly these fields."""
    from nav2_msgs.action import NavigateThroughPoses as N

    assert N.Goal.get_fields_and_field_types() == {
        "poses": "sequence<geometry_msgs/PoseStamped>",
        "behavior_tree": "string",
    }
    assert N.Result.get_fields_and_field_types() == {"error_code": "uint16", "error_msg": "string"}
    assert N.Feedback.get_fields_and_field_types() == {
        "current_pose": "geometry_msgs/PoseStamped",
        "navigation_time": "builtin_interfaces/Duration",
        "estimated_time_remaining": "builtin_interfaces/Duration",
        "number_of_recoveries": "int16",
        "distance_remaining": "float",
        "number_of_poses_remaining": "int16",
    }


def test_goal_pose_mode_publishes_the_converted_pose_and_reports_sent(tmp_path, ros_env):
    from mrpos.daemon.frames import ros_yaw

    w = make_world(tmp_path, daemon_args=[*COLO_ARGS, "--navigation", "goal_pose"])
    listener = subprocess.Popen(
        [sys.executable, "-m", "tests.daemon.goal_listener", "20"], cwd=REPO, stdout=subprocess.PIPE, text=True
    )
    try:
        assert listener.stdout.readline().strip() == "listening"  # it sees the daemon's publisher
        time.sleep(0.5)  # and the publisher sees it
        with w.client() as c:
            b = add_beacon(c, 1.0, 0.5, 90.0)
            nav = c.post(f"/v1/beacons/{b['id']}/go").json()
            sent = w.wait_status(c, nav["id"], {"sent", "failed", "rejected"})
            assert sent["status"] == "sent" and sent["robot_id"] == "sim-1"
            # one message on a topic cannot carry a route: refused, with the reason
            other = add_beacon(c, 2.0, 0.5, 0.0)
            route = c.post("/v1/routes", json={"beacon_ids": [b["id"], other["id"]]}).json()
            refused = w.wait_status(c, route["id"], {"sent", "failed", "rejected"})
            assert refused["status"] == "rejected" and "route" in refused["error_msg"]
        got = json.loads(listener.stdout.readline())
        (x, y, _), q = COLO.target_to_map((1.0, 0.0, 0.5), tuple(b["rotation"][k] for k in "xyzw"))
        assert got["frame"] == "map" and got["p"][:2] == pytest.approx([x, y])
        assert ros_yaw(tuple(got["q"])) == pytest.approx(ros_yaw(q))
        assert w.goals() == []  # the action server was not used
    finally:
        listener.kill()
        stop_world(w)


def test_latched_static_frames_of_several_broadcasters_all_reach_the_daemon(ros_env):
    """tf2_ros's static listener keeps 100 messages: every broadcaster's latched message arrives
    at once when the daemon joins (robot_state_publisher's, a driver's), and depth 1 kept one."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from tf2_msgs.msg import TFMessage

    from mrpos.daemon.config import DaemonSettings
    from mrpos.daemon.ros_common import TF_STATIC_QOS, transform_stamped
    from mrpos.daemon.ros_node import DaemonNode

    rclpy.init()
    try:
        broadcasters = [rclpy.create_node(f"static_{k}") for k in range(3)]
        chain = [("map", "odom"), ("odom", "base_footprint"), ("base_footprint", "base_link")]
        for node, (parent, child) in zip(broadcasters, chain, strict=True):
            pub = node.create_publisher(TFMessage, "/tf_static", TF_STATIC_QOS)
            stamp = node.get_clock().now().to_msg()
            pub.publish(TFMessage(transforms=[transform_stamped(stamp, parent, child, (1, 0, 0), (0, 0, 0, 1))]))
        daemon = DaemonNode(DaemonSettings(), lambda *a, **k: None)
        executor = SingleThreadedExecutor()
        for node in (*broadcasters, daemon):
            executor.add_node(node)
        deadline = time.monotonic() + 10
        while daemon.tf.lookup("map", "base_link") is None and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)
        found = daemon.tf.lookup("map", "base_link")
        assert found is not None and found.transform.translation[0] == pytest.approx(3.0)
        for node in (*broadcasters, daemon):
            node.destroy_node()
    finally:
        rclpy.shutdown()
