"""Request body size limit, enforced before the app reads a byte of an oversized body."""

from __future__ import annotations

import json
from fnmatch import fnmatchcase

from starlette.types import ASGIApp, Message, Receive, Scope, Send


class BodySizeLimit:
    """Buffers request bodies up to ``limit`` bytes and answers 413 past that.

    ``overrides`` maps path prefixes (or globs, with ``*``) to their own limits: uploads of audio
    and robots' maps need more than JSON commands.
    """

    def __init__(self, app: ASGIApp, limit: int, overrides: dict[str, int] | None = None):
        self.app, self.limit, self.overrides = app, limit, overrides or {}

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
            await _too_large(send, limit)
            return
        chunks, size, more = [], 0, True
        while more:
            message = await receive()
            if message["type"] == "http.disconnect":
                return
            chunk = message.get("body", b"")
            size += len(chunk)
            if size > limit:
                await _too_large(send, limit)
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


async def _too_large(send: Send, limit: int) -> None:
    body = json.dumps(
        {
            "type": "urn:mrpos:problem:body-too-large",
            "title": "Content Too Large",
            "status": 413,
            "detail": f"request bodies here are limited to {limit} bytes",
        }
    ).encode()
    await send(
        {
            "type": "http.response.start",
            "status": 413,
            "headers": [(b"content-type", b"application/problem+json"), (b"content-length", str(len(body)).encode())],
        }
    )
    await send({"type": "http.response.body", "body": body})
