"""Wakes event-stream readers as soon as a write commits in this process."""

from __future__ import annotations

import asyncio


class CommitSignal:
    """Writes run in worker threads; readers wait on the event loop. This bridges the two.

    Readers also wake on a timeout, which is how writes by other processes (the CLI) are seen.
    """

    def __init__(self, loop: asyncio.AbstractEventLoop):
        self._loop = loop
        self._event = asyncio.Event()

    def notify(self, *_args) -> None:
        """Safe from any thread."""
        self._loop.call_soon_threadsafe(self._fire)

    def _fire(self) -> None:
        fired, self._event = self._event, asyncio.Event()
        fired.set()

    def waiter(self) -> asyncio.Event:
        """Take this before reading, then wait on it: a commit in between is not missed."""
        return self._event


async def wait(event: asyncio.Event, timeout: float) -> None:
    try:
        await asyncio.wait_for(event.wait(), timeout)
    except TimeoutError:
        pass
