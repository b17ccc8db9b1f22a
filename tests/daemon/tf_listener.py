"""A separate rclpy process: prints the newest /tf_static message it receives as JSON, then exits
(with ``markers`` first: the newest mrpos_beacons MarkerArray instead)."""

import json
import sys
import time

import rclpy
from tf2_msgs.msg import TFMessage

from mrpos.daemon.ros_common import TF_STATIC_QOS


def main(wait_s: float, min_frames: int) -> None:
    rclpy.init()
    node = rclpy.create_node("mrpos_test_tf_listener")
    latest = {}

    def got(msg):
        latest["frames"] = [
            {
                "parent": t.header.frame_id,
                "stamp": t.header.stamp.sec + t.header.stamp.nanosec * 1e-9,
                "child": t.child_frame_id,
                "t": [t.transform.translation.x, t.transform.translation.y, t.transform.translation.z],
                "q": [t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z, t.transform.rotation.w],
            }
            for t in msg.transforms
        ]

    node.create_subscription(TFMessage, "/tf_static", got, TF_STATIC_QOS)
    deadline = time.monotonic() + wait_s
    while time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
        if len(latest.get("frames", [])) == min_frames:
            break
    print(json.dumps(latest.get("frames", [])))
    node.destroy_node()
    rclpy.shutdown()


def markers(wait_s: float, count: int) -> None:
    from visualization_msgs.msg import MarkerArray

    rclpy.init()
    node = rclpy.create_node("mrpos_test_marker_listener")
    latest: list[dict] = []

    def got(msg):
        latest[:] = [
            {
                "action": m.action,
                "type": m.type,
                "frame": m.header.frame_id,
                "text": m.text,
                "t": [m.pose.position.x, m.pose.position.y, m.pose.position.z],
            }
            for m in msg.markers
        ]

    node.create_subscription(MarkerArray, "mrpos_beacons", got, TF_STATIC_QOS)
    deadline = time.monotonic() + wait_s
    while time.monotonic() < deadline and len(latest) != count:
        rclpy.spin_once(node, timeout_sec=0.1)
    print(json.dumps(latest))
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    if sys.argv[1] == "markers":
        markers(float(sys.argv[2]), int(sys.argv[3]))
    else:
        main(float(sys.argv[1]), int(sys.argv[2]))
