"""The server's connections, guarded where uvicorn leaves them open: a request's headers must
all come within seconds and within a size, and the open connections stay under the process's
file limit, so that a flood of half-sent requests cannot lock everybody else out."""

from __future__ import annotations

import asyncio
import json
import logging
import resource
import time
from collections import OrderedDict
from dataclasses import dataclass, field
from http import HTTPStatus
from typing import Any

from uvicorn.protocols.http.httptools_impl import HttpToolsProtocol

from ..problems import problem_body
from .headers import SECURITY_HEADERS

log = logging.getLogger("mrpos.connections")

# Files the process needs besides its connections: the database, its WAL and shared memory for
# each pooled connection, modules imported late, logs.
RESERVED_FILES = 96


def raise_file_limit() -> int:
    """Lifts the soft file limit to the hard one (systemd's LimitNOFILE sets both) and returns it."""
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    if hard != resource.RLIM_INFINITY and soft < hard:
        resource.setrlimit(resource.RLIMIT_NOFILE, (hard, hard))
        soft = hard
    return soft


def accept_backlog(file_limit: int) -> int:
    """The listen backlog, which is also how many connections asyncio accepts in one loop turn,
    before the guard has closed any to make room: it must fit in the file limit beside the cap."""
    return min(1024, max(16, file_limit // 8))


def connection_cap(file_limit: int) -> int:
    return max(16, file_limit - RESERVED_FILES - accept_backlog(file_limit))


class OncePerCause:
    """Logs a cause once, then at most once a minute with how often it happened meanwhile: under a
    flood, a line per cause rather than one (or a traceback) per connection."""

    def __init__(self, logger: logging.Logger, every_s: float = 60.0):
        self.logger, self.every_s = logger, every_s
        self._seen: dict[str, tuple[float, int]] = {}

    def __call__(self, cause: str) -> None:
        now = time.monotonic()
        last, count = self._seen.get(cause, (-self.every_s, 0))
        if now - last >= self.every_s:
            suffix = f" ({count} more times in the last {now - last:.0f} s)" if count else ""
            self.logger.warning("%s%s", cause, suffix)
            self._seen[cause] = (now, 0)
        else:
            self._seen[cause] = (last, count + 1)

    def loop_handler(self, loop: asyncio.AbstractEventLoop, context: dict[str, Any]) -> None:
        """An event loop's exception handler: an accept that failed for want of files is one line."""
        exc = context.get("exception")
        if isinstance(exc, OSError) and "accept" in context.get("message", ""):
            self(f"{context['message']}: {exc.strerror}")
        else:
            loop.default_exception_handler(context)


@dataclass
class Guard:
    """What every connection of one server shares: the limits, and the connections waiting for a
    request (new or kept alive), oldest first, which are the ones closed to make room."""

    header_timeout_s: float = 10.0
    max_header_bytes: int = 16_384
    max_connections: int = 1_000
    waiting: OrderedDict[GuardedHttp, None] = field(default_factory=OrderedDict)
    note: OncePerCause = field(default_factory=lambda: OncePerCause(log))

    def protocol(self) -> type[GuardedHttp]:
        """The protocol class for uvicorn's ``http``, bound to this guard."""
        return type("GuardedHttp", (GuardedHttp,), {"guard": self})


def _raw_problem(status: int, detail: str) -> bytes:
    slug = HTTPStatus(status).phrase.lower().replace(" ", "-")
    body = json.dumps(problem_body(status, slug, detail)).encode()
    headers = [
        (b"content-type", b"application/problem+json"),
        (b"content-length", str(len(body)).encode()),
        (b"connection", b"close"),
        *SECURITY_HEADERS,
    ]
    status_line = f"HTTP/1.1 {status} {HTTPStatus(status).phrase}\r\n".encode()
    return status_line + b"".join(k + b": " + v + b"\r\n" for k, v in headers) + b"\r\n" + body


class GuardedHttp(HttpToolsProtocol):
    guard: Guard

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._header_timer: asyncio.TimerHandle | None = None
        self._header_bytes = 0
        self._refused = False

    # -- the connection
    def connection_made(self, transport: asyncio.Transport) -> None:  # type: ignore[override]
        super().connection_made(transport)
        self._arm_header_timer()
        self._waiting(True)
        if len(self.connections) > self.guard.max_connections:
            self._make_room()

    def connection_lost(self, exc: Exception | None) -> None:
        self._disarm_header_timer()
        self._waiting(False)
        super().connection_lost(exc)

    def data_received(self, data: bytes) -> None:
        if not self._refused:
            super().data_received(data)

    def _waiting(self, waiting: bool) -> None:
        if waiting:
            self.guard.waiting[self] = None
            self.guard.waiting.move_to_end(self)
        else:
            self.guard.waiting.pop(self, None)

    def _make_room(self) -> None:
        for oldest in self.guard.waiting:
            if oldest is not self:
                self.guard.note(f"{self.guard.max_connections} connections open: closing the longest idle ones")
                oldest._waiting(False)
                oldest.transport.close()
                return
        self.guard.note(
            f"{self.guard.max_connections} connections open, each with a request in progress: refusing new ones"
        )
        self._refuse(503, "the server has as many connections as it can hold, all busy; try again shortly")

    def _refuse(self, status: int, detail: str) -> None:
        self._refused = True
        self._disarm_header_timer()
        self._waiting(False)
        if not self.transport.is_closing():
            self.transport.write(_raw_problem(status, detail))
            self.transport.close()

    # -- the request's headers
    def _arm_header_timer(self) -> None:
        if self._header_timer is None:
            self._header_timer = self.loop.call_later(self.guard.header_timeout_s, self._headers_late)

    def _disarm_header_timer(self) -> None:
        if self._header_timer is not None:
            self._header_timer.cancel()
            self._header_timer = None

    def _headers_late(self) -> None:
        self._header_timer = None
        self.guard.note("closed connections whose request headers did not come in time")
        self._refuse(408, f"the request's headers did not all come within {self.guard.header_timeout_s:g} s")

    def _count(self, size: int) -> None:
        self._header_bytes += size
        if self._header_bytes > self.guard.max_header_bytes and not self._refused:
            self._refuse(431, f"the request line and headers may take {self.guard.max_header_bytes} bytes at most")

    def on_message_begin(self) -> None:
        if self._refused:
            return
        super().on_message_begin()
        self._header_bytes = 0
        self._arm_header_timer()  # a kept-alive connection's next request: the keep-alive timer stopped

    def on_url(self, url: bytes) -> None:
        if not self._refused:
            self._count(len(url))
            super().on_url(url)

    def on_header(self, name: bytes, value: bytes) -> None:
        if not self._refused:
            self._count(len(name) + len(value) + 4)
            super().on_header(name, value)

    def on_headers_complete(self) -> None:
        if not self._refused:
            self._disarm_header_timer()
            self._waiting(False)  # a request to answer: not to be closed to make room
            super().on_headers_complete()

    def on_body(self, body: bytes) -> None:
        if not self._refused:
            super().on_body(body)

    def on_message_complete(self) -> None:
        if not self._refused:
            super().on_message_complete()

    def on_response_complete(self) -> None:
        super().on_response_complete()
        if not self.transport.is_closing() and not self.pipeline:
            self._waiting(True)  # kept alive, waiting for its next request
