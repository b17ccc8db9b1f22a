"""Load benchmark: writes and reads from many headsets at once, and the event stream's delivery.

The load generators cost little CPU beside the server (it shares the machine's 2 cores):
Debian's ``wrk`` (C, with Lua scripts) for the closed-loop runs, a raw asyncio HTTP client
(``_http.RawClient``) for the paced writers, and httpx for the stream subscribers. Each row
gives throughput, p50/p99/max latency and the server's CPU per request (from /proc).

    .venv/bin/python bench/load.py [--seconds 15]

Runs: 20 writers PATCHing their own beacon back to back; 20 writers at 2 writes/s each, random
phase; 100 readers of GET /v1/state (full body) and of GET /v1/state with If-None-Match (304);
100 readers of GET /v1/beacons; 50 subscribers of /v1/events/stream, commit -> delivery; 500
idle subscribers (the server's CPU with no writes, and /healthz beside them); a flood of 1,100
half-sent requests (/healthz meanwhile). The subscribers share one token, so the per-token stream
cap is lifted for this server.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import random
import re
import shutil
import subprocess
import sys
import tempfile
import time
from datetime import datetime
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from _http import RawClient  # noqa: E402
from _machine import cpu_seconds, machine, table  # noqa: E402

from mrpos.backend.store import migrate  # noqa: E402
from mrpos.backend.store.engine import make_engine  # noqa: E402
from mrpos.backend.store.tokens import TokenRepository  # noqa: E402
from tests.support.server import bearer, start_server  # noqa: E402

PATCH_LUA = """
local counter = 0
local threads = {}
function setup(thread)
  thread:set("id", counter)
  counter = counter + 1
  table.insert(threads, thread)
end
function init(args)
  beacon = args[id + 1]
  n = 0
end
function request()
  n = n + 1
  local body = string.format('{"position":{"x":%d.%03d,"y":0,"z":1.0}}', n % 3, n % 1000)
  return wrk.format("PATCH", "/v1/beacons/" .. beacon, {["Content-Type"] = "application/json",
    ["Authorization"] = "Bearer TOKEN"}, body)
