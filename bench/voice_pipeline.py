"""Voice pipeline benchmark over the shared corpus, beside the paper's Table V.

Per stage medians (STT, extraction per strategy, clustering + poses) in-process, exact ordered
label accuracy per strategy and voice, and the end-to-end time a headset waits (POST
/v1/interactions with dry_run, through uvicorn) for single- and three-target commands.

Run: .venv/bin/python bench/voice_pipeline.py [--rounds N]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from _machine import machine, peak_rss_mb, table  # noqa: E402

from backend.cli import seed_room  # noqa: E402
from backend.domain import poses  # noqa: E402
from backend.domain.pointer import Sample, cluster  # noqa: E402
from backend.inference.audio import decode_wav  # noqa: E402
from backend.inference.models import Models  # noqa: E402
from backend.services.interactions import stt_prompt  # noqa: E402
from backend.settings import Settings  # noqa: E402
from backend.store import migrate, projector  # noqa: E402
from backend.store.engine import make_engine  # noqa: E402
from backend.store.event_store import EventStore  # noqa: E402
from backend.store.tokens import TokenRepository  # noqa: E402
from tests.conftest import start_server, utterances  # noqa: E402

PAPER = {1: {"stt": 0.35, "llm": 0.81, "clustering": 0.01}, 3: {"stt": 0.75, "llm": 1.39, "clustering": 0.02}}
STRATEGIES = ("matcher", "llm", "hybrid")


def med(xs) -> float:
    return statistics.median(xs) if xs else float("nan")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--rounds", type=int, default=3, help="end-to-end passes over the add commands")
    args = ap.parse_args()
    corpus = utterances()
    adds = [u for u in corpus if u.mode in ("add", "edit")]

    tmp = Path(tempfile.mkdtemp())
    db = tmp / "bench.db"
    migrate.upgrade(db)
    seed_room(db, ROOT / "ops" / "demo-room.json")
    store = EventStore(db)
    with store.read() as tx:
        labels = projector.list_labels(tx.conn)
    known = {label.name for label in labels}
    settings = Settings(db=db)
    models = Models(settings)
    t0 = time.perf_counter()
    models.preload()
    load_s = time.perf_counter() - t0

    stage = defaultdict(list)  # (stage, n_targets) -> seconds
    correct = defaultdict(lambda: [0, 0])  # (strategy, voice) -> [right, total]
    for u in corpus:
        audio = decode_wav(u.wav.read_bytes(), settings.max_audio_s)
        prompt = stt_prompt(labels) if u.mode in ("add", "edit") else None
        heard = models.stt.transcribe(audio, prompt)
        n = len(u.labels) if u.mode in ("add", "edit") else 0
        stage["stt", n].append(heard.stt_s)
        expected = [x for x in u.labels if x in known]
        samples = [Sample(p["t"], p["x"], p["y"], p["z"]) for p in u.pointer]
        t = time.perf_counter()
        clusters = cluster(samples, settings.d_th)
        clustering_s = time.perf_counter() - t
        for strategy in STRATEGIES:
            got = models.extractor(strategy).extract(heard.text, labels, max_labels=len(clusters))
            stage[strategy, n].append(got.extract_s)
            if u.mode in ("add", "edit"):
                ok = got.names == expected
                correct[strategy, u.voice][0] += ok
                correct[strategy, u.voice][1] += 1
                correct[strategy, "all"][0] += ok
                correct[strategy, "all"][1] += 1
            if strategy == "matcher" and got.labels:
                t = time.perf_counter()
                try:
                    poses.calculate(got.labels, clusters)
                except poses.NotEnoughPlaces:
                    pass
                stage["clustering", n].append(clustering_s + time.perf_counter() - t)

    # End to end through uvicorn: what the headset waits from sending the command to the answer.
    token = TokenRepository(make_engine(db)).create("bench-headset", "headset")
    server = start_server(db)
    proc, url = server.process, server.url
    e2e_client, e2e_server = defaultdict(list), defaultdict(list)
    try:
        with httpx.Client(base_url=url, headers={"Authorization": f"Bearer {token}"}, timeout=60) as c:
            for _ in range(args.rounds):
                for u in adds:
                    if not u.labels or any(x not in known for x in u.labels):
                        continue
                    data = {"request": json.dumps({"mode": "add", "pointer": u.pointer, "dry_run": True})}
                    t = time.perf_counter()
                    r = c.post("/v1/interactions", files={"audio": ("c.wav", u.wav.read_bytes(), "audio/wav")}, data=data)
                    e2e_client[len(u.labels)].append(time.perf_counter() - t)
                    if r.status_code == 200:
                        e2e_server[len(u.labels)].append(r.json()["timing"]["total_s"])
        server_rss = peak_rss_mb(proc.pid)
    finally:
        proc.terminate()
        proc.wait(10)

    rows = [("stage (median)", "1 target", "paper", "3 targets", "paper")]

    def line(name, key, paper_key=None):
        rows.append(
            (
                name,
                f"{med(stage[key, 1]) * 1000:.1f} ms",
                f"{PAPER[1][paper_key] * 1000:.0f} ms" if paper_key else "",
                f"{med(stage[key, 3]) * 1000:.1f} ms",
                f"{PAPER[3][paper_key] * 1000:.0f} ms" if paper_key else "",
            )
        )

    line("STT (faster-whisper tiny.en, int8)", "stt", "stt")
    line("extraction: matcher", "matcher")
    line("extraction: llm (SmolLM2-135M)", "llm", "llm")
    line("extraction: hybrid (default)", "hybrid")
    line("clustering + poses", "clustering", "clustering")
    rows.append(("end to end, server (total_s)", f"{med(e2e_server[1]) * 1000:.0f} ms", "", f"{med(e2e_server[3]) * 1000:.0f} ms", ""))
    rows.append(("end to end, client round trip", f"{med(e2e_client[1]) * 1000:.0f} ms", "1170 ms", f"{med(e2e_client[3]) * 1000:.0f} ms", "2160 ms"))
    title = (
        f"voice pipeline benchmark — {machine()}\n"
        f"corpus: {len(corpus)} commands ({len(adds)} add/edit), {args.rounds} end-to-end rounds; "
        f"models loaded in {load_s:.2f} s"
    )
    print(table(rows, title))
    print("(paper end to end = its STT + LLM + clustering sum; the paper ran small.en and Llama-3.1-8B on its server)\n")

    voices = sorted({u.voice for u in corpus}) + ["all"]
    acc = [("exact ordered labels (add/edit)", *voices)]
    for s in STRATEGIES:
        acc.append((s, *(f"{correct[s, v][0]}/{correct[s, v][1]} = {correct[s, v][0] / max(1, correct[s, v][1]):.0%}" for v in voices)))
    print(table(acc, "label accuracy"))
    print(f"peak RSS: server with models loaded {server_rss:.0f} MiB (budget 1,536); benchmark process {peak_rss_mb():.0f} MiB")


if __name__ == "__main__":
    main()
