"""Fixtures: a migrated SQLite file per test, the real ASGI app over it, and tokens of each role."""

from __future__ import annotations

import os
import subprocess
from dataclasses import dataclass
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from mrpos.backend.api import create_app
from mrpos.backend.settings import Settings
from mrpos.backend.store import migrate
from mrpos.backend.store.engine import make_engine
from mrpos.backend.store.event_store import EventStore
from mrpos.backend.store.tokens import TokenRepository
from tests.support import postgres, ros
from tests.support.corpus import SRC
from tests.support.server import bearer, start_server

# Tests judge what a command is understood as, not how fast: a busy CI machine must not make the
# time gate skip the second model that a test expects to be asked (the gate has its own tests).
# Servers the tests start inherit it.
os.environ.setdefault("MRPOS_ANSWER_BUDGET_S", "30")


@pytest.fixture
def db_path(tmp_path: Path) -> Path:
    path = tmp_path / "mrpos.db"
    migrate.upgrade(path)
    return path


@pytest.fixture
def store(db_path: Path):
    s = EventStore(db_path)
    yield s
    s.dispose()


@dataclass
class Tokens:
    admin: str
    headset: str
    daemon: str
    viewer: str
    other_headset: str


@pytest.fixture
def tokens(db_path: Path) -> Tokens:
    repo = TokenRepository(make_engine(db_path))
    t = Tokens(
        admin=repo.create("ada", "admin"),
        headset=repo.create("hololens-1", "headset"),
        daemon=repo.create("kachaka-daemon", "daemon"),
        viewer=repo.create("wall-display", "viewer"),
        other_headset=repo.create("hololens-2", "headset"),
    )
    repo.engine.dispose()
    return t


@pytest.fixture
def client(db_path: Path, tokens: Tokens):
    """The real app in-process; requests carry the headset token unless a test says otherwise."""
    # robot_stale_s: a pose reported once by the robot fixture must not go stale while a slow
    # machine hears a spoken Go (staleness itself is tested against real daemons, tests/daemon)
    app = create_app(Settings(db=db_path, sse_poll_s=0.05, robot_stale_s=3600.0))
    with TestClient(app, headers=bearer(tokens.headset)) as c:
        yield c


@pytest.fixture
def robot(client, tokens: Tokens) -> str:
    """A robot whose daemon has reported a pose (it is localised): a Go that names no robot goes
    to it. Without one, such a Go is refused (decisions.choose_robot). Reported once, it stays
    fresh for the test: the client's server counts a pose stale only after an hour."""
    pose = {"position": {"x": 0.0, "y": 0.0, "z": 0.0}, "rotation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}
    assert client.post("/v1/robots/robot-1/pose", json=pose, headers=bearer(tokens.daemon)).status_code == 204
    return "robot-1"


@pytest.fixture
def server(db_path: Path, tokens: Tokens):
    srv = start_server(db_path)
    yield srv
    srv.process.terminate()
    try:
        srv.process.wait(10)
    except subprocess.TimeoutExpired:
        srv.process.kill()


# --- speech ---------------------------------------------------------------------------------


@pytest.fixture
def ros_env(monkeypatch):
    """A loopback-only network namespace for the session and a ROS domain for this test. Without
    root the test is skipped, saying why; as root (CI) a namespace that cannot be made is an error."""
    try:
        ros.enter_loopback_only_netns()
    except ros.NoNamespace as exc:
        pytest.skip(str(exc))
    for key, value in ros.ros_environment().items():
        monkeypatch.setenv(key, value)
    return os.environ


@pytest.fixture(scope="session")
def postgres_cluster():
    """One PostgreSQL server for the session. Without its binaries the tests that need it are
    skipped, saying why; as root (CI, where ops/setup.sh installs it) that is an error."""
    try:
        cluster = postgres.Cluster()
    except postgres.NoPostgres as exc:
        if os.geteuid() == 0:
            raise
        pytest.skip(str(exc))
    yield cluster
    cluster.stop()


@pytest.fixture
def pg_url(postgres_cluster) -> str:
    """A fresh, empty PostgreSQL database of this test's own."""
    return postgres_cluster.new_database()


@pytest.fixture
def room_labels_json() -> list[dict]:
    import json

    return json.loads((SRC / "backend" / "data" / "demo-room.json").read_text())["labels"]


@pytest.fixture
def room(client):
    """The paper's room as labels (the demo's seed), created through the API: name -> label."""
    import json

    made = {}
    for item in json.loads((SRC / "backend" / "data" / "demo-room.json").read_text())["labels"]:
        r = client.post("/v1/labels", json=item)
        assert r.status_code == 201, r.text
        made[item["name"]] = r.json()
    return made
