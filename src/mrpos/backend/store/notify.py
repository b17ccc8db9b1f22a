"""Commit notifications across processes on PostgreSQL: every write transaction sends NOTIFY on
one channel (delivered at commit, never for a rollback), and each server LISTENs on a connection
of its own, so its event-stream followers wake on any replica's commit without polling."""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable

import psycopg

CHANNEL = "mrpos_events"

log = logging.getLogger("mrpos.store")


def libpq_url(url: str) -> str:
    """SQLAlchemy's postgresql+psycopg:// URL as libpq reads it."""
    return "postgresql://" + url.split("://", 1)[1]


class CommitListener:
    """Calls ``on_commit()`` (from its own thread) after every commit on the database by another
    store than ``own_origin``, and once after each (re)connection, since commits made while it was
    away were not heard. Notifications are ``<origin>:<last seq>``."""

    def __init__(self, url: str, on_commit: Callable[[], None], own_origin: str = "", retry_s: float = 1.0):
        self._url, self._on_commit, self._retry_s = libpq_url(url), on_commit, retry_s
        self._own = f"{own_origin}:" if own_origin else None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="mrpos-listen", daemon=True)

    def start(self) -> None:
        self._thread.start()

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)

    def _run(self) -> None:
        while not self._stop.is_set():
            try:
                with psycopg.connect(self._url, autocommit=True) as conn:
                    conn.execute(f"LISTEN {CHANNEL}")
                    self._on_commit()
                    while not self._stop.is_set():
                        # wakes at least every second to notice close(); a burst of commits is one call
                        heard = conn.notifies(timeout=1.0, stop_after=64)
                        if any(self._own is None or not n.payload.startswith(self._own) for n in heard):
                            self._on_commit()
            except psycopg.Error as exc:
                log.warning("listening for commits failed (%s); retrying", exc)
                self._stop.wait(self._retry_s)
