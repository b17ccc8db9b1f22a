"""SQLite and PostgreSQL side by side: durable appends (one writer, 20 concurrent writers), the
rebuild of 100k events, and served: GET /v1/state under 100 readers (one SQLite server; two
PostgreSQL replicas, the readers split between them) and commit -> event-stream delivery (on
PostgreSQL, to followers of the replica that did not take the write). PostgreSQL runs from a
cluster initdb'd in a temp dir (fsync on), on this machine's cores like everything else.

Run: .venv/bin/python bench/backends.py [--events 100000] [--seconds 10] (needs Debian's wrk)
"""

from __future__ import annotations

import argparse
import asyncio
import statistics
import sys
import tempfile
import threading
import time
import uuid
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from _machine import machine, table  # noqa: E402
from event_store import ACTOR, fill_log, rebuild_seconds  # noqa: E402
from load import GET_LUA, ms, run_wrk, stream_delivery  # noqa: E402

from mrpos.backend.domain import decisions  # noqa: E402
from mrpos.backend.domain.geometry import IDENTITY, Vec3  # noqa: E402
from mrpos.backend.store import migrate  # noqa: E402
from mrpos.backend.store.engine import make_engine  # noqa: E402
from mrpos.backend.store.event_store import EventStore  # noqa: E402
from mrpos.backend.store.tokens import TokenRepository  # noqa: E402
from tests.support.postgres import Cluster  # noqa: E402
from tests.support.server import start_server  # noqa: E402

WARMUP = 20


def pct(xs: list[float], p: int) -> float:
    return statistics.quantiles(xs, n=100, method="inclusive")[p - 1]


def appends(db: Path | str, writers: int, each: int) -> dict:
    """Per-append latency (one event per committed transaction), ``writers`` threads with a store
    each — as separate server processes would be — after a warm-up of WARMUP appends."""
    lat: list[float] = []
    lock = threading.Lock()

    def work() -> None:
        store = EventStore(db)
        try:
            for i in range(WARMUP + each):
                t0 = time.perf_counter()
                with store.write(ACTOR) as tx:
                    tx.record([decisions.create_beacon(str(uuid.uuid4()), Vec3(i * 0.01, 0, 0), IDENTITY, None)])
                if i >= WARMUP:
                    with lock:
                        lat.append(time.perf_counter() - t0)
        finally:
            store.dispose()

    started = time.perf_counter()
    threads = [threading.Thread(target=work) for _ in range(writers)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    wall = time.perf_counter() - started
    return {"rate": writers * (WARMUP + each) / wall, "p50": pct(lat, 50), "p99": pct(lat, 99)}


def served(db: Path | str, replicas: int, seconds: int, tmp: Path) -> dict:
    store = EventStore(db)
    with store.write(ACTOR) as tx:
        tx.record([decisions.create_beacon(str(uuid.uuid4()), Vec3(i, 0, 0), IDENTITY, None) for i in range(50)])
    store.dispose()
    token = TokenRepository(make_engine(db)).create(f"bench-{uuid.uuid4().hex[:6]}", "headset")
    servers = [
        (srv.process, srv.url)
        for srv in (
            start_server(db, extra_env={"MRPOS_PRELOAD_MODELS": "false"}, log_file=tmp / f"serve-{i}.log")
            for i in range(replicas)
        )
    ]
    try:
        results: list[dict] = [{}] * replicas
        lua = GET_LUA.replace("TOKEN", token)

        def readers(i: int) -> None:
            proc, url = servers[i]
            results[i] = run_wrk(url, "/v1/state", 100 // replicas, seconds, lua, [], proc.pid, tmp)

        threads = [threading.Thread(target=readers, args=(i,)) for i in range(replicas)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        follow_url, write_url = servers[-1][1], servers[0][1]
        delivery = asyncio.run(stream_delivery(follow_url, token, 50, 40, write_url=write_url))
        return {
            "rps": sum(r["rps"] for r in results),
            "p50": max(r["p50"] for r in results),
            "p99": max(r["p99"] for r in results),
            "errors": sum(r["errors"] for r in results),
            "delivery_p50": delivery["p50"],
            "delivery_p99": delivery["p99"],
        }
    finally:
        for proc, _ in servers:
            proc.terminate()
            proc.wait(10)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--events", type=int, default=100_000)
    ap.add_argument("--seconds", type=int, default=10)
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp())
    cluster = Cluster()
    try:
        rows: dict[str, dict] = {}
        for name, fresh, replicas in (
            ("SQLite", lambda i: tmp / f"bench-{i}.db", 1),
            ("PostgreSQL", lambda i: cluster.new_database(), 2),
        ):
            dbs = [fresh(i) for i in range(4)]
            for db in dbs:
                migrate.upgrade(db)
            one, twenty = appends(dbs[0], 1, 500), appends(dbs[1], 20, 40)
            fill_log(dbs[2], args.events)
            rows[name] = {
                "one": one,
                "twenty": twenty,
                "rebuild": rebuild_seconds(dbs[2]),
                "served": served(dbs[3], replicas, args.seconds, tmp),
            }
    finally:
        cluster.stop()
    s, p = rows["SQLite"], rows["PostgreSQL"]
    title = (
        f"store backends — {machine()}; PostgreSQL 15, fsync on, local socket; "
        f"warm-up of {WARMUP} appends per writer excluded"
    )
    print(
        table(
            [
                ("measure", "SQLite (1 server)", "PostgreSQL (2 replicas where served)"),
                ["durable appends/s, 1 writer", f"{s['one']['rate']:,.0f}", f"{p['one']['rate']:,.0f}"],
                [
                    "  append p50 / p99",
                    f"{ms(s['one']['p50'])} / {ms(s['one']['p99'])}",
                    f"{ms(p['one']['p50'])} / {ms(p['one']['p99'])}",
                ],
                [
                    "durable appends/s, 20 writers (a store each)",
                    f"{s['twenty']['rate']:,.0f}",
                    f"{p['twenty']['rate']:,.0f}",
                ],
                [
                    "  append p50 / p99",
                    f"{ms(s['twenty']['p50'])} / {ms(s['twenty']['p99'])}",
                    f"{ms(p['twenty']['p50'])} / {ms(p['twenty']['p99'])}",
                ],
                [f"rebuild projections, {args.events:,} events", f"{s['rebuild']:.2f} s", f"{p['rebuild']:.2f} s"],
                ["GET /v1/state, 100 readers: req/s", f"{s['served']['rps']:,.0f}", f"{p['served']['rps']:,.0f}"],
                [
                    "  p50 / p99 (worst replica)",
                    f"{ms(s['served']['p50'])} / {ms(s['served']['p99'])}",
                    f"{ms(p['served']['p50'])} / {ms(p['served']['p99'])}",
                ],
                ["  errors", str(s["served"]["errors"]), str(p["served"]["errors"])],
                [
                    "commit -> SSE, 50 followers (PG: other replica) p50",
                    ms(s["served"]["delivery_p50"]),
                    ms(p["served"]["delivery_p50"]),
                ],
                ["  p99 (target <= 50 ms)", ms(s["served"]["delivery_p99"]), ms(p["served"]["delivery_p99"])],
            ],
            title,
        )
    )


if __name__ == "__main__":
    main()
