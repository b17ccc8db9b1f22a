"""ROS tests: every test here runs real rclpy processes, so the test session moves into a network
namespace that has only loopback (root only), and each test gets its own ROS_DOMAIN_ID.

DDS discovery then cannot leave the machine, and concurrent test runs cannot see each other.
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
import pytest

from backend.store.engine import make_engine
from backend.store.tokens import TokenRepository
from tests.conftest import REPO, bearer, start_server

CLONE_NEWNET = 0x40000000
_DOMAINS = itertools.count(os.getpid() % 50 + 100)


def _enter_loopback_only_netns() -> None:
    if os.environ.get("MRPOS_NETNS") == "1":
        return
    if os.geteuid() != 0:
        pytest.exit("the ROS tests need root to enter a loopback-only network namespace (unshare)", returncode=3)
    if ctypes.CDLL(None, use_errno=True).unshare(CLONE_NEWNET) != 0:
        pytest.exit(f"unshare(CLONE_NEWNET) failed: {os.strerror(ctypes.get_errno())}", returncode=3)
    subprocess.run(["ip", "link", "set", "lo", "up"], check=True)
    os.environ["MRPOS_NETNS"] = "1"


_enter_loopback_only_netns()


@pytest.fixture
def ros_env(monkeypatch):
    monkeypatch.setenv("ROS_DOMAIN_ID", str(next(_DOMAINS)))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    monkeypatch.setenv("PYTHONUNBUFFERED", "1")
    return os.environ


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
    return Proc(subprocess.Popen([sys.executable, "-m", "backend.cli", *args], cwd=REPO, stdout=f, stderr=subprocess.STDOUT), log)


@dataclass
class World:
    url: str
    headset: dict
    daemon_token: str
    db: Path
    tmp: Path
    server: object
    sim: Proc
    daemon: Proc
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
        raise AssertionError(f"navigation {nav_id} is {nav['status']}, not {statuses}\n--- daemon\n{self.daemon.text()[-3000:]}\n--- sim\n{self.sim.text()[-2000:]}")


def make_world(tmp_path: Path, sim_args=(), daemon_args=()) -> World:
    from backend.store import migrate

    db = tmp_path / "world.db"
    migrate.upgrade(db)
    repo = TokenRepository(make_engine(db))
    headset, daemon_token = repo.create("hololens", "headset"), repo.create("robot-daemon", "daemon")
    server = start_server(db, extra_env={"MRPOS_PRELOAD_MODELS": "false"})
    goal_log = tmp_path / "goals.jsonl"
    sim = spawn(["sim-robot", "--linear-speed", "2.0", "--angular-speed", "6.0", "--goal-log", str(goal_log), *sim_args],
                tmp_path / "sim.log")
    dargs = ["daemon", "--backend", server.url, "--token", daemon_token, "--robot-id", "sim-1",
             "--cursor-file", str(tmp_path / "cursor.json"), *daemon_args]
    world = World(server.url, bearer(headset), daemon_token, db, tmp_path, server, sim, None, goal_log, dargs)
    world.start_daemon()
    deadline = time.monotonic() + 30
    while "following the backend's events" not in world.daemon.text():
        if time.monotonic() > deadline or world.daemon.popen.poll() is not None:
            raise AssertionError(f"daemon did not start:\n{world.daemon.text()}")
        time.sleep(0.1)
    return world


def stop_world(world: World) -> None:
    for p in (world.daemon, world.sim):
        if p is not None:
            p.stop(signal.SIGINT)
    world.server.process.terminate()
    world.server.process.wait(10)
