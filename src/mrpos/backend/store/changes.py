"""Has anyone committed to this database since I last looked? Answered without a query.

The hot reads (every headset's poll of the room, every request's token check) give the same
answer until somebody commits. SQLite counts commits for us: ``PRAGMA data_version`` on a
connection changes whenever *another* connection has committed — this process's writers, the
``mrpos`` CLI revoking a token, a second server on the same file — and costs microseconds. A
connection kept only for asking it never writes, so every commit counts.

PostgreSQL has no such counter; there ``ChangeCounter.open`` gives None and callers ask the
database every time.
"""

from __future__ import annotations

import sqlite3
import threading
from pathlib import Path


class ChangeCounter:
    def __init__(self, path: Path | str):
        self._path = str(path)
        self._conn: sqlite3.Connection | None = None  # opened at first use: opening creates the file
        self._lock = threading.Lock()

    def now(self) -> int:
        """A number that differs from every earlier one once any commit has landed since."""
        with self._lock:
            if self._conn is None:
                self._conn = sqlite3.connect(self._path, check_same_thread=False, isolation_level=None)
            return int(self._conn.execute("PRAGMA data_version").fetchone()[0])

    def close(self) -> None:
        with self._lock:
            if self._conn is not None:
                self._conn.close()
                self._conn = None


class Memo:
    """Answers remembered while the database is unchanged; forgotten at the next commit.

    ``mark`` must be read *before* the answer is computed, so an answer is never filed under a
    mark older than the data it saw would justify: a commit racing the computation changes the
    counter, and the next caller computes afresh.
    """

    def __init__(self, counter: ChangeCounter | None, max_entries: int = 4096):
        self._counter = counter
        self._max = max_entries
        self._lock = threading.Lock()
        self._mark: int | None = None
        self._entries: dict[object, object] = {}

    def mark(self) -> int | None:
        return self._counter.now() if self._counter is not None else None

    def get(self, mark: int | None, key: object) -> object | None:
        if mark is None:
            return None
        with self._lock:
            return self._entries.get(key) if mark == self._mark else None

    def put(self, mark: int | None, key: object, value: object) -> None:
        if mark is None:
            return
        with self._lock:
            if mark != self._mark:
                if self._mark is not None and mark < self._mark:
                    return  # computed before a commit another caller has already seen
                self._mark, self._entries = mark, {}
            if len(self._entries) < self._max:
                self._entries[key] = value
