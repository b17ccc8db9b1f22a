"""Real ROS 2 processes for tests and benchmarks: a loopback-only network namespace, a ROS domain
per test, and a "world" of backend + simulated robot + daemon, each in a process of its own.

Entering the namespace is explicit (``enter_loopback_only_netns``): importing this module changes
nothing. DDS discovery inside it cannot leave the machine, and concurrent runs cannot see each other.
"""

from __future__ import annotations

import ctypes
import itertools
import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import httpx

from mrpos.backend.store import migrate
from mrpos.backend.store.engine import make_engine
from mrpos.backend.store.tokens import TokenRepository

from .corpus import REPO
from .server import Server, bearer, start_server

CLONE_NEWNET = 0x40000000
_DOMAINS = itertools.count(os.getpid() % 50 + 100)


# The network namespace this process had before it entered the loopback-only one, kept open for
# what must still reach out (a package index): see ``with_host_network``.
_HOST_NET: int | None = None


def with_host_network(cmd: list[str]) -> tuple[list[str], tuple[int, ...]]:
    """``cmd`` to run in the network namespace this process started in, and the file descriptors
    subprocess must pass it; ``cmd`` itself when this process never left that namespace."""
    if _HOST_NET is None:
        return cmd, ()
    return ["nsenter", f"--net=/proc/self/fd/{_HOST_NET}", "--", *cmd], (_HOST_NET,)


class NoNamespace(Exception):
    """The namespace cannot be made here (not root)."""


def enter_loopback_only_netns() -> None:
    """Move this process (and what it starts from now on) into a network namespace with only loopback.

    Raises NoNamespace when not root; a root process that cannot unshare is an error (OSError),
    so a CI machine, which runs as root, never skips the ROS tests quietly."""
    if os.environ.get("MRPOS_NETNS") == "1":
        return
    if os.geteuid() != 0:
        raise NoNamespace("the ROS tests need root to enter a loopback-only network namespace (unshare)")
    global _HOST_NET
    _HOST_NET = os.open("/proc/self/ns/net", os.O_RDONLY)
    if ctypes.CDLL(None, use_errno=True).unshare(CLONE_NEWNET) != 0:
        raise OSError(ctypes.get_errno(), f"unshare(CLONE_NEWNET) failed: {os.strerror(ctypes.get_errno())}")
    subprocess.run(["ip", "link", "set", "lo", "up"], check=True)
    os.environ["MRPOS_NETNS"] = "1"


def ros_environment() -> dict[str, str]:
    """Environment for one test's ROS processes: a domain of its own, discovery on this host only."""
    return {"ROS_DOMAIN_ID": str(next(_DOMAINS)), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "PYTHONUNBUFFERED": "1"}


@dataclass
class Proc:
    popen: subprocess.Popen
    log: Path

    def stop(self, sig=signal.SIGTERM) -> None:
        if self.popen.poll() is None:
            self.popen.send_signal(sig)
            try:
                self.popen.wait(10)
            except subprocess.TimeoutExpired:
                self.popen.kill()
                self.popen.wait(5)

    def text(self) -> str:
        return self.log.read_text() if self.log.exists() else ""


def spawn(args: list[str], log: Path) -> Proc:
    f = open(log, "a")
    return Proc(
        subprocess.Popen(
            [sys.executable, "-m", "mrpos.backend.cli", *args], cwd=REPO, stdout=f, stderr=subprocess.STDOUT
        ),
        log,
    )


@dataclass
class World:
    url: str
    headset: dict
    daemon_token: str
    db: Path
    tmp: Path
    server: Server
    sim: Proc | None
    daemon: Proc | None
    goal_log: Path
    daemon_args: list[str]

    def client(self) -> httpx.Client:
        return httpx.Client(base_url=self.url, headers=self.headset, timeout=10)

    def start_daemon(self) -> Proc:
        self.daemon = spawn(self.daemon_args, self.tmp / "daemon.log")
        return self.daemon

    def goals(self) -> list[dict]:
        if not self.goal_log.exists():
            return []
        return [json.loads(line) for line in self.goal_log.read_text().splitlines()]

    def wait_status(self, c: httpx.Client, nav_id: str, statuses: set[str], timeout: float = 30.0) -> dict:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            nav = c.get(f"/v1/navigations/{nav_id}").json()
            if nav["status"] in statuses:
                return nav
            time.sleep(0.1)
        daemon = self.daemon.text()[-3000:] if self.daemon else ""
        sim = self.sim.text()[-2000:] if self.sim else ""
        raise AssertionError(
            f"navigation {nav_id} is {nav['status']}, not {statuses}\n--- daemon\n{daemon}\n--- sim\n{sim}"
        )


