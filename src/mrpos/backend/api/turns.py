"""Speech requests take turns: the models hear one command at a time (they use the machine's
cores), and when several clients wait, each token's next command is taken in turn, so one
client's burst of uploads cannot keep another's "go" waiting behind it. Each token may have a few
commands in progress (from the moment its headers arrive, before the upload is read) and the
server a bounded queue; past either, a 429 or 503 problem says when to retry."""

from __future__ import annotations

import asyncio
from collections import OrderedDict, deque
from collections.abc import Callable
from typing import TypeVar

from starlette.concurrency import run_in_threadpool

from .holdings import Holdings
from .problems import Problem

T = TypeVar("T")


class SpeechTurns:
    def __init__(self, per_token: int = 4, total: int = 32, at_once: int = 1):
        self.per_token, self.total, self.at_once = per_token, total, at_once
        self._held = Holdings()
        self._waiting: OrderedDict[str, deque[asyncio.Future[None]]] = OrderedDict()
        self._served: dict[str, int] = {}  # when each token last had a turn, in turns handed out
        self._turns = 0
        self._running = 0

    def admit(self, who: str) -> Callable[[], None]:
        """A place for one of ``who``'s commands, from its headers to its answer; the callable gives it back."""
        held = self._held.of(who)
        if held >= self.per_token:
            raise Problem(
                429,
                "too-many-commands",
                f"this token has {held} spoken commands in progress, the most it may; wait for an answer",
                headers={"Retry-After": "1"},
            )
        if self._held.total() >= self.total:
            raise Problem(
                503,
                "speech-queue-full",
                f"{self.total} spoken commands are waiting to be heard; try again shortly",
                headers={"Retry-After": "2"},
            )
        return self._held.take(who)

    async def run(self, who: str, work: Callable[[], T]) -> T:
        """``work`` in a worker thread once it is ``who``'s turn."""
        turn: asyncio.Future[None] = asyncio.get_running_loop().create_future()
        self._waiting.setdefault(who, deque()).append(turn)
        self._next()
        try:
            await turn
        except asyncio.CancelledError:
            if turn.done() and not turn.cancelled():  # granted as it was cancelled: pass it on
                self._running -= 1
                self._next()
            raise
        try:
            return await run_in_threadpool(work)
        finally:
            self._running -= 1
            self._next()

    def _next(self) -> None:
        while self._running < self.at_once and self._waiting:
            # the token served longest ago (one never served first), then the one waiting longest
            who = min(self._waiting, key=lambda w: self._served.get(w, -1))
            queue = self._waiting[who]
            turn = queue.popleft()
            if not queue:
                del self._waiting[who]
            if not turn.cancelled():
                turn.set_result(None)
                self._running += 1
                self._turns += 1
                self._served[who] = self._turns
                if len(self._served) > 4 * self.total:  # forget tokens long quiet
                    for quiet in sorted(self._served, key=self._served.__getitem__)[: self.total]:
                        del self._served[quiet]
