"""Browser client benchmark: end of speech -> beacon drawn in the page, page load time, a robot's
400 x 400 map drawn after it arrives, and the frame time while orbiting 50 beacons.

Starts ``mrpos demo --no-robot`` (models loaded, the paper's room) serving the test build (the
production page with the hooks the specs read, window.mrpos; the XR emulator loads only with
?emulate-xr, which the specs never ask for),
then drives Debian's Chromium over every shared Add command: the recording is the microphone,
the mouse follows the command's pointer trace. The first two commands are warm-up. Then the
scene: maps PUT through the API as a robot's daemon would (admin token), and mouse drags through
OrbitControls while the page's frames are timed.

Run: .venv/bin/python bench/web_client.py [--only latency|scene]
"""

from __future__ import annotations

import argparse
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from _machine import machine  # noqa: E402

from tests.support.corpus import SPEECH  # noqa: E402
from tests.support.server import free_port  # noqa: E402

WEB = ROOT / "clients" / "web"


SPECS = {"latency": "perf/latency.perf.ts", "scene": "perf/scene.perf.ts"}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", choices=sorted(SPECS), help="run one of the two specs (default: both)")
    args = ap.parse_args()
    specs = [SPECS[args.only]] if args.only else list(SPECS.values())
    subprocess.run(["npm", "run", "--silent", "build:test"], cwd=WEB, check=True)
    tmp = Path(tempfile.mkdtemp())
    port = free_port()
    log = open(tmp / "demo.log", "w+")
    demo = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "mrpos.backend.cli",
            "--db",
            str(tmp / "bench.db"),
            "demo",
            "--no-robot",
            "--port",
            str(port),
            "--log-level",
            "warning",
        ],
        cwd=ROOT,
        env={**os.environ, "MRPOS_WEB_DIR": str(WEB / "dist-test")},
        stdout=log,
        stderr=subprocess.STDOUT,
    )
    try:
        deadline = time.monotonic() + 120
        token = None

        def up() -> bool:  # the token is printed before the models have loaded and the port opens
            try:
                return httpx.get(f"http://127.0.0.1:{port}/healthz", timeout=2).status_code == 200
            except httpx.HTTPError:
                return False

        admin = None
        while token is None or not up():
            if time.monotonic() > deadline or demo.poll() is not None:
                sys.exit(open(tmp / "demo.log").read())
            printed = open(tmp / "demo.log").read()
            m = re.search(r"#token=(\S+)", printed)
            token = m.group(1) if m else None
            a = re.search(r"admin\s+token (\S+)", printed)
            admin = a.group(1) if a else None
            time.sleep(0.3)
        env = {
            **os.environ,
            "MRPOS_URL": f"http://127.0.0.1:{port}",
            "MRPOS_TOKEN": token,
            "MRPOS_SPEECH": str(SPEECH),
            "MRPOS_OUT": str(tmp / "out"),
            "MRPOS_ADMIN_TOKEN": admin or "",
        }
        r = subprocess.run(
            [
                "npx",
                "vitest",
                "run",
                "--config",
                "vitest.perf.config.ts",
                "--silent=false",
                *specs,
            ],
            cwd=WEB,
            env=env,
            capture_output=True,
            text=True,
        )
        chromium = subprocess.run(["chromium", "--version"], capture_output=True, text=True).stdout.split()[1]
        print(f"web client benchmark — {machine()}, Chromium {chromium} (its start-up is not in any figure)")
        if r.returncode != 0:
            print(r.stdout[-4000:] + r.stderr[-2000:])
        # the perf specs print a title line and a markdown table each (the scene a line after it)
        keep = [ln for ln in r.stdout.splitlines() if ln.startswith(("|", "web client (", "scene (", "orbit: "))]
        print("\n".join(keep))
    finally:
        demo.send_signal(signal.SIGINT)
        demo.wait(30)


if __name__ == "__main__":
    main()
