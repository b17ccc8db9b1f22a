"""Event store benchmark: durable appends, projection rebuild, GET /v1/beacons under load.

Run: .venv/bin/python bench/event_store.py [--appends N] [--rebuild-events N] [--clients N]
"""

from __future__ import annotations

import argparse
import asyncio
import statistics
import sys
import tempfile
import time
import uuid
from dataclasses import replace
from pathlib import Path

import httpx

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _machine import cpu_seconds, machine, peak_rss_mb, table  # noqa: E402

from mrpos.backend.domain import decisions  # noqa: E402
from mrpos.backend.domain.events import Actor  # noqa: E402
from mrpos.backend.domain.geometry import IDENTITY, Vec3  # noqa: E402
from mrpos.backend.store import migrate, projector  # noqa: E402
from mrpos.backend.store.engine import make_engine  # noqa: E402
from mrpos.backend.store.event_store import EventStore  # noqa: E402
from mrpos.backend.store.tokens import TokenRepository  # noqa: E402
from tests.support.server import start_server  # noqa: E402

ACTOR = Actor("bench", "admin")


def durable_appends(db: Path, n: int) -> float:
    """Appends per second, one event per committed (fsynced) transaction, as the API does them."""
    store = EventStore(db)
    started = time.perf_counter()
    for i in range(n):
        with store.write(ACTOR) as tx:
            tx.record([decisions.create_beacon(str(uuid.uuid4()), Vec3(i * 0.01, 0, 0), IDENTITY, None)])
    elapsed = time.perf_counter() - started
    store.dispose()
    return n / elapsed


def fill_log(db: Path, n_events: int, n_beacons: int = 1000) -> None:
    """A log of ``n_events``: ``n_beacons`` created, then moved round-robin, 5k events a transaction."""
    store = EventStore(db)
    ids = [str(uuid.uuid4()) for _ in range(n_beacons)]
    with store.write(ACTOR) as tx:
        created = tx.record([decisions.create_beacon(b, Vec3(0, 0, 0), IDENTITY, None) for b in ids])
        states = dict(zip(ids, created, strict=True))
    done, k = n_beacons, 0
    while done < n_events:
        batch = []
        for _ in range(min(5000, n_events - done)):
            b = ids[k % n_beacons]
            [ev] = decisions.move_beacon(states[b], position=Vec3(k * 1e-3, 0, 1))
            batch.append(ev)
            states[b] = replace(states[b], version=ev.version, position=Vec3(k * 1e-3, 0, 1))
            k += 1
        with store.write(ACTOR) as tx:
            tx.record(batch)
        done += len(batch)
    store.dispose()


def rebuild_seconds(db: Path) -> float:
    store = EventStore(db)
    started = time.perf_counter()
    with store.write(ACTOR) as tx:
        projector.rebuild(tx.conn)
    elapsed = time.perf_counter() - started
    store.dispose()
    return elapsed


async def load(url: str, token: str, clients: int, per_client: int) -> list[float]:
    latencies: list[float] = []
    limits = httpx.Limits(max_connections=clients, max_keepalive_connections=clients)
    async with httpx.AsyncClient(
        base_url=url, headers={"Authorization": f"Bearer {token}"}, limits=limits, timeout=30
    ) as c:

        async def one_client():
            for _ in range(per_client):
                t0 = time.perf_counter()
                r = await c.get("/v1/beacons")
                latencies.append(time.perf_counter() - t0)
                r.raise_for_status()

        await c.get("/v1/beacons")  # warm up
        await asyncio.gather(*(one_client() for _ in range(clients)))
    return latencies


