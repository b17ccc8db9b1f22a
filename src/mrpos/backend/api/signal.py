"""Wakes event-stream readers as soon as a write commits in this process, and hands them the
events themselves: one commit, fifty subscribers, no fifty reads of the same rows."""

from __future__ import annotations

import asyncio
import json
from collections import OrderedDict
from itertools import pairwise

from starlette.concurrency import run_in_threadpool

from ..domain.events import RecordedEvent
from ..store import recorder
from ..store.changes import ChangeCounter
from ..store.event_store import EventStore

# How many recent events are kept for subscribers that are up to date; one further behind
# reads the log, as a reconnecting client does.
RECENT = 2000


class CommitSignal:
    """Writes run in worker threads; readers wait on the event loop. This bridges the two.

    Commits by other processes come from one watcher per server (PostgreSQL's LISTEN/NOTIFY, or
    SQLite's ``PRAGMA data_version`` looked at twice a second), never from each reader polling.
    """

    def __init__(self, loop: asyncio.AbstractEventLoop):
        self._loop = loop
        self._event = asyncio.Event()
        self._recent: OrderedDict[int, tuple[RecordedEvent, str]] = OrderedDict()
        self.elsewhere = 0  # commits heard of from other processes: readers must read the log

    def notify_elsewhere(self) -> None:
        """Safe from any thread."""
        self._loop.call_soon_threadsafe(self._fire_elsewhere)

    def _fire_elsewhere(self) -> None:
        self.elsewhere += 1
        self._fire([])

    def notify(self, events: list[RecordedEvent] | None = None, *_args: object) -> None:
        """Safe from any thread."""
        self._loop.call_soon_threadsafe(self._fire, list(events or []))

    def _fire(self, events: list[RecordedEvent]) -> None:
        for ev in events:
            self._recent[ev.seq] = (ev, json.dumps(ev.as_dict()))
        if events and any(a > b for a, b in pairwise(self._recent)):
            # two writers' notifications crossed: keep seq order
            self._recent = OrderedDict(sorted(self._recent.items()))
        while len(self._recent) > RECENT:
            self._recent.popitem(last=False)
        fired, self._event = self._event, asyncio.Event()
        fired.set()

    def waiter(self) -> asyncio.Event:
        """Take this before reading, then wait on it: a commit in between is not missed."""
        return self._event

    def since(self, cursor: int) -> list[tuple[RecordedEvent, str]] | None:
        """The events after ``cursor`` this process committed, each with its JSON, in order;
        None when they do not follow on from ``cursor`` (read the log instead)."""
        out = []
        seq = cursor + 1
        while seq in self._recent:
            out.append(self._recent[seq])
            seq += 1
        if not out and self._recent and next(reversed(self._recent)) > cursor:
            return None  # there are later events, but not the next one
        return out


class ElsewhereReader:
    """On a commit by another process (PostgreSQL's NOTIFY, or SQLite's commit counter moving),
    reads the new events once, here, and hands them to the signal like this process's own: fifty
    followers, one read. When that read fails or there is too much to hold, the followers are told
    to read the log themselves. A commit with no events (a token revoked) still wakes them: each
    re-checks its token at every wake-up."""

    def __init__(self, store: EventStore, signal: CommitSignal, batch: int = 500):
        self.store, self.signal, self.batch = store, signal, batch
        self._cursor: int | None = None

    def __call__(self) -> None:
        fresh: list[RecordedEvent] | None = None  # None: the followers read the log themselves
        try:
            with self.store.read() as tx:
                if self._cursor is None:  # the first call, or after a miss: start from the head
                    self._cursor = recorder.head(tx.conn)
                else:
                    fresh = recorder.read(tx.conn, after=self._cursor, limit=self.batch)
        except Exception:  # the database away for a moment: the followers' own reads catch up
            self._cursor = None
        if fresh is None or len(fresh) == self.batch:  # nothing read, or more than one read should hold
            if fresh is not None:
                self._cursor = None
            self.signal.notify_elsewhere()
        else:
            if fresh:
                self._cursor = fresh[-1].seq
            self.signal.notify(fresh)


async def watch_sqlite(changes: ChangeCounter, reader: ElsewhereReader, every_s: float) -> None:
    """The one place a SQLite server looks for other processes' commits (the CLI's, a second
    server's): the commit counter costs microseconds, so it is read here on the loop, and only a
    change costs a read of the log, in a worker thread. This process's own commits move the
    counter too; the reader then finds what the signal already holds."""
    seen = changes.now()
    await run_in_threadpool(reader)  # its cursor starts at the head
    while True:
        await asyncio.sleep(every_s)
        now = changes.now()
        if now != seen:
            seen = now
            await run_in_threadpool(reader)


async def wait(event: asyncio.Event, timeout: float | None) -> bool:
    """True when ``event`` fired, False when ``timeout`` (None: no limit) passed first."""
    try:
        await asyncio.wait_for(event.wait(), timeout)
        return True
    except TimeoutError:
        return False
