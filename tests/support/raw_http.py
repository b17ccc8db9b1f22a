"""HTTP/1.1 by hand over a socket: for requests no client library sends (half-sent, stalled,
oversized) and for probes that should cost the measuring side nothing."""

from __future__ import annotations

import socket
import time

from .server import Server


def port_of(srv: Server) -> int:
    return int(srv.url.rsplit(":", 1)[1])


def connect(srv: Server, timeout: float = 5.0) -> socket.socket:
    return socket.create_connection(("127.0.0.1", port_of(srv)), timeout=timeout)


def read_to_close(s: socket.socket) -> bytes:
    """Everything the server sends until it closes the connection."""
    got = b""
    while chunk := s.recv(65536):
        got += chunk
    return got


def read_head(s: socket.socket) -> bytes:
    """The status line and headers of an answer (and whatever came with them)."""
    got = b""
    while b"\r\n\r\n" not in got:
        chunk = s.recv(4096)
        if not chunk:
            break
        got += chunk
    return got


def status_of(answer: bytes) -> int:
    return int(answer.split(b" ", 2)[1])


def healthz_s(srv: Server, timeout: float = 2.0) -> float:
    """Seconds a fresh connection's GET /healthz took; raises if it failed or took longer."""
    started = time.perf_counter()
    with connect(srv, timeout) as s:
        s.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")
        assert status_of(read_to_close(s)) == 200
    return time.perf_counter() - started
