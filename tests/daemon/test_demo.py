"""mrpos demo as a newcomer runs it: API, simulated robot and daemon, one command, one Ctrl-C."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import httpx
import pytest

from tests.support.corpus import REPO, SRC
from tests.support.ros import posed
from tests.support.server import bearer, free_port


def test_demo_seeds_the_room_drives_the_sim_robot_and_stops_on_ctrl_c(tmp_path, ros_env):
    db, port = tmp_path / "demo.db", free_port()
    env = {**ros_env, "MRPOS_PRELOAD_MODELS": "false"}
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "mrpos.backend.cli",
            "--db",
            str(db),
            "demo",
            "--port",
            str(port),
            "--log-level",
            "warning",
        ],
        cwd=REPO,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    try:
        lines = []
        deadline = time.monotonic() + 30
        while not any("Ctrl-C" in ln for ln in lines) and time.monotonic() < deadline:
            lines.append(proc.stdout.readline())
        token = next(ln.split("token ")[1].strip() for ln in lines if ln.strip().startswith("headset"))
        url = f"http://127.0.0.1:{port}"
        with httpx.Client(base_url=url, headers=bearer(token), timeout=10) as c:
            labels = c.get("/v1/labels").json()  # the link is printed once the server answers it
            room = json.loads((SRC / "backend" / "data" / "demo-room.json").read_text())
            assert {x["name"] for x in labels} == {x["name"] for x in room["labels"]}
            tv = next(x for x in labels if x["name"] == "television")
            assert tv["aliases"] == ["TV", "telly"] and tv["position"] == {"x": -0.5, "y": 1.0, "z": -1.5}
            b = c.post("/v1/beacons", json={"position": {"x": 0.3, "y": 0, "z": 0.4}, "label_id": tv["id"]}).json()
            # until the sim robot is localised and its daemon reports it: a Go naming no robot goes
            # only to a robot with a pose (a fixed 2 s was outrun by a busy machine)
            deadline = time.monotonic() + 30
            while not posed(c) and time.monotonic() < deadline:
                time.sleep(0.1)
            nav = c.post(f"/v1/beacons/{b['id']}/go").json()
            deadline = time.monotonic() + 40
            while c.get(f"/v1/navigations/{nav['id']}").json()["status"] != "succeeded":
                assert time.monotonic() < deadline, "the demo robot did not reach the beacon"
                time.sleep(0.2)
            [robot] = c.get("/v1/robots").json()
            assert robot["robot_id"] == "sim-robot"
        children = subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True, text=True).stdout.split()
        assert len(children) == 2  # the sim robot and the daemon
        for pid in children:  # the daemon's token is in its environment, not in argv where `ps` shows it
            assert b"mrpos_" not in Path(f"/proc/{pid}/cmdline").read_bytes()
    finally:
        proc.send_signal(signal.SIGINT)
        assert proc.wait(20) == 0
    assert not any(Path(f"/proc/{pid}").exists() for pid in children)  # Ctrl-C stopped all three
    second = subprocess.run(
        [sys.executable, "-m", "mrpos.backend.cli", "--db", str(db), "token", "list"],
        cwd=REPO,
        capture_output=True,
        text=True,
    ).stdout
    assert "demo-headset\theadset" in second and "demo-daemon\tdaemon\trobot sim-robot" in second


@pytest.mark.parametrize(
    "sig, code",
    [(signal.SIGTERM, 0), (signal.SIGHUP, 0), (signal.SIGKILL, -signal.SIGKILL)],
    ids=["SIGTERM (systemd, docker, kill)", "SIGHUP (a closed terminal)", "SIGKILL (kill -9)"],
)
def test_demo_stops_its_robot_and_daemon_on_every_signal_that_stops_it(tmp_path, ros_env, sig, code):
    db, port = tmp_path / "demo.db", free_port()
    env = {**ros_env, "MRPOS_PRELOAD_MODELS": "false"}
    cmd = [sys.executable, "-m", "mrpos.backend.cli", "--db", str(db), "demo", "--port", str(port)]
    proc = subprocess.Popen(
        [*cmd, "--log-level", "warning"], cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )
    try:
        lines: list[str] = []
        deadline = time.monotonic() + 60
        while not any("Ctrl-C" in ln for ln in lines) and time.monotonic() < deadline:
            lines.append(proc.stdout.readline())
        children = subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True, text=True).stdout.split()
        assert len(children) == 2, lines  # the sim robot and the daemon
        proc.send_signal(sig)
        assert proc.wait(20) == code
        deadline = time.monotonic() + 15  # SIGKILL: the kernel tells the children, which stop in turn
        while any(Path(f"/proc/{pid}").exists() for pid in children) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not any(Path(f"/proc/{pid}").exists() for pid in children), "a child outlived the demo"
    finally:
        if proc.poll() is None:
            proc.kill()


def test_ctrl_c_in_the_middle_of_a_drive_prints_no_error(tmp_path, ros_env):
    """A terminal's Ctrl-C reaches the demo's whole process group at once, while the robot drives:
    the sim robot aborts its goal while ROS can still say so, and nothing prints an ERROR (rclpy's
    own SIGINT handler shut the context first, and the abort raised 'feedback publisher is invalid')."""
    db, port = tmp_path / "demo.db", free_port()
    env = {**ros_env, "MRPOS_PRELOAD_MODELS": "false"}
    cmd = [sys.executable, "-m", "mrpos.backend.cli", "--db", str(db), "demo", "--port", str(port)]
    proc = subprocess.Popen(
        [*cmd, "--log-level", "warning"],
        cwd=REPO,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,  # its own process group, as a terminal's foreground job
    )
    try:
        lines: list[str] = []
        deadline = time.monotonic() + 60
        while not any("Ctrl-C" in ln for ln in lines) and time.monotonic() < deadline:
            lines.append(proc.stdout.readline())
        token = next(ln.split("token ")[1].strip() for ln in lines if ln.strip().startswith("headset"))
        with httpx.Client(base_url=f"http://127.0.0.1:{port}", headers=bearer(token), timeout=10) as c:
            deadline = time.monotonic() + 30
            while not posed(c) and time.monotonic() < deadline:
                time.sleep(0.1)
            far = {"position": {"x": 1.8, "y": 0, "z": 1.2}, "rotation": {"x": 0, "y": 0, "z": 0, "w": 1}}
            nav = c.post(f"/v1/beacons/{c.post('/v1/beacons', json=far).json()['id']}/go").json()
            deadline = time.monotonic() + 20
            while c.get(f"/v1/navigations/{nav['id']}").json()["status"] != "active":
                assert time.monotonic() < deadline, "the robot never started driving"
                time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGINT)
        out, _ = proc.communicate(timeout=20)
        assert proc.returncode == 0
        printed = "".join(lines) + out
        assert "ERROR" not in printed and "Traceback" not in printed, printed[-3000:]
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
