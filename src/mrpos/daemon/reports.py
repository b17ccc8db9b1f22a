"""The daemon's navigation reports, sent in the order they were made by a thread of their own.

Reports come from the ROS executor's callbacks (goal responses, feedback, results). Sent from
there, an HTTP round trip to a slow or restarting backend (retries included: seconds) would hold
the callback and starve TF and the action client; queued, the callback returns at once and one
sender keeps their order (a route's last stop before its success).
"""

from __future__ import annotations

import logging
import queue
import threading
import time
from collections.abc import Callable
from typing import Any

from mrpos.backend.domain.state import NavigationStatus

log = logging.getLogger("mrpos.daemon")

Send = Callable[[str, NavigationStatus, dict[str, Any]], None]


class Reports:
    def __init__(self, send: Send):
        self._send = send
        self._queue: queue.Queue[tuple[str, NavigationStatus, dict[str, Any]] | None] = queue.Queue()
        self._idle = threading.Condition()
        self._pending = 0
        self._thread = threading.Thread(target=self._run, name="mrpos-reports", daemon=True)
        self._thread.start()

    def __call__(self, navigation_id: str, status: NavigationStatus, **details: Any) -> None:
        with self._idle:
            self._pending += 1
        self._queue.put((navigation_id, status, details))

    def _run(self) -> None:
        while (item := self._queue.get()) is not None:
            try:
                self._send(*item)
            except Exception as exc:  # a lost report must not stop the ones after it
                log.warning("could not report %s for navigation %s: %s", item[1], item[0], exc)
            with self._idle:
                self._pending -= 1
                self._idle.notify_all()

    def flush(self, timeout_s: float) -> bool:
        """Wait until every report made so far was sent (or failed); False if time ran out."""
        deadline = time.monotonic() + timeout_s
        with self._idle:
            while self._pending:
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                self._idle.wait(left)
        return True

    def close(self, timeout_s: float) -> None:
        """Send what is queued (within ``timeout_s``), then stop the sender."""
        if not self.flush(timeout_s):
            log.warning("%d navigation reports not sent before shutdown", self._pending)
        self._queue.put(None)
        self._thread.join(1.0)
