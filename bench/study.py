"""Study benchmark: the report of a paper-sized study (16 participants x 2 conditions x 2 stages)
in a log of 50,000+ events, and the metrics of one running trial.

The histories are written through the services, as the API would: each trial starts, its
participant's token places beacons (by hand in the manual condition; by spoken commands, some
ignored, in the mrpos one), moves some, and it ends; between trials another token keeps the log
busy with beacon moves, so that each trial's window is a small part of a large log.

Run: .venv/bin/python bench/study.py [--runs N] [--background N]
"""

from __future__ import annotations

import argparse
import json
import math
import random
import statistics
import sys
import tempfile
import time
import uuid
from dataclasses import replace
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _machine import machine, table  # noqa: E402

from mrpos.backend import demo  # noqa: E402
from mrpos.backend.domain import decisions  # noqa: E402
from mrpos.backend.domain import payloads as P  # noqa: E402
from mrpos.backend.domain.events import Actor  # noqa: E402
from mrpos.backend.domain.geometry import Vec3, yaw_quat  # noqa: E402
from mrpos.backend.domain.questionnaires import Instrument  # noqa: E402
from mrpos.backend.domain.report import report  # noqa: E402
from mrpos.backend.domain.state import BeaconState  # noqa: E402
from mrpos.backend.reports.files import write  # noqa: E402
from mrpos.backend.services import labels, paper_study, studies  # noqa: E402
from mrpos.backend.store import migrate, queries, recorder  # noqa: E402
from mrpos.backend.store.engine import make_engine  # noqa: E402
from mrpos.backend.store.event_store import EventStore  # noqa: E402
from mrpos.backend.store.tokens import TokenRepository  # noqa: E402

ADMIN, PARTICIPANT, OTHER = Actor("experimenter", "admin"), Actor("hl2-a", "headset"), Actor("hl2-b", "headset")
PEOPLE = 16


def quantiles(xs: list[float]) -> tuple[str, str, str]:
    s = sorted(xs)
    p95 = s[min(len(s) - 1, math.ceil(0.95 * len(s)) - 1)]
    return f"{statistics.median(s) * 1000:.1f} ms", f"{p95 * 1000:.1f} ms", f"{s[-1] * 1000:.1f} ms"


def place(rng: random.Random, t: P.StageTarget, spread: float) -> tuple[Vec3, float]:
    return (
        Vec3(t.position.x + rng.gauss(0, spread), 0.0, t.position.z + rng.gauss(0, spread)),
        t.yaw_deg + rng.gauss(0, 5.0),
    )


def trial(store: EventStore, rng: random.Random, study_id: str, code: str, condition: str, stage: P.StudyStage) -> str:
    with store.write(ADMIN) as tx:
        # the room is not cleared: the other headsets' beacons between trials are a busy lab's, not this room's
        t = studies.start_trial(tx, study_id, code, condition, stage.name, PARTICIPANT.name, clear_room=False)
    made: list[BeaconState] = []
    if condition == "manual":
        for target in stage.targets:  # each placed, then turned once
            p, yaw = place(rng, target, 0.06)
            with store.write(PARTICIPANT) as tx:
                [b] = tx.record_as(BeaconState, [decisions.create_beacon(str(uuid.uuid4()), p, yaw_quat(0.0), None)])
            with store.write(PARTICIPANT) as tx:
                [b] = tx.record_as(BeaconState, decisions.move_beacon(b, rotation=yaw_quat(math.radians(yaw))))
            made.append(b)
    else:
        if rng.random() < 0.3:  # a command that was not understood
            with store.write(PARTICIPANT) as tx:
                studies.heard(tx, P.CommandHeard("add", "ignored", "um, so", "did not sound like a request"))
        with store.write(PARTICIPANT) as tx:  # one command, all the stage's beacons
            events = []
            for target in stage.targets:
                p, yaw = place(rng, target, 0.07)
                events.append(decisions.create_beacon(str(uuid.uuid4()), p, yaw_quat(math.radians(yaw)), None))
            made = tx.record_as(BeaconState, events)
            studies.heard(tx, P.CommandHeard("add", "created", "one here facing ...", None, tuple(b.id for b in made)))
    with store.write(ADMIN) as tx:
        studies.end_trial(tx, t.id)
    with store.write(PARTICIPANT) as tx:  # the stage is cleared for the next one
        for b in made:
            tx.record([decisions.delete_beacon(queries.get_beacon(tx.conn, b.id))])  # type: ignore[arg-type]
    return t.id


