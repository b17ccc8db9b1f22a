"""Daemon benchmark: Go -> goal at the robot's action server, and beacon move -> /tf_static.

Runs the backend, the simulated robot and the daemon as separate processes in a loopback-only
network namespace (root), like the tests. Prints medians and p90s over --runs goals and moves.

Run: .venv/bin/python bench/daemon.py [--runs 50]
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# This file's own folder comes first on sys.path and its name would hide the daemon package.
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != ROOT / "bench"]
sys.path.insert(0, str(ROOT))

from bench._machine import machine, peak_rss_mb, table  # noqa: E402
from tests.support.ros import enter_loopback_only_netns, make_world, ros_environment, stop_world  # noqa: E402


def percentile(xs: list[float], p: int) -> float:
    return statistics.quantiles(xs, n=100, method="inclusive")[p - 1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=50)
    args = ap.parse_args()
    import os

    enter_loopback_only_netns()  # DDS discovery stays on this machine (root)
    os.environ.update(ros_environment())
    tmp = Path(tempfile.mkdtemp())
    world = make_world(tmp, sim_args=["--linear-speed", "50", "--angular-speed", "100"])
    go_latency, tf_latency = [], []
    try:
        import rclpy
        from tf2_msgs.msg import TFMessage

        from mrpos.daemon.ros_common import TF_STATIC_QOS

        rclpy.init()
        node = rclpy.create_node("mrpos_bench_tf")
        seen: dict[str, float] = {}
        lock = threading.Lock()

        def on_static(msg):
            now = time.time()
            with lock:
                for t in msg.transforms:
                    key = f"{t.child_frame_id}:{t.transform.translation.x:.3f}"
                    seen.setdefault(key, now)

        node.create_subscription(TFMessage, "/tf_static", on_static, TF_STATIC_QOS)
        threading.Thread(target=rclpy.spin, args=(node,), daemon=True).start()

        from mrpos.daemon.ros_node import beacon_frame

        with world.client() as c:
            b = c.post(
                "/v1/beacons",
                json={"position": {"x": 0.1, "y": 0, "z": 0.1}, "rotation": {"x": 0, "y": 0, "z": 0, "w": 1}},
            ).json()
            time.sleep(2.0)
            for i in range(args.runs):
                before = len(world.goals())
                r = c.post(f"/v1/beacons/{b['id']}/go")
                returned = time.time()
                nav = r.json()
                deadline = time.monotonic() + 10
                while len(world.goals()) == before and time.monotonic() < deadline:
                    time.sleep(0.001)
                go_latency.append(world.goals()[-1]["t"] - returned)
                world.wait_status(c, nav["id"], {"succeeded", "failed", "canceled"})

                z = round(0.2 + 0.01 * (i + 1), 3)  # ROS x of the beacon frame = Unity z
                c.patch(f"/v1/beacons/{b['id']}", json={"position": {"x": 0.1, "y": 0, "z": z}})
                moved = time.time()
                key = f"{beacon_frame(b['id'])}:{z:.3f}"
                deadline = time.monotonic() + 10
                while time.monotonic() < deadline:
                    with lock:
                        if key in seen:
                            tf_latency.append(seen[key] - moved)
                            break
                    time.sleep(0.001)
        node.destroy_node()
        rclpy.shutdown()
        daemon_rss = peak_rss_mb(world.daemon.popen.pid)
    finally:
        stop_world(world)

    ms = lambda xs, p=None: f"{(statistics.median(xs) if p is None else percentile(xs, p)) * 1000:.1f} ms"  # noqa: E731
    rows = [
        ("measure", "median", "p90", "target"),
        (
            f"POST go returned -> goal at the sim's action server ({len(go_latency)})",
            ms(go_latency),
            ms(go_latency, 90),
            "<= 50 ms",
        ),
        (
            f"PATCH beacon returned -> new frame on /tf_static ({len(tf_latency)})",
            ms(tf_latency),
            ms(tf_latency, 90),
            "<= 50 ms",
        ),
        ("peak RSS, daemon process", f"{daemon_rss:.0f} MiB", "", "< 250 MiB"),
    ]
    print(
        table(rows, f"daemon benchmark — {machine()}\n(backend, sim robot, daemon and this client share these cores)")
    )
    if math.isnan(daemon_rss):
        print("(daemon RSS unavailable)")


if __name__ == "__main__":
    main()
