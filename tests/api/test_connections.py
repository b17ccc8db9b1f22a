"""What a flood of half-sent requests does to a real ``mrpos serve`` on loopback: a body without a
known token is refused before it is read, a stalled request is closed within seconds, headers
have a size, and a server at its file limit keeps answering /healthz, logging a line per cause."""

import os
import resource
import socket
import subprocess
import threading
import time
from pathlib import Path

import pytest

from tests.support.server import Server, start_server

FAST = {"MRPOS_PRELOAD_MODELS": "false", "MRPOS_HEADER_TIMEOUT_S": "1", "MRPOS_BODY_IDLE_S": "1"}
UPLOAD = 8_000_000


def _stop(srv: Server) -> None:
    srv.process.terminate()
    try:
        srv.process.wait(10)
    except subprocess.TimeoutExpired:
        srv.process.kill()


@pytest.fixture
def fast(db_path, tokens):
    srv = start_server(db_path, extra_env=FAST)
    yield srv
    _stop(srv)


def _port(srv: Server) -> int:
    return int(srv.url.rsplit(":", 1)[1])


def _connect(srv: Server, timeout: float = 5.0) -> socket.socket:
    return socket.create_connection(("127.0.0.1", _port(srv)), timeout=timeout)


def _upload_head(token: str | None, length: int = UPLOAD) -> bytes:
    auth = f"Authorization: Bearer {token}\r\n" if token else ""
    return (
        f"POST /v1/stt HTTP/1.1\r\nHost: x\r\n{auth}Content-Type: multipart/form-data; boundary=b\r\n"
        f"Content-Length: {length}\r\n\r\n"
    ).encode()


def _answer(s: socket.socket) -> bytes:
    """Everything the server sends until it closes the connection."""
    got = b""
    while chunk := s.recv(65536):
        got += chunk
    return got


def _status(answer: bytes) -> int:
    return int(answer.split(b" ", 2)[1])


def _rss_mb(pid: int) -> float:
    status = Path(f"/proc/{pid}/status").read_text()
    return int(status.split("VmRSS:")[1].split()[0]) / 1024


def _healthz(srv: Server, timeout: float = 2.0) -> float:
    """Seconds a fresh connection's GET /healthz took; raises if it failed or took longer."""
    started = time.perf_counter()
    with _connect(srv, timeout) as s:
        s.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")
        assert _status(_answer(s)) == 200
    return time.perf_counter() - started


def test_a_body_without_a_known_token_is_refused_before_a_byte_of_it_is_read(fast, tokens):
    for token in (None, "mrpos_not-a-token", tokens.headset + "x"):
        with _connect(fast) as s:
            started = time.perf_counter()
            s.sendall(_upload_head(token) + b"x" * 1000)
            answer = _answer(s)  # the server closes the connection: the rest is never read
            took = time.perf_counter() - started
        assert _status(answer) == 401 and b"application/problem+json" in answer, answer[:300]
        assert b"www-authenticate: Bearer" in answer.lower().replace(b"bearer", b"Bearer")
        assert took < 1.0


def test_eighty_tokenless_uploads_held_back_do_not_fill_memory(fast):
    idle = _rss_mb(fast.process.pid)
    held, pushed = [], []
    for _ in range(80):
        s = _connect(fast)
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
        _healthz(fast)
    finally:
        for s in held:
            s.close()


def test_a_stalled_body_is_answered_408_and_closed(fast, tokens):
    with _connect(fast) as s:
        started = time.perf_counter()
        s.sendall(_upload_head(tokens.headset) + b"x" * 100_000)
        answer = _answer(s)
        took = time.perf_counter() - started
    assert _status(answer) == 408 and b"stopped coming" in answer, answer[:400]
    assert 0.9 < took < 3.0


def test_stalled_headers_are_closed_and_oversized_ones_refused(fast):
    with _connect(fast) as s:
        started = time.perf_counter()
        s.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\n")
        answer = _answer(s)
    assert _status(answer) == 408 and 0.9 < time.perf_counter() - started < 3.0
    assert b"x-content-type-options: nosniff" in answer
    with _connect(fast) as s:
        s.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\nX-Padding: " + b"a" * 20_000 + b"\r\n\r\n")
        answer = _answer(s)
    assert _status(answer) == 431 and b"application/problem+json" in answer
    _healthz(fast)  # and the next one is answered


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
                probes.append(_healthz(srv))
            except (OSError, AssertionError) as exc:
                failures.append(repr(exc))
            time.sleep(0.05)

    held: list[socket.socket] = []
    prober = threading.Thread(target=probe)
    prober.start()
    try:
        for _ in range(flood):  # half-sent requests, never finished
            s = _connect(srv, timeout=30)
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
        _stop(srv)
        resource.setrlimit(resource.RLIMIT_NOFILE, (soft, hard))
    assert not failures, failures[:5]
    assert len(probes) > 20 and max(probes) < 2.0
    assert still_open == 0
    lines = [line for line in log.read_text().splitlines() if line.strip()]
    assert not any("Traceback" in line or "ERROR" in line for line in lines), lines[:20]
    assert len(lines) < 10, lines
    assert os.path.getsize(log) < 4096
