"""Reads of the whole room, serialised once per event sequence number, with ETag and 304.

``GET /v1/state`` and ``GET /v1/beacons`` are what every headset polls or reloads; between
two writes their answer cannot change, so it is built once per head seq and sent as bytes. The
ETag is the head seq: a client that sends it back as If-None-Match gets 304 and no body.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import cast

from fastapi import Request, Response

from ..store import recorder
from ..store.changes import ChangeCounter, Memo
from ..store.event_store import EventStore, Tx


class Snapshots:
    def __init__(self, changes: ChangeCounter | None = None) -> None:
        self._lock = threading.Lock()
        self._cache: dict[str, tuple[int, bytes]] = {}
        self._unchanged = Memo(changes)

    def get(self, store: EventStore, name: str, build: Callable[[Tx, int], bytes]) -> tuple[int, bytes]:
        """(head seq, body) of ``name`` as of now; ``build`` runs only when a write came between."""
        mark = self._unchanged.mark()
        known = self._unchanged.get(mark, name)
        if known is not None:
            return cast(tuple[int, bytes], known)
        with store.read() as tx:
            head = recorder.head(tx.conn)
            with self._lock:
                hit = self._cache.get(name)
            if hit is not None and hit[0] == head:
                self._unchanged.put(mark, name, hit)
                return hit
            body = build(tx, head)  # inside the same read transaction: the body is of exactly `head`
        with self._lock:
            self._cache[name] = (head, body)
        self._unchanged.put(mark, name, (head, body))
        return head, body


def log_tag(log_id: str, seq: int, variant: str = "") -> str:
    """The ETag of a read as of ``seq`` of log ``log_id``: a seq alone would match the same seq of
    a database made anew, and a client would keep its copy of another log's state."""
    return f'"{log_id[:12]}.{seq}{variant}"'


def conditional(request: Request, tag: str, body: bytes) -> Response:
    """200 with the body and its ETag, or 304 when the client already has this version."""
    headers = {"ETag": tag, "Cache-Control": "no-cache"}
    sent = request.headers.get("if-none-match", "")
    if tag in (t.strip() for t in sent.split(",")) or sent.strip() == "*":
        return Response(status_code=304, headers=headers)
    return Response(body, media_type="application/json", headers=headers)