def serve_and_load(db: Path, clients: int, per_client: int, n_live: int, n_rounds: int):
    store = EventStore(db)
    with store.write(ACTOR) as tx:
        tx.record([decisions.create_beacon(str(uuid.uuid4()), Vec3(i, 0, 0), IDENTITY, None) for i in range(n_live)])
    store.dispose()
    token = TokenRepository(make_engine(db)).create("bench-viewer", "viewer")
    server = start_server(db, extra_env={"MRPOS_PRELOAD_MODELS": "false"})
    proc, url = server.process, server.url
    try:
        rounds = []
        for _ in range(n_rounds):
            started, server_cpu0, client_cpu0 = time.perf_counter(), cpu_seconds(proc.pid), cpu_seconds()
            lat = asyncio.run(load(url, token, clients, per_client))
            wall = time.perf_counter() - started
            rounds.append(
                {
                    "p50": pct(lat, 50),
                    "p99": pct(lat, 99),
                    "rps": len(lat) / wall,
                    "server_cpu": (cpu_seconds(proc.pid) - server_cpu0) / len(lat),
                    "client_cpu": (cpu_seconds() - client_cpu0) / len(lat),
                }
            )
        server_rss = peak_rss_mb(proc.pid)
    finally:
        proc.terminate()
        proc.wait(10)
    return {k: statistics.median(r[k] for r in rounds) for k in rounds[0]}, server_rss


def pct(values: list[float], p: float) -> float:
    return statistics.quantiles(values, n=100, method="inclusive")[int(p) - 1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--appends", type=int, default=2000)
    ap.add_argument("--rebuild-events", type=int, default=100_000)
    ap.add_argument("--clients", type=int, default=50)
    ap.add_argument("--requests-per-client", type=int, default=40)
    ap.add_argument("--rounds", type=int, default=3, help="load rounds; the table gives their medians")
    ap.add_argument("--live-beacons", type=int, default=50, help="beacons in the GET /v1/beacons answer")
    args = ap.parse_args()

    with tempfile.TemporaryDirectory() as d:
        a_db, r_db, g_db = Path(d, "appends.db"), Path(d, "rebuild.db"), Path(d, "get.db")
        for db in (a_db, r_db, g_db):
            migrate.upgrade(db)
        rate = durable_appends(a_db, args.appends)
        t0 = time.perf_counter()
        fill_log(r_db, args.rebuild_events)
        fill_s = time.perf_counter() - t0
        rebuild = rebuild_seconds(r_db)
        load_stats, server_rss = serve_and_load(
            g_db, args.clients, args.requests_per_client, args.live_beacons, args.rounds
        )

    n = args.clients * args.requests_per_client
    rows = [
        ("measure", "result", "target"),
        (f"durable appends/s (1 event per fsynced tx, {args.appends})", f"{rate:,.0f}", ">= 1,000"),
        (f"rebuild projections, {args.rebuild_events:,} events", f"{rebuild:.2f} s", "<= 20 s"),
        ("  (writing those events in 5k-event txs)", f"{fill_s:.1f} s", ""),
        (
            f"GET /v1/beacons p50, {args.clients} clients, {args.live_beacons} beacons",
            f"{load_stats['p50'] * 1000:.1f} ms",
            "",
        ),
        (f"GET /v1/beacons p99, {args.clients} clients", f"{load_stats['p99'] * 1000:.1f} ms", ""),
        (f"GET /v1/beacons throughput ({n} requests a round)", f"{load_stats['rps']:,.0f} req/s", ""),
        ("  server CPU per request", f"{load_stats['server_cpu'] * 1000:.2f} ms", ""),
        ("  load client CPU per request", f"{load_stats['client_cpu'] * 1000:.2f} ms", ""),
        ("peak RSS, server process", f"{server_rss:.0f} MiB", "< 1,536 MiB"),
        ("peak RSS, benchmark process", f"{peak_rss_mb():.0f} MiB", ""),
    ]
    title = (
        f"event store benchmark — {machine()}\n"
        f"(load: medians of {args.rounds} rounds; the load client and the server share these cores)"
    )
    print(table(rows, title))


if __name__ == "__main__":
    main()
