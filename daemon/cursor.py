"""The daemon's place in the event stream, and the navigations it already sent, kept on disk.

A navigation id is written here *before* its goal is sent: after a crash the daemon would rather
miss a goal (the user can say Go again) than drive the robot twice.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

KEEP_HANDLED = 200  # navigation ids remembered; older ones are long past their stream position


class Cursor:
    def __init__(self, path: Path):
        self.path = path
        self.seq: int | None = None
        self.handled: list[str] = []
        if path.exists():
            data = json.loads(path.read_text())
            self.seq, self.handled = data.get("seq"), data.get("handled", [])

    def _save(self) -> None:
        tmp = self.path.with_suffix(self.path.suffix + ".tmp")
        tmp.write_text(json.dumps({"seq": self.seq, "handled": self.handled[-KEEP_HANDLED:]}))
        os.replace(tmp, self.path)  # atomic: a crash leaves the old cursor or the new, never half

    def reset(self, seq: int) -> None:
        """Start over at ``seq``: a first start, or a backend whose log is shorter than our position."""
        self.seq, self.handled = seq, []
        self._save()

    def advance(self, seq: int) -> None:
        if self.seq is None or seq > self.seq:
            self.seq = seq
            self._save()

    def mark_handled(self, navigation_id: str) -> None:
        self.handled.append(navigation_id)
        self._save()

    def was_handled(self, navigation_id: str) -> bool:
        return navigation_id in self.handled
