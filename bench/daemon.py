"""Daemon benchmark: Go -> goal at the robot's action server, and beacon move -> /tf_static; and
a fleet: Go naming a robot -> goal at that robot, with 2 and 8 robots (--fleet); and replacing and
reconciling (--replacement N): a Go replacing a running Go (Nav2 preempts), a Go replacing a
running route (cancelled first), the daemon stopped mid-drive -> the navigation final, and the
daemon killed mid-drive and started again -> following the robot's goal again.

Runs the backend, the simulated robots and their daemons as separate processes in a loopback-only
network namespace (root), like the tests. Prints medians and p90s (fleet: p50 and p99) over --runs
goals and moves.

Run: .venv/bin/python bench/daemon.py [--runs 50] [--fleet 2,8 --fleet-runs 100] [--replacement 10]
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
from tests.support.ros import (  # noqa: E402
    add_robot,
    enter_loopback_only_netns,
    make_world,
    namespaced,
    ros_environment,
    stop_world,
    wait_for_daemon,
)


def percentile(xs: list[float], p: int) -> float:
    return statistics.quantiles(xs, n=100, method="inclusive")[p - 1]


FAST = ["--linear-speed", "50", "--angular-speed", "100"]  # goals end at once: the wire is measured, not driving


def fleet(size: int, runs: int) -> tuple[list[float], int, float]:
    """``size`` robots under /robot1.., one daemon each; Go for robot i % size, timed from the POST's
    answer to the goal in that robot's log. Returns the latencies, goals that reached any other
    robot, and the daemons' largest peak RSS (MiB)."""
    tmp = Path(tempfile.mkdtemp())
    ros = ["--ros-args", *namespaced("robot1")]
    first = make_world(tmp, sim_args=[*FAST, *ros], daemon_args=[*ros, "-p", "robot_id:=robot1"])
    robots = [first] + [add_robot(first, f"robot{k}", FAST) for k in range(2, size + 1)]
    latency: list[float] = []
    wrong = 0
    try:
        for r in robots[1:]:
            wait_for_daemon(r, timeout=120)
        with first.client() as c:
            deadline = time.monotonic() + 120
            while len(c.get("/v1/robots").json()) < size:  # every daemon reports its robot's pose
                assert time.monotonic() < deadline, "not every robot reported a pose"
                time.sleep(0.2)
            spots = [
                c.post(
                    "/v1/beacons",
                    json={"position": {"x": x, "y": 0, "z": 0.2}, "rotation": {"x": 0, "y": 0, "z": 0, "w": 1}},
                ).json()
                for x in (0.1, -0.1)
            ]
            for i in range(runs):
                k = i % size
                counts = [len(r.goals()) for r in robots]
                r = c.post(f"/v1/beacons/{spots[i // size % 2]['id']}/go", json={"robot_id": f"robot{k + 1}"})
                returned = time.time()
                nav = r.json()
                deadline = time.monotonic() + 10
                while len(robots[k].goals()) == counts[k] and time.monotonic() < deadline:
                    time.sleep(0.001)
                latency.append(robots[k].goals()[-1]["t"] - returned)
                robots[k].wait_status(c, nav["id"], {"succeeded", "failed", "canceled"})
                wrong += sum(len(r.goals()) - n for j, (r, n) in enumerate(zip(robots, counts, strict=True)) if j != k)
        rss = max(peak_rss_mb(r.daemon.popen.pid) for r in robots)
    finally:
        for r in robots[1:]:
            for proc in (r.daemon, r.sim):
                proc.stop()
        stop_world(first)
    return latency, wrong, rss


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=50)
    ap.add_argument("--fleet", default="", help="robot counts to run the fleet with, e.g. 2,8 (none by default)")
    ap.add_argument("--fleet-runs", type=int, default=100, help="Go requests per fleet size")
    ap.add_argument("--replacement", type=int, default=0, help="runs of the replacing and reconciling measures")
    args = ap.parse_args()
    import os

    enter_loopback_only_netns()  # DDS discovery stays on this machine (root)
    os.environ.update(ros_environment())
    if args.replacement:
        replacement_main(args.replacement)
        return
    if args.fleet:
        fleet_main([int(n) for n in args.fleet.split(",")], args.fleet_runs)
        return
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


