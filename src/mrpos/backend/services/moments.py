"""Moments of one conversation, held in memory: the latest per token, until it expires.

An open question and a command's draft are both such moments. Neither is history, so neither is
recorded: a server that restarts, or a replica that did not hold one, acts as if it had expired.
A new one replaces the token's earlier one (its person went on talking).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Generic, Protocol, TypeVar


class Moment(Protocol):
    @property
    def id(self) -> str: ...

    @property
    def expires(self) -> float: ...  # on the holder's clock


M = TypeVar("M", bound=Moment)


class Latest(Generic[M]):
    def __init__(self, ttl_s: float, clock: Callable[[], float] = time.monotonic):
        self.ttl_s, self.clock = ttl_s, clock
        self._lock = threading.Lock()
        self._by_actor: dict[str, M] = {}

    def expiry(self) -> float:
        """When a moment held now expires."""
        return self.clock() + self.ttl_s

    def seconds_left(self, moment: M) -> float:
        return max(0.0, moment.expires - self.clock())

    def hold(self, actor: str, moment: M) -> M:
        with self._lock:
            self._by_actor[actor] = moment
        return moment

    def get(self, actor: str) -> M | None:
        """``actor``'s moment, unless it expired (it is then held no longer)."""
        with self._lock:
            m = self._by_actor.get(actor)
            if m is not None and m.expires <= self.clock():
                del self._by_actor[actor]
                return None
            return m

    def release(self, actor: str, moment: M) -> None:
        """Holds ``moment`` no longer, unless a newer one already replaced it."""
        with self._lock:
            if self._by_actor.get(actor) is moment:
                del self._by_actor[actor]
