"""Event streams on a real ``mrpos serve``: idle subscribers cost the server next to nothing (one
commit watcher, not a poll per stream), /healthz stays quick beside them, and a token may hold
only a few streams open."""

import socket
import time
from pathlib import Path

import httpx
import pytest

from mrpos.backend.store.engine import make_engine
from mrpos.backend.store.tokens import TokenRepository
from tests.support.raw_http import connect, healthz_s, read_head, status_of
from tests.support.server import Server, bearer, start_server, stop_server

SUBSCRIBERS = 500
PER_TOKEN = 8


def _open_stream(srv: Server, token: str) -> tuple[socket.socket, bytes]:
    s = connect(srv, timeout=10)
    s.sendall(
        f"GET /v1/events/stream HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer {token}\r\n"
        "Accept: text/event-stream\r\n\r\n".encode()
    )
    return s, read_head(s)


def _cpu_s(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / 100  # utime + stime, in clock ticks of 1/100 s


@pytest.fixture
def served(db_path):
    srv = start_server(db_path, extra_env={"MRPOS_PRELOAD_MODELS": "false"})
    yield srv
    stop_server(srv)


def test_five_hundred_idle_subscribers_cost_little_and_healthz_stays_quick(served, db_path):
    repo = TokenRepository(make_engine(db_path))
    tokens = [repo.create(f"wall-{i}", "viewer") for i in range(SUBSCRIBERS // PER_TOKEN + 1)]
    streams = []
    try:
        for i in range(SUBSCRIBERS):
            s, head = _open_stream(served, tokens[i // PER_TOKEN])
            assert status_of(head) == 200, head
            streams.append(s)
        time.sleep(2.0)  # every stream past its first read of the log
        pid = served.process.pid
        before, started = _cpu_s(pid), time.monotonic()
        time.sleep(10.0)
        share = (_cpu_s(pid) - before) / (time.monotonic() - started)
        probes = sorted(healthz_s(served) for _ in range(200))
        p99 = probes[int(len(probes) * 0.99) - 1]
        assert share <= 0.10, f"{share:.0%} of a core with {SUBSCRIBERS} idle streams"
        assert p99 <= 0.050, f"/healthz p99 {p99 * 1000:.1f} ms beside {SUBSCRIBERS} streams"
        # and a write still reaches a subscriber at once
        admin = repo.create("ada", "admin")
        r = httpx.post(
            f"{served.url}/v1/labels",
            json={"name": "door", "position": {"x": 0, "y": 0, "z": 1}},
            headers=bearer(admin),
        )
        assert r.status_code == 201, r.text
        streams[-1].settimeout(5)
        got = b""
        while b"LabelCreated" not in got:
            got += streams[-1].recv(65536)
    finally:
        for s in streams:
            s.close()


def test_a_token_holds_only_a_few_streams_and_a_closed_one_frees_its_place(served, db_path):
    token = TokenRepository(make_engine(db_path)).create("wall", "viewer")
    held = [_open_stream(served, token)[0] for _ in range(PER_TOKEN)]
    extra, head = _open_stream(served, token)
    with extra:
        assert status_of(head) == 429 and b"application/problem+json" in head and b"retry-after" in head.lower()
    held.pop().close()
    deadline = time.monotonic() + 5
    while True:  # the server notices the closed one's end
        again, head = _open_stream(served, token)
        again.close()
        if status_of(head) == 200 or time.monotonic() > deadline:
            break
        time.sleep(0.1)
    assert status_of(head) == 200
    for s in held:
        s.close()