def fleet_main(sizes: list[int], runs: int) -> None:
    rows = [
        ("robots", "Go naming a robot -> goal at that robot: p50", "p99", "max", "goals at another robot", "daemon RSS")
    ]
    for size in sizes:
        latency, wrong, rss = fleet(size, runs)
        ms = [f"{v * 1000:.1f} ms" for v in (statistics.median(latency), percentile(latency, 99), max(latency))]
        rows.append((f"{size} ({len(latency)} Go)", *ms, str(wrong), f"{rss:.0f} MiB"))
    print(
        table(
            rows,
            f"daemon benchmark, fleet — {machine()}\n(backend, every sim robot and daemon and this client share these "
            "cores; no warm-up: each Go is timed)",
        )
    )


def _beacon(c, x: float, z: float) -> str:
    body = {"position": {"x": x, "y": 0, "z": z}, "rotation": {"x": 0, "y": 0, "z": 0, "w": 1}}
    return c.post("/v1/beacons", json=body).json()["id"]


def _goal_after(world, before: int, timeout: float = 20) -> float:
    """When the sim's goal number ``before + 1`` arrived (its goal log's clock)."""
    deadline = time.monotonic() + timeout
    while len(world.goals()) <= before and time.monotonic() < deadline:
        time.sleep(0.001)
    return world.goals()[before]["t"]


def replacement_main(runs: int) -> None:
    import signal

    end = {"succeeded", "failed", "canceled", "replaced", "rejected"}
    measures: dict[str, list[float]] = {k: [] for k in ("same", "cross", "stop", "restart")}
    tmp = Path(tempfile.mkdtemp())
    world = make_world(tmp)  # 2 m/s: a far beacon is seconds away
    try:
        with world.client() as c:
            far, far2, near = _beacon(c, 6.0, 6.0), _beacon(c, 6.0, 0.0), _beacon(c, 0.3, 0.3)
            for _ in range(runs):
                # a Go replacing a running Go: Nav2 preempts on the same action
                first = c.post(f"/v1/beacons/{far}/go").json()
                world.wait_status(c, first["id"], {"active"})
                before = len(world.goals())
                c.post(f"/v1/beacons/{near}/go")
                returned = time.time()
                measures["same"].append(_goal_after(world, before) - returned)
                world.wait_status(c, first["id"], end)
                # a Go replacing a running route: the route is cancelled, then the Go sent
                route = c.post("/v1/routes", json={"beacon_ids": [far2, far]}).json()
                world.wait_status(c, route["id"], {"active"})
                before = len(world.goals())
                go = c.post(f"/v1/beacons/{near}/go").json()
                returned = time.time()
                measures["cross"].append(_goal_after(world, before) - returned)
                world.wait_status(c, go["id"], end)
                # the daemon stopped mid-drive: until the navigation reads canceled
                nav = c.post(f"/v1/beacons/{far}/go").json()
                world.wait_status(c, nav["id"], {"active"})
                t0 = time.monotonic()
                world.daemon.stop(signal.SIGTERM)
                world.wait_status(c, nav["id"], end)
                measures["stop"].append(time.monotonic() - t0)
                world.start_daemon()
                wait_for_daemon(world)
                # killed mid-drive and started again: until it follows the robot's goal again
                nav = c.post(f"/v1/beacons/{far2}/go").json()
                world.wait_status(c, nav["id"], {"active"})
                world.daemon.stop(signal.SIGKILL)
                followed = world.daemon.text().count("following the goal the robot was driving")  # one log across runs
                t0 = time.monotonic()
                world.start_daemon()
                while world.daemon.text().count("following the goal the robot was driving") <= followed:
                    time.sleep(0.005)
                    if time.monotonic() - t0 > 30:
                        raise AssertionError(world.daemon.text())
                measures["restart"].append(time.monotonic() - t0)
                world.wait_status(c, nav["id"], end, timeout=30)
                c.post(f"/v1/beacons/{near}/go")  # back near the start for the next run
                time.sleep(3.0)
    finally:
        stop_world(world)

    def ms(xs, p=None):
        return f"{(statistics.median(xs) if p is None else percentile(xs, p)) * 1000:.0f} ms"

    rows = [("measure", "n", "p50", "p95", "max")]
    names = {
        "same": "Go -> new Go: the robot has the new goal (Nav2 preempts the old)",
        "cross": "route -> Go: the robot has the Go (route cancelled first)",
        "stop": "daemon SIGTERM mid-drive -> navigation canceled",
        "restart": "daemon kill -9 mid-drive, started -> following the robot's goal",
    }
    for key, name in names.items():
        xs = measures[key]
        rows.append((name, str(len(xs)), ms(xs), ms(xs, 95), f"{max(xs) * 1000:.0f} ms"))
    print(table(rows, f"daemon benchmark, replacing and reconciling — {machine()}\n(all processes share these cores)"))


if __name__ == "__main__":
    main()
