"""``mrpos demo``: the whole system on one machine — the paper's room seeded as labels, fresh demo
tokens, the simulated Nav2 robot and the daemon that drives it, and the server."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
import uuid
from collections.abc import Callable
from pathlib import Path

from . import launch
from .domain.events import Actor
from .domain.geometry import Vec3
from .domain.state import name_key
from .lifetime import die_with_parent
from .services import labels
from .store import queries
from .store.engine import is_postgres, make_engine
from .store.event_store import EventStore
from .store.tokens import TokenRepository

DOCK = (-1.0, 0.8)  # the simulated robot's start in the map, metres: 1 m behind the marker, 0.8 m to its left
DEMO_MAP = Path(__file__).resolve().parent.parent / "daemon" / "data" / "demo-room-map.yaml"
ROOM = Path(__file__).resolve().parent / "data" / "demo-room.json"  # package data: in the wheel too


def seed_room(db: Path | str, room_file: Path) -> list[str]:
    """Create the room's labels that are not there yet (by name); returns the names created."""
    room = json.loads(room_file.read_text())
    store = EventStore(db)
    created = []
    with store.write(Actor("mrpos-demo", "admin")) as tx:
        existing = {name_key(s.name) for s in queries.list_labels(tx.conn)}
        for item in room["labels"]:
            if name_key(item["name"]) in existing:
                continue
            pos = Vec3.from_dict(item["position"])
            labels.create(tx, str(uuid.uuid4()), item["name"], item.get("aliases", []), pos)
            created.append(item["name"])
    store.dispose()
    return created


def _cursor_file(db: Path | str) -> Path:
    """Beside a SQLite file, named after it, so that two demo databases keep two cursors."""
    return (
        launch.state_dir(db) / "mrpos-demo.daemon-cursor.json"
        if is_postgres(db)
        else Path(db).with_suffix(".daemon-cursor.json")
    )


DEMO_ROBOT = "sim-robot"


def start_robot(db: Path | str, base_url: str, daemon_token: str, ca_file: str = "") -> list[subprocess.Popen[bytes]]:
    """The simulated Nav2 robot and the daemon that drives it, as child processes."""
    env = dict(os.environ)
    if ca_file:
        env["MRPOS_CA_FILE"] = ca_file
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")  # the demo's DDS traffic stays on this machine
    me = [sys.executable, "-m", "mrpos.backend.cli"]
    daemon = [
        "daemon",
        "--backend",
        base_url,
        "--robot-id",
        DEMO_ROBOT,
        "--cursor-file",
        str(_cursor_file(db)),
        "--log-level",
        "warning",
    ]
    # the robot waits beside the printed marker, not on it (map = target frame, ROS axes)
    sim = ["sim-robot", "-x", str(DOCK[0]), "-y", str(DOCK[1]), "--map-file", str(DEMO_MAP)]
    # the token in the daemon's environment, which only its user can read, not in argv, which `ps` shows anyone
    daemon_env = {**env, "MRPOS_TOKEN": daemon_token}
    # bound to the demo's life: a robot never drives on for a demo that is gone, however it died
    return [
        subprocess.Popen([*me, *sim], env=env, preexec_fn=die_with_parent),
        subprocess.Popen([*me, *daemon], env=daemon_env, preexec_fn=die_with_parent),
    ]


def _stop_like_ctrl_c(signum: int, _frame: object) -> None:
    """SIGTERM (systemd, Docker, kill) and SIGHUP (a closed terminal) stop the demo as Ctrl-C does:
    the server shuts down, then its children. uvicorn handles SIGTERM itself while it serves and
    raises it again after shutdown, which lands here; SIGHUP it leaves alone, so it is passed on
    as SIGTERM while the server runs."""
    if signum == signal.SIGHUP:
        signal.signal(signal.SIGHUP, signal.SIG_IGN)  # once is enough
        os.kill(os.getpid(), signal.SIGTERM)
        return
    raise KeyboardInterrupt


def _when_listening(host: str, port: int, then: Callable[[], None], timeout_s: float = 600.0) -> None:
    probe = "127.0.0.1" if host in ("0.0.0.0", "", "::") else host
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            with socket.create_connection((probe, port), timeout=1.0):
                then()
                return
        except OSError:
            time.sleep(0.1)


def run(db: Path | str, room: Path, host: str, port: int, log_level: str, tls: bool, robot: bool) -> None:
    created = seed_room(db, room)
    repo = TokenRepository(make_engine(db))
    admin = repo.create("demo-admin", "admin", replace=True)
    headset = repo.create("demo-headset", "headset", replace=True)
    daemon_token = repo.create("demo-daemon", "daemon", replace=True, robot_id=DEMO_ROBOT)
    cert, urls = launch.urls(host, port, tls, db)
    base = urls[0]

    def announce() -> None:
        # the token travels in the fragment: browsers never send it to a server or put it in logs
        print(f"open {base}/#token={headset}", flush=True)
        for extra in urls[1:]:
            print(f"  or {extra}/#token={headset}")
        seeded = f" ({', '.join(created)})" if created else ""
        print(f"mrpos demo on {db}: {len(created)} labels seeded from {room}{seeded}")
        print(f"  API       {base}/v1   (docs: {base}/docs)")
        print(f"  headset   token {headset}")
        print(f"  admin     token {admin}")
        print(f"  study     {base}/study/#token={admin}   (the experimenter's page: run the paper's study)")
        print(
            f"  robot     {'simulated Nav2 robot sim-robot, driven by mrpos daemon' if robot else 'none (--no-robot)'}"
        )
        for line in launch.describe_certificate(cert):
            print(line)
        print("  Ctrl-C stops it.", flush=True)

    for signum in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(signum, _stop_like_ctrl_c)
    scheme = "https" if cert else "http"
    # the children before any thread: a fork with threads running may deadlock in preexec_fn
    children = (
        start_robot(db, f"{scheme}://127.0.0.1:{port}", daemon_token, str(cert.cert) if cert else "") if robot else []
    )
    # uvicorn binds its socket only after the models have loaded: the link is printed once it answers
    threading.Thread(target=_when_listening, args=(host, port, announce), daemon=True).start()
    try:
        # no access log: the daemon posts the robot's pose five times a second
        launch.serve(db, host, port, log_level, cert, access_log=False)
    finally:
        for child in children:
            child.terminate()
        for child in children:
            try:
                child.wait(10)
            except subprocess.TimeoutExpired:
                child.kill()
