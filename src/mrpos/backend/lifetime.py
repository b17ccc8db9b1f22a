"""A child process's lifetime bound to its parent's: nothing the system starts outlives it."""

from __future__ import annotations

import signal
import sys

PR_SET_PDEATHSIG = 1  # prctl(2)


def die_with_parent() -> None:
    """In the child, before it runs (``preexec_fn``): the kernel sends it SIGTERM when the parent
    dies, however it dies (kill -9 included), where a ``finally`` would never run (Linux only).
    The kernel means the thread that started the child: start it from one that lives as long as
    the child should (every caller here starts it from the main thread)."""
    if sys.platform.startswith("linux"):
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
