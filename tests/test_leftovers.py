"""Tests and benches leave nothing running, even when they are killed outright (no teardown,
no ``finally``): the servers they start die with them."""

import os
import signal
import subprocess
import sys
import textwrap
import time

from tests.support.corpus import REPO

PARENT = textwrap.dedent(
    """
    import sys, time
    from tests.support.server import start_server
    server = start_server(sys.argv[1], extra_env={"MRPOS_PRELOAD_MODELS": "false"})
    print(server.process.pid, flush=True)
    time.sleep(600)
    """
)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # a zombie is gone but for its exit status, which only its (dead) parent would have read
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:  # reaped between the two looks
        return False


def test_a_server_dies_with_the_bench_that_started_it_killed_outright(tmp_path):
    parent = subprocess.Popen(
        [sys.executable, "-c", PARENT, str(tmp_path / "bench.db")], cwd=REPO, stdout=subprocess.PIPE, text=True
    )
    pid = None
    try:
        assert parent.stdout is not None
        pid = int(parent.stdout.readline())
        assert _alive(pid)
        parent.send_signal(signal.SIGKILL)
        parent.wait(10)
        deadline = time.monotonic() + 15
        while _alive(pid) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not _alive(pid), "the server outlived the process that started it"
    finally:
        parent.kill()
        if pid is not None and _alive(pid):
            os.kill(pid, signal.SIGKILL)  # a failed run still leaves nothing behind
