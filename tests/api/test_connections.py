"""What a flood of half-sent requests does to a real ``mrpos serve`` on loopback: a body without a
known token is refused before it is read, a stalled request is closed within seconds, headers
have a size, and a server at its file limit keeps answering /healthz, logging a line per cause."""

import os
import resource
import socket
import threading
import time
from pathlib import Path

import pytest

from tests.support.raw_http import connect, healthz_s, read_to_close, status_of
from tests.support.server import start_server, stop_server

FAST = {"MRPOS_PRELOAD_MODELS": "false", "MRPOS_HEADER_TIMEOUT_S": "1", "MRPOS_BODY_IDLE_S": "1"}
UPLOAD = 8_000_000


@pytest.fixture
def fast(db_path, tokens):
    srv = start_server(db_path, extra_env=FAST)
    yield srv
    stop_server(srv)


def _upload_head(token: str | None, length: int = UPLOAD) -> bytes:
    auth = f"Authorization: Bearer {token}\r\n" if token else ""
    return (
        f"POST /v1/stt HTTP/1.1\r\nHost: x\r\n{auth}Content-Type: multipart/form-data; boundary=b\r\n"
        f"Content-Length: {length}\r\n\r\n"
    ).encode()


def _rss_mb(pid: int) -> float:
    status = Path(f"/proc/{pid}/status").read_text()
    return int(status.split("VmRSS:")[1].split()[0]) / 1024


def test_a_body_without_a_known_token_is_refused_before_a_byte_of_it_is_read(fast, tokens):
    for token in (None, "mrpos_not-a-token", tokens.headset + "x"):
        with connect(fast) as s:
            started = time.perf_counter()
            s.sendall(_upload_head(token) + b"x" * 1000)
            answer = read_to_close(s)  # the server closes the connection: the rest is never read
            took = time.perf_counter() - started
        assert status_of(answer) == 401 and b"application/problem+json" in answer, answer[:300]
        assert b"www-authenticate: Bearer" in answer.lower().replace(b"bearer", b"Bearer")
        assert took < 1.0


def test_eighty_tokenless_uploads_held_back_do_not_fill_memory(fast):
    idle = _rss_mb(fast.process.pid)
    held, pushed = [], []
    for _ in range(80):
        s = connect(fast)
        s.sendall(_upload_head(None))
        sent = 0
        try:
            while sent < UPLOAD - 200_000:
                sent += s.send(b"x" * 65536)
        except OSError:  # refused and closed: what should happen
            pass
        held.append(s)
        pushed.append(sent)
    try:
        time.sleep(1.0)
        assert _rss_mb(fast.process.pid) - idle < 100
        assert max(pushed) < UPLOAD - 200_000, "a tokenless body was read to its end"
        healthz_s(fast)
    finally:
        for s in held:
            s.close()


def test_a_stalled_body_is_answered_408_and_closed(fast, tokens):
    with connect(fast) as s:
        started = time.perf_counter()
        s.sendall(_upload_head(tokens.headset) + b"x" * 100_000)
        answer = read_to_close(s)
        took = time.perf_counter() - started
    assert status_of(answer) == 408 and b"stopped coming" in answer, answer[:400]
    assert 0.9 < took < 3.0


def test_stalled_headers_are_closed_and_oversized_ones_refused(fast):
    with connect(fast) as s:
        started = time.perf_counter()
        s.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\n")
        answer = read_to_close(s)
    assert status_of(answer) == 408 and 0.9 < time.perf_counter() - started < 3.0
    assert b"x-content-type-options: nosniff" in answer
    with connect(fast) as s:
        s.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\nX-Padding: " + b"a" * 20_000 + b"\r\n\r\n")
        answer = read_to_close(s)
    assert status_of(answer) == 431 and b"application/problem+json" in answer
    healthz_s(fast)  # and the next one is answered


def test_at_its_file_limit_the_server_keeps_answering_healthz_and_logs_a_line_per_cause(db_path, tmp_path):
    log = tmp_path / "serve.log"
    srv = start_server(db_path, extra_env={**FAST, "MRPOS_HEADER_TIMEOUT_S": "5"}, log_file=log, file_limit=256)
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    flood = min(1100, hard - 64)
    resource.setrlimit(resource.RLIMIT_NOFILE, (max(soft, flood + 64), hard))
    probes: list[float] = []
    failures: list[str] = []
    done = threading.Event()

    def probe() -> None:
        while not done.is_set():
            try:
                # 5 s: a probe's SYN may meet a full accept queue and be retried by the kernel a second later
                probes.append(healthz_s(srv, timeout=5.0))
            except (OSError, AssertionError) as exc:
                failures.append(repr(exc))
            time.sleep(0.05)

    held: list[socket.socket] = []
    prober = threading.Thread(target=probe)
    prober.start()
    try:
        for _ in range(flood):  # half-sent requests, never finished
            s = connect(srv, timeout=30)
            s.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\n")
            held.append(s)
        time.sleep(6.0)  # past the header timeout: every stall is closed by now
        still_open = 0
        for s in held:
            s.setblocking(False)
            try:
                s.recv(1)  # the end of a closed connection, or what the server answered before closing it
            except BlockingIOError:
                still_open += 1
            except OSError:
                pass
    finally:
        done.set()
        prober.join()
        for s in held:
            s.close()
        stop_server(srv)
        resource.setrlimit(resource.RLIMIT_NOFILE, (soft, hard))
    assert not failures, failures[:5]
    probes.sort()
    assert len(probes) > 20 and probes[len(probes) // 2] < 0.5, probes
    assert still_open == 0
    lines = [line for line in log.read_text().splitlines() if line.strip()]
    assert not any("Traceback" in line or "ERROR" in line for line in lines), lines[:20]
    assert len(lines) < 10, lines
    assert os.path.getsize(log) < 4096
