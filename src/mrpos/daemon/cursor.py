"""The daemon's place in the event stream, and the navigations it already sent, kept on disk.

A navigation id is written here *before* its goal is sent: after a crash the daemon would rather
miss a goal (the user can say Go again) than drive the robot twice. The goal the robot is driving
(``running``: the navigation and the robot's own reference to its goal) is written when the robot
takes it and cleared when it ends, so that a restarted daemon can follow it to its end.
"""

from __future__ import annotations

import json
import os
import threading
from pathlib import Path
from typing import Any

KEEP_HANDLED = 200  # navigation ids remembered; older ones are long past their stream position


class Cursor:
    def __init__(self, path: Path):
        self.path = path
        self.seq: int | None = None
        self.log: str | None = None  # the backend's log the seq is of (None: a cursor from before logs had ids)
        self.handled: list[str] = []
        self.running: dict[str, Any] | None = None  # {"navigation_id": ..., "goal": the navigator's reference}
        self._lock = threading.Lock()  # the event thread and the robot's callbacks both write it
        if path.exists():
            data = json.loads(path.read_text())
            self.seq, self.handled, self.running = data.get("seq"), data.get("handled", []), data.get("running")
            self.log = data.get("log")

    def _save(self) -> None:
        with self._lock:
            tmp = self.path.with_suffix(self.path.suffix + ".tmp")
            body = {"log": self.log, "seq": self.seq, "handled": self.handled[-KEEP_HANDLED:], "running": self.running}
            tmp.write_text(json.dumps(body))
            os.replace(tmp, self.path)  # atomic: a crash leaves the old cursor or the new, never half

    def drive(self, navigation_id: str, goal: dict[str, Any]) -> None:
        """The robot took ``navigation_id``'s goal (``goal``: how the navigator finds it again)."""
        self.running = {"navigation_id": navigation_id, "goal": goal}
        self._save()

    def ended(self, navigation_id: str) -> None:
        if self.running is not None and self.running["navigation_id"] == navigation_id:
            self.running = None
            self._save()

    def reset(self, seq: int, log: str | None = None) -> None:
        """Start over at ``seq`` of ``log``: a first start, or a backend that holds another log."""
        self.seq, self.handled, self.log = seq, [], log
        self._save()

    def learn_log(self, log: str) -> None:
        """A cursor kept before logs had ids is of the backend's ``log`` (of_another_log said so):
        it keeps its place and the navigations it handled, and now names its log."""
        self.log = log
        self._save()

    def of_another_log(self, log: str | None, head: int) -> bool:
        """Whether this cursor cannot be followed on the backend's ``log`` (whose last event is
        ``head``; None: a backend that names no log)."""
        if self.seq is None:
            return True
        if self.log is None or log is None:  # one side unnamed: only a seq past the end tells
            return self.seq > head
        return self.log != log

    def advance(self, seq: int) -> None:
        if self.seq is None or seq > self.seq:
            self.seq = seq
            self._save()

    def mark_handled(self, navigation_id: str) -> None:
        self.handled.append(navigation_id)
        self._save()

    def was_handled(self, navigation_id: str) -> bool:
        return navigation_id in self.handled
