"""A minimal HTTP/1.1 keep-alive client on asyncio streams, for load generators.

httpx spent about twice the server's CPU per request and measured its own queueing; this one
writes a request, reads the status line, the headers and a Content-Length body, and nothing else
(no chunked bodies, no redirects, no TLS).
"""

from __future__ import annotations

import asyncio
import json
from urllib.parse import urlsplit


class RawClient:
    def __init__(self, url: str, headers: dict[str, str]):
        u = urlsplit(url)
        self.host, self.port = u.hostname or "127.0.0.1", u.port or 80
        self._headers = "".join(f"{k}: {v}\r\n" for k, v in {"Host": u.netloc, **headers}.items())
        self._reader: asyncio.StreamReader | None = None
        self._writer: asyncio.StreamWriter | None = None

    async def __aenter__(self) -> RawClient:
        self._reader, self._writer = await asyncio.open_connection(self.host, self.port)
        return self

    async def __aexit__(self, *_exc) -> None:
        if self._writer is not None:
            self._writer.close()

    async def request(self, method: str, path: str, body: object | None = None) -> tuple[int, bytes]:
        assert self._reader is not None and self._writer is not None, "use `async with`"
        data = json.dumps(body).encode() if body is not None else b""
        extra = f"Content-Type: application/json\r\nContent-Length: {len(data)}\r\n" if body is not None else ""
        self._writer.write(f"{method} {path} HTTP/1.1\r\n{self._headers}{extra}\r\n".encode() + data)
        head = await self._reader.readuntil(b"\r\n\r\n")
        lines = head.decode("latin-1").split("\r\n")
        status = int(lines[0].split()[1])
        length = 0
        for line in lines[1:]:
            name, _, value = line.partition(":")
            if name.strip().lower() == "content-length":
                length = int(value)
        return status, await self._reader.readexactly(length)