def make_world(tmp_path: Path, sim_args=(), daemon_args=(), localised: bool = True) -> World:
    """Backend, simulated robot and daemon, each its own process; returns once the daemon follows
    (and, ``localised``, once the robot has reported a pose)."""
    db = tmp_path / "world.db"
    migrate.upgrade(db)
    repo = TokenRepository(make_engine(db))
    headset, daemon_token = repo.create("hololens", "headset"), repo.create("robot-daemon", "daemon")
    server = start_server(db, extra_env={"MRPOS_PRELOAD_MODELS": "false"})
    goal_log = tmp_path / "goals.jsonl"
    sim = spawn(
        ["sim-robot", "--linear-speed", "2.0", "--angular-speed", "6.0", "--goal-log", str(goal_log), *sim_args],
        tmp_path / "sim.log",
    )
    dargs = [
        "daemon",
        "--backend",
        server.url,
        "--token",
        daemon_token,
        "--robot-id",
        "sim-1",
        "--cursor-file",
        str(tmp_path / "cursor.json"),
        *daemon_args,
    ]
    world = World(server.url, bearer(headset), daemon_token, db, tmp_path, server, sim, None, goal_log, dargs)
    try:
        world.start_daemon()
        wait_for_daemon(world)
        if localised:
            wait_for_pose(world)
    except BaseException:  # a world that never came up must not outlive the test (found: 100 min at half a core)
        stop_world(world)
        raise
    return world


def namespaced(ns: str) -> list[str]:
    """ROS arguments that put a node under /ns with TF there too, as multi-robot Nav2 does."""
    return ["-r", f"__ns:=/{ns}", "-r", "/tf:=tf", "-r", "/tf_static:=tf_static"]


def add_robot(world: World, robot_id: str, sim_args=(), daemon_args=()) -> World:
    """Another simulated robot and its daemon (a token bound to it) under /robot_id, on ``world``'s
    backend; the World returned is that robot's view (its sim, daemon and goal log)."""
    token = TokenRepository(make_engine(world.db)).create(f"{robot_id}-daemon", "daemon", robot_id=robot_id)
    goals = world.tmp / f"goals-{robot_id}.jsonl"
    sim = spawn(
        ["sim-robot", "--linear-speed", "2.0", "--angular-speed", "6.0", "--goal-log", str(goals), *sim_args]
        + ["--ros-args", *namespaced(robot_id)],
        world.tmp / f"sim-{robot_id}.log",
    )
    cursor = world.tmp / f"cursor-{robot_id}.json"
    args = ["daemon", "--backend", world.url, "--token", token, "--cursor-file", str(cursor), *daemon_args]
    daemon = spawn(
        [*args, "--ros-args", *namespaced(robot_id), "-p", f"robot_id:={robot_id}"],
        world.tmp / f"daemon-{robot_id}.log",
    )
    return World(**{**vars(world), "sim": sim, "daemon": daemon, "goal_log": goals, "daemon_args": args})


def wait_for_daemon(world: World, timeout: float = 30) -> None:
    deadline = time.monotonic() + timeout
    while "following the backend's events" not in world.daemon.text():
        if time.monotonic() > deadline or world.daemon.popen.poll() is not None:
            raise AssertionError(f"daemon did not start:\n{world.daemon.text()}")
        time.sleep(0.1)


def posed(c: httpx.Client) -> list[dict]:
    """The robots listed with a fresh pose: a robot that reported only its condition (not localised,
    or its pose reports not back yet after a restart) is listed too, with none."""
    return [r for r in c.get("/v1/robots").json() if r["pose"] is not None and not r["stale"]]


def wait_for_pose(world: World, robot_id: str | None = None, timeout: float = 30) -> None:
    """Until ``robot_id`` (None: any robot) has reported a pose: a Go naming no robot goes only to
    a localised one."""
    deadline = time.monotonic() + timeout
    with world.client() as c:
        while not [r for r in posed(c) if robot_id in (None, r["robot_id"])]:
            if time.monotonic() > deadline:
                raise AssertionError(f"{robot_id or 'the robot'} reported no pose:\n{world.daemon.text()}")
            time.sleep(0.1)


def stop_world(world: World) -> None:
    for p in (world.daemon, world.sim):
        if p is not None:
            p.stop(signal.SIGINT)
    world.server.process.terminate()
    world.server.process.wait(10)