end
"""

GET_LUA = """
wrk.method = "GET"
wrk.headers["Authorization"] = "Bearer TOKEN"
"""


def ms(x: float) -> str:
    return f"{x * 1000:.1f} ms"


def parse_wrk(out: str) -> dict:
    def dur(s: str) -> float:
        v, unit = re.fullmatch(r"([\d.]+)(us|ms|s|m)", s).groups()
        return float(v) * {"us": 1e-6, "ms": 1e-3, "s": 1.0, "m": 60.0}[unit]

    lat = dict(re.findall(r"^\s+(50|99)%\s+(\S+)", out, re.M))
    mx = re.search(r"Latency\s+\S+\s+\S+\s+(\S+)", out)
    reqs = int(re.search(r"(\d+) requests in", out).group(1))
    errors = sum(int(x) for x in re.findall(r"(?:connect|read|write|timeout) (\d+)", out))
    non2xx = re.search(r"Non-2xx or 3xx responses: (\d+)", out)
    return {
        "p50": dur(lat["50"]),
        "p99": dur(lat["99"]),
        "max": dur(mx.group(1)),
        "requests": reqs,
        "errors": errors + (int(non2xx.group(1)) if non2xx else 0),
    }


def run_wrk(url: str, path: str, conns: int, seconds: int, lua: str, args: list[str], pid: int, tmp: Path) -> dict:
    script = tmp / f"s{random.randrange(1 << 30)}.lua"
    script.write_text(lua)
    cpu0 = cpu_seconds(pid)
    out = subprocess.run(
        [
            "wrk",
            "-t",
            str(min(conns, 20)),
            "-c",
            str(conns),
            "-d",
            f"{seconds}s",
            "--latency",
            "-s",
            str(script),
            url + path,
            "--",
            *args,
        ],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    got = parse_wrk(out)
    got["rps"] = got["requests"] / seconds
    got["cpu_ms"] = (cpu_seconds(pid) - cpu0) / max(1, got["requests"]) * 1000
    return got


async def paced_writers(url: str, token: str, beacons: list[str], rate: float, seconds: int, pid: int) -> dict:
    """Each writer PATCHes its own beacon ``rate`` times a second, starting at a random phase."""
    lat: list[float] = []
    errors = 0
    cpu0 = cpu_seconds(pid)

    async def writer(beacon: str) -> None:
        nonlocal errors
        async with RawClient(url, bearer(token)) as c:
            await asyncio.sleep(random.random() / rate)
            end = time.monotonic() + seconds
            n = 0
            while time.monotonic() < end:
                n += 1
                t0 = time.monotonic()
                move = {"position": {"x": n % 3, "y": 0, "z": 1.0}}
                status, _ = await c.request("PATCH", f"/v1/beacons/{beacon}", move)
                lat.append(time.monotonic() - t0)
                errors += status != 200
                await asyncio.sleep(max(0.0, 1 / rate - (time.monotonic() - t0)))

    await asyncio.gather(*(writer(b) for b in beacons))
    lat.sort()
    return {
        "p50": lat[len(lat) // 2],
        "p99": lat[int(len(lat) * 0.99)],
        "max": lat[-1],
        "requests": len(lat),
        "errors": errors,
        "rps": len(lat) / seconds,
        "cpu_ms": (cpu_seconds(pid) - cpu0) / len(lat) * 1000,
    }


async def stream_delivery(url: str, token: str, subscribers: int, events: int, write_url: str | None = None) -> dict:
    """Commit -> delivery to each of ``subscribers`` event-stream readers, from recorded_at; the
    writes go to ``write_url`` (another replica) when given."""
    delays: list[float] = []
    ready = asyncio.Event()
    connected = 0

    async def subscriber() -> None:
        nonlocal connected
        async with httpx.AsyncClient(base_url=url, headers=bearer(token), timeout=None) as c:
            head = (await c.get("/v1/events", params={"limit": 1})).json()["head"]
            async with c.stream("GET", "/v1/events/stream", params={"after": head}) as r:
                connected += 1
                if connected == subscribers:
                    ready.set()
                got = 0
                async for line in r.aiter_lines():
                    if line.startswith("data:"):
                        ev = json.loads(line[5:])
                        recorded = datetime.fromisoformat(
                            ev["metadata"]["recorded_at"].replace("Z", "+00:00")
                        ).timestamp()
                        delays.append(time.time() - recorded)
                        got += 1
                        if got == events:
                            return

    tasks = [asyncio.create_task(subscriber()) for _ in range(subscribers)]
    await asyncio.wait_for(ready.wait(), 60)
    await asyncio.sleep(0.5)
    async with httpx.AsyncClient(base_url=write_url or url, headers=bearer(token), timeout=30) as c:
        for i in range(events):
            await c.post(
                "/v1/beacons",
                json={"position": {"x": i % 5, "y": 0, "z": 2.0}, "rotation": {"x": 0, "y": 0, "z": 0, "w": 1}},
            )
            await asyncio.sleep(0.2)
    await asyncio.wait_for(asyncio.gather(*tasks), 60)
    delays.sort()
    return {
        "p50": delays[len(delays) // 2],
        "p99": delays[int(len(delays) * 0.99)],
        "max": delays[-1],
        "requests": len(delays),
    }


async def _healthz_probes(url: str, count: int, every_s: float) -> tuple[list[float], int]:
    """GET /healthz on fresh raw connections: seconds each took, and how many failed (2 s limit)."""
    host, port = url.removeprefix("http://").split(":")
    took, failed = [], 0
    for _ in range(count):
        started = time.perf_counter()
        try:
            reader, writer = await asyncio.wait_for(asyncio.open_connection(host, int(port)), 2)
            writer.write(b"GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")
            answer = await asyncio.wait_for(reader.read(), 2)
            writer.close()
            if b" 200 " not in answer.split(b"\r\n", 1)[0]:
                raise OSError(answer[:60])
            took.append(time.perf_counter() - started)
        except (OSError, TimeoutError):
            failed += 1
        await asyncio.sleep(every_s)
    return sorted(took), failed


async def idle_subscribers(url: str, token: str, subscribers: int, seconds: int, pid: int) -> dict:
    """``subscribers`` open event streams and no writes: the server's CPU, and /healthz meanwhile."""
    host, port = url.removeprefix("http://").split(":")
    held = []
    for _ in range(subscribers):
        reader, writer = await asyncio.open_connection(host, int(port))
        writer.write(f"GET /v1/events/stream HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer {token}\r\n\r\n".encode())
        await reader.readuntil(b"\r\n\r\n")
        held.append(writer)
    await asyncio.sleep(2)
    cpu0, t0 = cpu_seconds(pid), time.monotonic()
    await asyncio.sleep(seconds)
    share = (cpu_seconds(pid) - cpu0) / (time.monotonic() - t0)
    took, failed = await _healthz_probes(url, 200, 0.01)
    for w in held:
        w.close()
    return {
        "p50": took[len(took) // 2],
        "p99": took[int(len(took) * 0.99) - 1],
        "max": took[-1],
        "errors": failed,
        "cpu_share": share,
    }


async def half_sent_flood(url: str, connections: int, seconds: int) -> dict:
    """``connections`` requests whose headers never end, opened at once; /healthz meanwhile."""
    host, port = url.removeprefix("http://").split(":")
    probes = asyncio.create_task(_healthz_probes(url, int(seconds / 0.05), 0.05))
    held = []
    for _ in range(connections):
        try:
            _, writer = await asyncio.wait_for(asyncio.open_connection(host, int(port)), 30)
        except (OSError, TimeoutError):
            continue
        writer.write(b"GET /healthz HTTP/1.1\r\nHost: x\r\n")
        held.append(writer)
    took, failed = await probes
    for w in held:
        w.close()
    return {"p50": took[len(took) // 2], "p99": took[int(len(took) * 0.99) - 1], "max": took[-1], "errors": failed}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=int, default=15)
    ap.add_argument("--streams-only", action="store_true", help="only the event-stream and flood rows (no wrk)")
    args = ap.parse_args()
    if not args.streams_only and not shutil.which("wrk"):
        sys.exit("bench/load.py needs Debian's wrk (apt-get install wrk)")
    tmp = Path(tempfile.mkdtemp())
    db = tmp / "load.db"
    migrate.upgrade(db)
    token = TokenRepository(make_engine(db)).create("load", "admin")
    server = start_server(db, extra_env={"MRPOS_PRELOAD_MODELS": "false", "MRPOS_MAX_STREAMS_PER_TOKEN": "1000"})
    pid = server.process.pid
    rows = [("run", "requests/s", "p50", "p99", "max", "errors", "server CPU/request")]
    try:
        with httpx.Client(base_url=server.url, headers=bearer(token), timeout=30) as c:
            label = c.post("/v1/labels", json={"name": "desk", "position": {"x": 2, "y": 0.7, "z": 3}}).json()
            beacons = [
                c.post("/v1/beacons", json={"position": {"x": i / 10, "y": 0, "z": 1}, "label_id": label["id"]}).json()[
                    "id"
                ]
                for i in range(50)
            ]
            tag = c.get("/v1/state").headers["ETag"]

        def add(name: str, r: dict) -> None:
            cpu = (
                f"{r['cpu_ms']:.2f} ms"
                if "cpu_ms" in r
                else f"{r['cpu_share']:.1%} of a core"
                if "cpu_share" in r
                else "-"
            )
            rows.append(
                (
                    name,
                    f"{r['rps']:.0f}" if "rps" in r else "-",
                    ms(r["p50"]),
                    ms(r["p99"]),
                    ms(r["max"]),
                    str(r.get("errors", 0)),
                    cpu,
                )
            )
            print(f"  {name}: done", flush=True)

        if not args.streams_only:
            add(
                "20 writers, PATCH own beacon, closed loop",
                run_wrk(
                    server.url,
                    "/v1/beacons",
                    20,
                    args.seconds,
                    PATCH_LUA.replace("TOKEN", token),
                    beacons[:20],
                    pid,
                    tmp,
                ),
            )
            add(
                "20 writers, 2 writes/s each, random phase",
                asyncio.run(paced_writers(server.url, token, beacons[20:40], 2.0, args.seconds, pid)),
            )
            add(
                "100 readers, GET /v1/state (50 beacons)",
                run_wrk(server.url, "/v1/state", 100, args.seconds, GET_LUA.replace("TOKEN", token), [], pid, tmp),
            )
            add(
                "100 readers, GET /v1/state, If-None-Match (304)",
                run_wrk(
                    server.url,
                    "/v1/state",
                    100,
                    args.seconds,
                    GET_LUA.replace("TOKEN", token) + f"wrk.headers['If-None-Match'] = '{tag}'\n",
                    [],
                    pid,
                    tmp,
                ),
            )
            add(
                "100 readers, GET /v1/beacons",
                run_wrk(server.url, "/v1/beacons", 100, args.seconds, GET_LUA.replace("TOKEN", token), [], pid, tmp),
            )
        add("50 stream subscribers, commit -> delivery", asyncio.run(stream_delivery(server.url, token, 50, 20)))
        add(
            "500 idle stream subscribers: GET /healthz (server CPU idle)",
            asyncio.run(idle_subscribers(server.url, token, 500, args.seconds, pid)),
        )
        add(
            "1,100 half-sent requests: GET /healthz meanwhile",
            asyncio.run(half_sent_flood(server.url, 1100, args.seconds)),
        )
    finally:
        server.process.terminate()
        server.process.wait(10)
    print(
        table(
            rows, f"load benchmark — {machine()}; the load generators run on the same 2 cores; {args.seconds} s a run"
        )
    )


if __name__ == "__main__":
    main()
