"""Request bodies: a size limit, enforced before the app reads a byte of an oversized body, and
read timeouts, so that a body sent in part and then held back does not hold memory and a
connection for as long as its sender likes."""

from __future__ import annotations

import asyncio
import time
from fnmatch import fnmatchcase

from starlette.types import ASGIApp, Message, Receive, Scope, Send

from ..problems import Problem, refuse


class BodySizeLimit:
    """Buffers request bodies up to ``limit`` bytes and answers 413 past that.

    ``overrides`` maps path prefixes (or globs, with ``*``) to their own limits: uploads of audio
    and robots' maps need more than JSON commands. A body whose next part takes longer than
    ``idle_s`` to come, or that is not all there within ``total_s``, is answered 408.
    """

    def __init__(
        self,
        app: ASGIApp,
        limit: int,
        overrides: dict[str, int] | None = None,
        idle_s: float = 10.0,
        total_s: float = 120.0,
    ):
        self.app, self.limit, self.overrides = app, limit, overrides or {}
        self.idle_s, self.total_s = idle_s, total_s

    def _limit_for(self, path: str) -> int:
        for pattern, limit in self.overrides.items():
            if fnmatchcase(path, pattern) if "*" in pattern else path.startswith(pattern):
                return limit
        return self.limit

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http" or scope["method"] in ("GET", "HEAD", "OPTIONS"):
            await self.app(scope, receive, send)
            return
        limit = self._limit_for(scope["path"])
        declared = dict(scope["headers"]).get(b"content-length")
        if declared is not None and declared.isdigit() and int(declared) > limit:
            await refuse(scope, receive, send, _too_large(limit))
            return
        chunks, size, more = [], 0, True
        deadline = time.monotonic() + self.total_s
        while more:
            wait_s = min(self.idle_s, deadline - time.monotonic())
            try:
                message = await asyncio.wait_for(receive(), max(wait_s, 0.0))
            except TimeoutError:
                late = Problem(408, "body-timeout", _late(size, self.idle_s, self.total_s, wait_s))
                await refuse(scope, receive, send, late)
                return
            if message["type"] == "http.disconnect":
                return
            chunk = message.get("body", b"")
            size += len(chunk)
            if size > limit:
                await refuse(scope, receive, send, _too_large(limit))
                return
            chunks.append(chunk)
            more = message.get("more_body", False)
        body = b"".join(chunks)
        replayed = False

        async def replay() -> Message:
            nonlocal replayed
            if not replayed:
                replayed = True
                return {"type": "http.request", "body": body, "more_body": False}
            return await receive()

        await self.app(scope, replay, send)


def _late(size: int, idle_s: float, total_s: float, wait_s: float) -> str:
    if wait_s < idle_s:
        return f"the request body was not all sent within {total_s:g} s ({size} bytes came)"
    return f"the request body stopped coming: nothing for {idle_s:g} s after {size} bytes"


def _too_large(limit: int) -> Problem:
    return Problem(413, "body-too-large", f"request bodies here are limited to {limit} bytes")