def background(store: EventStore, pool: list[BeaconState], n: int, k: int) -> int:
    """``n`` moves of the other token's beacons, in transactions of 500."""
    done = 0
    while done < n:
        batch = []
        for _ in range(min(500, n - done)):
            i = k % len(pool)
            position = Vec3((k % 97) * 0.01, 0.0, 1.0)
            [ev] = decisions.move_beacon(pool[i], position=position)
            batch.append(ev)
            pool[i] = replace(pool[i], version=ev.version, position=position)
            k += 1
            done += 1
        with store.write(OTHER) as tx:
            tx.record(batch)
    return k


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=6, help="report runs (the first is warm-up)")
    ap.add_argument("--background", type=int, default=800, help="other events between two trials")
    args = ap.parse_args()
    if args.runs < 2:
        ap.error("--runs: at least 2 (the first is warm-up and is not counted)")
    tmp = Path(tempfile.mkdtemp())
    db = tmp / "study.db"
    migrate.upgrade(db)
    repo = TokenRepository(make_engine(db))
    for actor in (PARTICIPANT, OTHER):
        repo.create(actor.name, "headset")
    store = EventStore(db)
    rng = random.Random(7)
    started = time.perf_counter()
    with store.write(ADMIN) as tx:
        for place_ in json.loads(demo.ROOM.read_text())["labels"]:
            labels.create(tx, str(uuid.uuid4()), place_["name"], place_["aliases"], Vec3.from_dict(place_["position"]))
        stages = paper_study.stages(queries.list_labels(tx.conn))
        study = studies.create(tx, str(uuid.uuid4()), "bench", paper_study.conditions(), stages)
    with store.write(OTHER) as tx:
        pool = tx.record_as(
            BeaconState,
            [decisions.create_beacon(str(uuid.uuid4()), Vec3(0, 0, 0), yaw_quat(0.0), None) for _ in range(50)],
        )
    k = 0
    for i in range(PEOPLE):
        code = f"P{i + 1:02d}"
        with store.write(ADMIN) as tx:
            order = studies.register(tx, study.id, code).order
            studies.record_consent(tx, study.id, code, study.consent[0].version)
        for condition in order:
            for stage in stages:
                trial(store, rng, study.id, code, condition, stage)
                k = background(store, pool, args.background, k)
            with store.write(ADMIN) as tx:
                studies.answer(tx, study.id, code, condition, Instrument.SUS, [rng.randint(1, 5) for _ in range(10)])
                tlx = [5 * rng.randint(0, 20) for _ in range(6)]
                studies.answer(tx, study.id, code, condition, Instrument.NASA_TLX, tlx)
    with store.read() as tx:
        events = recorder.head(tx.conn)
    built = time.perf_counter() - started

    report_s = []
    for run in range(args.runs):
        out = tmp / f"report-{run}"
        t0 = time.perf_counter()
        with store.read() as tx:
            s, rows, sheets = studies.report_rows(tx, study.id)
        allocation = studies.allocated(s)
        stage_names = [x.name for x in s.stages]
        found = report(s.name, s.conditions, stage_names, rows, sheets, paper_study.figures(), allocation)
        files = write(out, found)
        report_s.append(time.perf_counter() - t0)
    csvs = sum(f.suffix == ".csv" for f in files)
    drawn = sum(f.suffix == ".png" for f in files)
    trials_n, sheets_n = len(rows), len(sheets)

    # one trial running while the log grows past it
    with store.write(ADMIN) as tx:
        running = studies.start_trial(tx, study.id, "P01", "manual", stages[1].name, PARTICIPANT.name, clear_room=False)
    for target in stages[1].targets:
        p, _ = place(rng, target, 0.05)
        with store.write(PARTICIPANT) as tx:
            tx.record([decisions.create_beacon(str(uuid.uuid4()), p, yaw_quat(0.0), None)])
    background(store, pool, 2000, k)
    metrics_s = []
    for _ in range(51):
        t0 = time.perf_counter()
        with store.read() as tx:
            studies.metrics(tx, studies.get_trial(tx, running.id))
        metrics_s.append(time.perf_counter() - t0)

    print(f"study benchmark — {machine()}")
    print(
        f"log: {events} events ({PEOPLE} participants, {trials_n} trials, {sheets_n} answer sheets, "
        f"{args.background} other events between trials), built in {built:.0f} s; SQLite file"
    )
    rows_out = [
        ("measure", "n", "median", "p95", "max", "target"),
        (
            f"report: trials' metrics + {csvs} CSVs + {drawn} figures (PNG and SVG) + report.html",
            str(len(report_s) - 1),
            *quantiles(report_s[1:]),
            "< 5 s",
        ),
        (
            "metrics of one running trial (read transaction included)",
            str(len(metrics_s) - 1),
            *quantiles(metrics_s[1:]),
            "< 50 ms",
        ),
    ]
    print(table(rows_out, "first run of each excluded (warm-up: imports of scipy and matplotlib, caches)"))
    store.dispose()


if __name__ == "__main__":
    main()
