"""``mrpos serve`` in a process of its own, as a user runs it."""

from __future__ import annotations

import os
import resource
import socket
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import httpx

from mrpos.backend.lifetime import die_with_parent

from .corpus import REPO


def bearer(token: str) -> dict[str, str]:
    return {"Authorization": f"Bearer {token}"}


def _limit_files(limit: int) -> None:
    resource.setrlimit(resource.RLIMIT_NOFILE, (limit, limit))


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@dataclass
class Server:
    url: str
    process: subprocess.Popen
    db: Path | str


def start_server(
    db: Path | str,
    port: int | None = None,
    extra_env: dict | None = None,
    log_file: Path | None = None,
    file_limit: int | None = None,
    log_level: str = "warning",
) -> Server:
    """``mrpos serve`` on ``db`` (a SQLite file or a PostgreSQL URL) in its own process, as a user
    runs it; returns once /healthz answers. Its output goes to ``log_file``, by default beside the file.
    ``file_limit``: the process's soft and hard limit on open files (``ulimit -n``)."""
    port = port or free_port()
    env = {**os.environ, **(extra_env or {})}
    # A file, not a pipe: nobody reads the server's output while it runs, and a full pipe would stall it.
    log = open(log_file or Path(db).with_suffix(f".server-{port}.log"), "w+b")
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "mrpos.backend.cli",
            "--db",
            str(db),
            "serve",
            "--port",
            str(port),
            "--log-level",
            log_level,
        ],
        cwd=REPO,
        env=env,
        stdout=log,
        stderr=subprocess.STDOUT,
        preexec_fn=lambda: _prepare_child(file_limit),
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


def _prepare_child(file_limit: int | None) -> None:
    # a test or bench killed outright (no teardown runs) must not leave its server behind
    die_with_parent()
    if file_limit is not None:
        _limit_files(file_limit)


def stop_server(srv: Server) -> None:
    srv.process.terminate()
    try:
        srv.process.wait(10)
    except subprocess.TimeoutExpired:
        srv.process.kill()
