"""A separate rclpy process: waits for one PoseStamped on /goal_pose and prints it as JSON."""

import json
import sys
import time

import rclpy
from geometry_msgs.msg import PoseStamped


def main(wait_s: float) -> None:
    rclpy.init()
    node = rclpy.create_node("mrpos_test_goal_listener")
    got = []
    node.create_subscription(PoseStamped, "/goal_pose", got.append, 10)
    deadline = time.monotonic() + wait_s
    # /goal_pose is volatile: a goal published before discovery matched the daemon's publisher is
    # lost, so say "listening" only once it has (on a busy machine that takes seconds, not 1.5)
    while node.count_publishers("/goal_pose") == 0 and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
    print("listening", flush=True)
    while not got and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
    if got:
        m = got[0]
        p, o = m.pose.position, m.pose.orientation
        print(json.dumps({"frame": m.header.frame_id, "p": [p.x, p.y, p.z], "q": [o.x, o.y, o.z, o.w]}), flush=True)
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main(float(sys.argv[1]))
