"""Fixtures: a migrated SQLite file per test, the real ASGI app over it, and tokens of each role."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import httpx
import pytest
from fastapi.testclient import TestClient

from backend.api import create_app
from backend.settings import Settings
from backend.store import migrate
from backend.store.engine import make_engine
from backend.store.event_store import EventStore
from backend.store.tokens import TokenRepository

REPO = Path(__file__).resolve().parent.parent
SHARED = REPO.parent / "shared"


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


def bearer(token: str) -> dict[str, str]:
    return {"Authorization": f"Bearer {token}"}


@pytest.fixture
def client(db_path: Path, tokens: Tokens):
    """The real app in-process; requests carry the headset token unless a test says otherwise."""
    app = create_app(Settings(db=db_path, sse_poll_s=0.05))
    with TestClient(app, headers=bearer(tokens.headset)) as c:
        yield c


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@dataclass
class Server:
    url: str
    process: subprocess.Popen
    db: Path


def start_server(db: Path, port: int | None = None, extra_env: dict | None = None) -> Server:
    """``mrpos serve`` in its own process, as a user runs it; returns once /healthz answers."""
    port = port or free_port()
    env = {**os.environ, **(extra_env or {})}
    # A file, not a pipe: nobody reads the server's output while it runs, and a full pipe would stall it.
    log = open(db.with_suffix(f".server-{port}.log"), "w+b")
    proc = subprocess.Popen(
        [sys.executable, "-m", "backend.cli", "--db", str(db), "serve", "--port", str(port), "--log-level", "warning"],
        cwd=REPO,
        env=env,
        stdout=log,
        stderr=subprocess.STDOUT,
    )
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            log.seek(0)
            raise RuntimeError(f"server exited: {log.read().decode()}")
        try:
            if httpx.get(f"{url}/healthz", timeout=1).status_code == 200:
                return Server(url, proc, db)
        except httpx.HTTPError:
            time.sleep(0.1)
    proc.kill()
    raise RuntimeError("server did not come up in 30 s")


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

SPEECH = SHARED / "speech"


@dataclass
class Utterance:
    id: str
    wav: Path
    mode: str
    text: str
    labels: list[str]
    voice: str
    pointer: list[dict]
    truth: list[dict]


def utterances() -> list[Utterance]:
    """The shared corpus: spoken commands with their pointer traces and true beacon poses."""
    import csv
    import json

    out = []
    with open(SPEECH / "manifest.tsv") as f:
        for row in csv.DictReader(f, delimiter="\t"):
            trace = json.loads((SPEECH / "pointer" / f"{row['id']}.json").read_text())
            out.append(
                Utterance(row["id"], SPEECH / row["wav"], row["mode"], row["text"],
                          [x for x in row["labels"].split("|") if x], row["voice"], trace["pointer"], trace["truth"])
            )
    return out


def utterance(uid: str) -> Utterance:
    return next(u for u in utterances() if u.id == uid)


@pytest.fixture
def room(client):
    """The paper's room as labels (the demo's seed), created through the API: name -> label."""
    import json

    made = {}
    for item in json.loads((REPO / "ops" / "demo-room.json").read_text())["labels"]:
        r = client.post("/v1/labels", json=item)
        assert r.status_code == 201, r.text
        made[item["name"]] = r.json()
    return made
