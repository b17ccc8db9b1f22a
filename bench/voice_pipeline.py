"""Voice pipeline benchmark: how well and how fast spoken commands are understood.

Sets: ``shared`` (the paper's room, three clean voices), ``room2`` (../shared/speech-room2: noise,
fillers, aliases, places not in the room), ``dev`` (generated: what the pipeline's thresholds were
calibrated on) and ``heldout`` (generated from other rooms, phrasings, voices and noise: never
looked at while tuning; the figure that counts). The generated sets are made by
tests.support.speechgen into --corpus on first use.

For each set and extraction strategy: exact ordered label lists on add/edit, commands that would
have created or moved a beacon wrongly, beacons at their true pose, and for take/go/delete how
often the keyword was acted on when said, asked about again, or acted on when not said. Then the
time from the end of speech to the answer, in-process and through uvicorn (warm-up excluded),
optionally with another process keeping one core busy, by the spots the pointer rested on (what
the user did and the time budget is per; what the command names, in the room or not, is the
pipeline's to find) and in-process also by the room's places named; the paper's Table V beside
ours, and peak RSS.

Accuracy depends on timing too: the second model is asked only when its answer fits the budget
(MRPOS_ANSWER_BUDGET_S per pointed spot), so the same code scores a few commands apart between
runs. To compare two versions of the understanding itself, run both with
MRPOS_ANSWER_BUDGET_S=100 (no limit); ``heldout:23`` draws the held-out split again with seed 23
(``intent:heldout:23``: its intent set).
A split's draw has only 24 near misses of its keywords ("fake" in take mode), too few to tell
two keyword rules apart: ``near:dev:20`` (or ``near:heldout:10``) is that split's near-miss set
alone, drawn 20 (10) times with other voices and noise, as one set.

Run: .venv/bin/python bench/voice_pipeline.py [--sets shared,room2,dev,heldout] [--strategies ...]
     [--e2e N] [--load] [--corpus DIR] [--markdown FILE]

``--markdown docs/generated/voice-pipeline.md`` also writes the tables as Markdown, with the run's
machine, date, models and arguments: the documentation's Speech page includes that file, so its
results are always a run's, never typed by hand.
"""

from __future__ import annotations

import argparse
import io
import json
import math
import multiprocessing
import os
import statistics
import sys
import tempfile
import time
import wave
from collections import defaultdict
from pathlib import Path

import httpx
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from _machine import machine, markdown_table, peak_rss_mb, table  # noqa: E402

from mrpos.backend.domain import poses  # noqa: E402
from mrpos.backend.domain.pointer import Sample, cluster, dwells  # noqa: E402
from mrpos.backend.domain.state import LabelState  # noqa: E402
from mrpos.backend.inference.audio import decode_wav  # noqa: E402
from mrpos.backend.inference.extract import weighed  # noqa: E402
from mrpos.backend.inference.keywords import Verdict  # noqa: E402
from mrpos.backend.inference.listen import Listener  # noqa: E402
from mrpos.backend.inference.models import Models  # noqa: E402
from mrpos.backend.inference.requests import Capture, Decision  # noqa: E402
from mrpos.backend.inference.spans import words  # noqa: E402
from mrpos.backend.services.interactions import LAST_SAMPLES  # noqa: E402
from mrpos.backend.settings import Settings  # noqa: E402
from mrpos.backend.store import migrate  # noqa: E402
from mrpos.backend.store.engine import make_engine  # noqa: E402
from mrpos.backend.store.tokens import TokenRepository  # noqa: E402
from tests.support import speechgen  # noqa: E402
from tests.support.corpus import SPEECH, SPEECH_ROOM2, SpeechSet, generated_sets, load_set  # noqa: E402
from tests.support.server import bearer, start_server  # noqa: E402

PAPER = {1: {"stt": 0.35, "llm": 0.81, "clustering": 0.01}, 3: {"stt": 0.75, "llm": 1.39, "clustering": 0.02}}
STRATEGIES = ("verified", "matcher", "llm", "hybrid")
WARMUP = 3


def pct(xs, q):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(math.ceil(q * len(xs))) - 1)] if xs else float("nan")


def ms(x: float) -> str:
    return f"{x * 1000:.0f} ms" if x == x else "-"


def room_labels(s: SpeechSet) -> list[LabelState]:
    return s.room.label_states("bench")


def pointer_samples(u) -> list[Sample]:
    return [Sample(p["t"], p["x"], p["y"], p["z"]) for p in u.pointer]


TALK_KINDS = ("background", "talk")  # not a command: talk with no place named, or naming places


def talk(u) -> bool:
    return u.meta.get("kind") in TALK_KINDS


def said_keyword(u) -> bool:
    return not talk(u) and u.mode in words(u.text)


def yaw_deg(q) -> float:
    return math.degrees(math.atan2(2 * (q.x * q.z + q.w * q.y), 1 - 2 * (q.x**2 + q.y**2)))


def at_truth(u, got_poses) -> bool:
    known = [t for t in u.truth if t.get("yaw_deg") is not None]
    if len(known) != len(got_poses):
        return False
    for p, t in zip(got_poses, known, strict=True):
        if math.hypot(p.position.x - t["x"], p.position.z - t["z"]) > 0.05:
            return False
        if abs(math.remainder(yaw_deg(p.rotation) - t["yaw_deg"], 360)) > 3.0:
            return False
    return True


NEAR_SEEDS = 101  # the first seed of the near-miss draws (the splits themselves use 7 and 11)


def held_out(group: str) -> bool:
    """Whether a set is of the held-out split, whose commands are never read one by one."""
    return "heldout" in group.split(":")


def generated(root: Path, split: str, *options: str) -> list[SpeechSet]:
    """The sets of ``split`` under ``root``, made there by tests.support.speechgen on first use."""
    if not generated_sets(root, split):
        print(f"generating the {split} split into {root} (once) ...", flush=True)
        speechgen.main([str(root), "--split", split, *options])
    return generated_sets(root, split)


def load_sets(names: list[str], corpus: Path) -> dict[str, list[SpeechSet]]:
    out: dict[str, list[SpeechSet]] = {}
    for name in names:
        if name == "shared":
            out[name] = [load_set(SPEECH, "shared")]
        elif name == "room2":
            out[name] = [load_set(SPEECH_ROOM2, "room2")]
        elif name.startswith("intent:"):  # "intent:dev": talk naming places, commands in many shapes
            _, split, *seed = name.split(":")  # "intent:heldout:23": drawn again with seed 23
            root = corpus / (f"intent-seed{seed[0]}" if seed else "intent")
            out[name] = generated(root, split, "--intent-only", *(["--seed", seed[0]] if seed else []))
        elif name.startswith("near:"):  # "near:dev:20": the split's near-miss set, drawn 20 times
            _, split, draws = name.split(":")
            seeds = range(NEAR_SEEDS, NEAR_SEEDS + int(draws))
            out[name] = [
                s
                for seed in seeds
                for s in generated(corpus / f"near{seed}", split, "--seed", str(seed), "--near-misses-only")
            ]
        else:  # "dev", "heldout", or "heldout:11": that split drawn again with another seed
            split, _, seed = name.partition(":")
            root = corpus / f"seed{seed}" if seed else corpus
            out[name] = generated(root, split, *(["--seed", seed] if seed else []))
    return out


def evaluate(
    sets: dict[str, list[SpeechSet]],
    models: Models,
    settings: Settings,
    strategies: list[str],
    dump=None,
    closing: float = 0.0,
):
    """``closing``: seconds of the room's hush after each recording (hushed), as a client sends
    the silence that ended the command."""
    listener = Listener(models, settings)
    acc = defaultdict(lambda: defaultdict(int))  # (group, strategy) -> counters
    stage = defaultdict(list)  # (stage, n places) -> seconds
    # in-process seconds, default strategy: ("spots", pointed spots, at most 3), ("named", room
    # places the command names) or ("keyword", 0)
    total = defaultdict(list)
    for group, group_sets in sets.items():
        for s in group_sets:
            labels = room_labels(s)
            for u in s.utterances:
                wav = u.wav.read_bytes()
                audio = decode_wav(hushed(wav, closing) if closing else wav, settings.max_audio_s)
                if u.mode in ("add", "edit"):
                    samples = pointer_samples(u)
                    t0 = time.perf_counter()
                    clusters = cluster(samples, settings.d_th)
                    clustering_s = time.perf_counter() - t0
                    pointed = dwells(clusters)
                    expected = u.expected(s.room)
                    t0 = time.perf_counter()
                    hearing = listener.hearing(audio, labels, pointed)
                    _ = hearing.prompted
                    hear_s = time.perf_counter() - t0
                    n = len(expected)
                    for strategy in strategies:
                        got = listener.places(audio, labels, pointed, strategy, hearing=hearing)
                        ext = got.extraction
                        c = acc[group, strategy]
                        c["n"] += 1
                        c["ok"] += ext.names == expected
                        c["false"] += any(x not in expected for x in ext.names) or len(ext.names) > len(expected)
                        if strategy == strategies[0]:
                            for capture in (*Capture, None):
                                name = capture.value if capture else "grammar"
                                count_capture(acc[group, f"capture:{name}"], u, ext, expected, capture)
                        if talk(u) and strategy == strategies[0]:
                            bg = acc[group, "talk"]
                            bg[u.mode] += 1
                            bg["made" if u.mode == "add" else "moved"] += bool(ext.names)
                        if dump is not None and not held_out(group):
                            dump.write(
                                json.dumps(
                                    {
                                        "set": s.name,
                                        "id": u.id,
                                        "strategy": strategy,
                                        "text": u.text,
                                        "heard": got.transcript,
                                        "plain": hearing.plain.text,
                                        "got": ext.names,
                                        "expected": expected,
                                        "unknown": ext.unknown,
                                        "notes": got.notes,
                                        "pointed": pointed,
                                        "p_request": ext.p_request,
                                        "as_request": ext.as_request.names if ext.as_request else None,
                                        **{c.value: [d.value, w.names] for c in Capture for d, w in [weighed(ext, c)]},
                                    }
                                )
                                + "\n"
                            )
                        if strategy == strategies[0]:
                            stage["stt", n].append(hear_s)
                            stage["extract", n].append(got.extract_s)
                            took = hear_s + got.extract_s + clustering_s
                            total["spots", min(3, max(1, pointed))].append(took)
                            total["named", n].append(took)
                            c["second"] += any("second model" in x for x in got.notes)
                        if ext.names == expected and ext.labels:
                            t0 = time.perf_counter()
                            try:
                                ps = poses.calculate(ext.labels, clusters, 0.0, ext.spots, ext.named)
                            except poses.NotEnoughPlaces:
                                ps = []
                            if strategy == strategies[0]:
                                stage["clustering", n].append(clustering_s + time.perf_counter() - t0)
                            c["pose_ok"] += at_truth(u, ps)
                            c["pose_n"] += 1
                else:
                    t0 = time.perf_counter()
                    got = listener.keyword(u.mode, audio)
                    total["keyword", 0].append(time.perf_counter() - t0)
                    c = acc[group, "keyword"]
                    verdict = got.judgement.verdict
                    if dump is not None and not held_out(group):
                        dump.write(
                            json.dumps(
                                {
                                    "set": s.name,
                                    "id": u.id,
                                    "mode": u.mode,
                                    "text": u.text,
                                    "said": said_keyword(u),
                                    "verdict": verdict.value,
                                    "heard": got.transcript,
                                    "how": got.judgement.how,
                                }
                            )
                            + "\n"
                        )
                    if talk(u):
                        acc[group, "talk"][u.mode] += 1
                        acc[group, "talk"]["deleted" if u.mode == "delete" else "acted"] += verdict is Verdict.HEARD
                    if said_keyword(u):
                        c["said"] += 1
                        c["acted"] += verdict is Verdict.HEARD
                        c["asked"] += verdict is Verdict.DOUBTFUL
                    else:
                        c["not_said"] += 1
                        c["false_acted"] += verdict is Verdict.HEARD
                        c["false_asked"] += verdict is Verdict.DOUBTFUL
            print(f"  {s.name}: {len(s.utterances)} commands done", flush=True)
    return acc, stage, total


def count_capture(c: dict, u, ext, expected: list[str], capture: Capture | None) -> None:
    """What the service would answer for this capture (extract.weighed): acted or asked right,
    wrong, dropped; and for talk, made / moved / asked. ``capture`` None: the grammar alone, as
    before the request model (its places act, nothing else does)."""
    if capture is None:
        decision, got = (Decision.ACT if ext.labels else Decision.IGNORE), ext
    else:
        decision, got = weighed(ext, capture)
    if talk(u):
        c["talk"] += 1
        c["talk_acted"] += decision is Decision.ACT and bool(got.names)
        c["talk_asked"] += decision is Decision.ASK
        return
    # a command (naming only places the room lacks, too: then making nothing is right)
    c["n"] += 1
    c["edit_n"] += u.mode == "edit"
    if not expected:
        made = decision is not Decision.IGNORE and bool(got.names)
        c["acted_right" if not made else "wrong"] += 1
        return
    right = got.names == expected
    if decision is Decision.ACT:
        c["acted_right" if right else "wrong"] += 1
        c["edit_right"] += right and u.mode == "edit"
    elif decision is Decision.ASK:
        c["asked_right" if right else "asked_wrong"] += 1
    else:
        c["dropped"] += 1


def share(a: int, n: int) -> str:
    return f"{a}/{n} = {a / max(1, n):.1%}" if n else "-"


NO_LIMIT_S = 1e6


def unlimited_settings() -> Settings:
    """The service's settings with no time limit, unless MRPOS_ANSWER_BUDGET_S sets one: what the
    pipeline can understand, not what a busy moment let it (the ceiling benches)."""
    return Settings() if "MRPOS_ANSWER_BUDGET_S" in os.environ else Settings(answer_budget_s=NO_LIMIT_S)


def counted_sets(names: list[str], corpus: Path, counts: dict[str, defaultdict]):
    """Each set of the groups ``names`` with its group's counters, made in ``counts`` on first use."""
    for group, group_sets in load_sets(names, corpus).items():
        c = counts.setdefault(group, defaultdict(int))
        for s in group_sets:
            yield c, s


def capture_rows(acc, groups: list[str]) -> list[tuple[str, ...]]:
    rows: list[tuple[str, ...]] = [("per capture (verified)", *groups)]
    for name in ("grammar", *(c.value for c in Capture)):
        cs = [acc[g, f"capture:{name}"] for g in groups]
        title = "the grammar alone (before)" if name == "grammar" else name
        rows.append((f"{title}: commands acted right", *(share(c["acted_right"], c["n"]) for c in cs)))
        rows.append(
            (
                "  acted or asked right",
                *(share(c["acted_right"] + c["asked_right"], c["n"]) for c in cs),
            )
        )
        rows.append(("  edits acted right", *(share(c["edit_right"], c["edit_n"]) for c in cs)))
        missed = [f"{c['wrong']} / {c['asked_wrong']} / {c['dropped']}" for c in cs]
        rows.append(("  wrong / asked wrong / dropped", *missed))
        rows.append(
            (
                "  talk: made or moved / asked",
                *(f"{c['talk_acted']}/{c['talk']}, {c['talk_asked']}/{c['talk']}" for c in cs),
            )
        )
    return rows


def one_spot(u) -> bool:
    """Whether the pointer rested on one spot: a one-place command as the user made it (what it
    names, in the room or not, is the pipeline's to find out)."""
    return dwells(cluster(pointer_samples(u))) == 1


def burn(stop) -> None:
    """Keep one core busy (the 'another process' of the latency target)."""
    x = 0
    while not stop.is_set():
        for _ in range(100_000):
            x += 1


# The web page's closing silence (clients/web/src/vad.ts): it sends the command so far once the
# voice has been quiet for 0.25 s (the draft) and ends the command at 0.6 s.
PAUSE_S, SILENCE_S = 0.25, 0.6
DRAFT_LEAD_S = SILENCE_S - PAUSE_S


def hushed(wav: bytes, seconds: float) -> bytes:
    """A recording and then ``seconds`` of the room's hush, as a client that cuts the voice after
    a silence sends it: noise at the level of the recording's quieter end (no voice), the same
    noise for the same recording, so that a shorter hush is the start of a longer one."""
    with wave.open(io.BytesIO(wav)) as w:
        assert (w.getnchannels(), w.getsampwidth()) == (1, 2), "the corpora are 16-bit mono"
        rate, pcm = w.getframerate(), np.frombuffer(w.readframes(w.getnframes()), dtype="<i2")
    edge = max(1, rate // 20)
    level = min(float(np.sqrt(np.mean(part.astype(float) ** 2))) for part in (pcm[:edge], pcm[-edge:]))
    hush = np.random.default_rng(len(pcm)).normal(0, max(level, 1.0), int(SILENCE_S * rate) + int(seconds * rate))
    return speechgen.pcm_wav(np.concatenate([pcm, np.clip(hush[: int(seconds * rate)], -32768, 32767)]), rate)


def closed(wav: bytes) -> tuple[bytes, bytes]:
    """A recording as the page sends it, its voice ending where the recording does: the draft
    (the recording and PAUSE_S of hush) and the command (the same, and the rest of SILENCE_S)."""
    return hushed(wav, PAUSE_S), hushed(wav, SILENCE_S)


def with_draft(c: httpx.Client, wav: bytes, request: dict) -> tuple[float, httpx.Response]:
    """One command as the page sends it after a pause: the draft, then at the cut (DRAFT_LEAD_S
    later, or when the draft's answer comes if that is later: the page waits for its id) the
    command. The time is from the cut to the answer: what the person waits for."""
    so_far, whole = closed(wav)
    sent = time.perf_counter()
    d = c.post(
        "/v1/interactions/drafts",
        files={"audio": ("so-far.wav", so_far, "audio/wav")},
        data={
            "request": json.dumps({"mode": request["mode"], "pointer": request["pointer"], "closes_in_s": DRAFT_LEAD_S})
        },
    )
    cut = sent + DRAFT_LEAD_S
    time.sleep(max(0.0, cut - time.perf_counter()))
    if d.status_code == 200:
        request = {**request, "draft_id": d.json()["draft_id"]}
    r = c.post(
        "/v1/interactions",
        files={"audio": ("c.wav", whole, "audio/wav")},
        data={"request": json.dumps(request)},
    )
    return time.perf_counter() - cut, r


def end_to_end(group_sets: list[SpeechSet], limit: int, load: bool, settings_env: dict) -> dict:
    """End of speech -> answer through uvicorn for single-place adds and keyword commands; the
    adds also as the page sends them after a pause (with_draft), on the same server."""
    tmp = Path(tempfile.mkdtemp())
    out = defaultdict(list)
    counted: defaultdict[str, int] = defaultdict(int)
    rss = float("nan")
    stop = multiprocessing.Event()
    burner = multiprocessing.Process(target=burn, args=(stop,), daemon=True) if load else None
    for s in group_sets:
        db = tmp / f"{s.name}.db"
        migrate.upgrade(db)
        tokens = TokenRepository(make_engine(db))
        token = tokens.create("bench-headset", "headset")
        robot = bearer(tokens.create("bench-robot", "daemon"))
        server = start_server(db, extra_env=settings_env)
        try:
            with httpx.Client(base_url=server.url, headers=bearer(token), timeout=60) as c:
                for body in s.room.label_bodies():
                    c.post("/v1/labels", json=body).raise_for_status()
                if burner is not None and not burner.is_alive():
                    burner.start()
                picked = [
                    u for u in s.utterances if (u.mode == "add" and one_spot(u)) or u.mode in ("go", "delete", "take")
                ]
                for k, u in enumerate(picked[:limit]):
                    request = {"mode": u.mode, "pointer": u.pointer}
                    if u.mode == "add":
                        request["dry_run"] = True
                    else:  # a beacon where the pointer rests as the command ends, for take/go/delete
                        tail = u.pointer[-LAST_SAMPLES:]
                        rest = {k: sum(p[k] for p in tail) / len(tail) for k in ("x", "z")}
                        c.post(
                            "/v1/beacons",
                            json={
                                "position": {"x": rest["x"], "y": 0, "z": rest["z"]},
                                "rotation": {"x": 0, "y": 0, "z": 0, "w": 1},
                            },
                        ).raise_for_status()
                    if u.mode == "go":  # Go needs a robot that reported a pose lately
                        c.post(
                            "/v1/robots/bench-robot/pose",
                            json={"position": {"x": 0, "y": 0, "z": 0}, "rotation": {"x": 0, "y": 0, "z": 0, "w": 1}},
                            headers=robot,
                        ).raise_for_status()
                    t0 = time.perf_counter()
                    r = c.post(
                        "/v1/interactions",
                        files={"audio": ("c.wav", u.wav.read_bytes(), "audio/wav")},
                        data={"request": json.dumps(request)},
                    )
                    client_s = time.perf_counter() - t0
                    if r.status_code != 200:
                        print(f"  {u.id}: HTTP {r.status_code} {r.text[:200]}", flush=True)
                        continue
                    drafted = with_draft(c, u.wav.read_bytes(), request) if u.mode == "add" else None
                    if k < WARMUP:
                        continue
                    kind = "add, pointer on 1 spot" if u.mode == "add" else "take/go/delete"
                    out[kind, "client"].append(client_s)
                    out[kind, "server"].append(r.json()["timing"]["total_s"])
                    if drafted is not None and drafted[1].status_code == 200:
                        answered = drafted[1].json()
                        out["add, 1 spot, after a draft: cut", "client"].append(drafted[0])
                        used = answered["timing"]["ahead_s"] > 0
                        counted["drafts used"] += used
                        counted["drafts sent"] += 1
                        alone = r.json()
                        same = (answered["outcome"], answered["labels"]) == (alone["outcome"], alone["labels"])
                        counted["same answer"] += same
                        right = (u.expected(s.room), "preview")  # a dry run: the grammar's labels
                        counted["right alone"] += (alone["labels"], alone["outcome"]) == right
                        counted["right after a draft"] += (answered["labels"], answered["outcome"]) == right
                        if not same:  # a draft answers as its audio so far is heard; a fresh hearing may differ
                            how = "from its draft" if used else "heard afresh"
                            got = f"{answered['outcome']} {answered['labels']}"
                            print(f"  {u.id}: {how} {got}, alone {alone['outcome']} {alone['labels']}", flush=True)
            rss = max(rss, peak_rss_mb(server.process.pid)) if rss == rss else peak_rss_mb(server.process.pid)
        finally:
            server.process.terminate()
            server.process.wait(10)
    stop.set()
    if burner is not None and burner.is_alive():
        burner.join(5)
    return {"latency": out, "rss": rss, "drafts": counted}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sets", default="shared,room2,dev,heldout")
    ap.add_argument("--strategies", default=",".join(STRATEGIES))
    ap.add_argument("--corpus", type=Path, default=Path(tempfile.gettempdir()) / "mrpos-speech-corpus")
    ap.add_argument("--e2e", type=int, default=60, help="commands per set sent through uvicorn (0: none)")
    ap.add_argument("--e2e-sets", default="room2,heldout")
    ap.add_argument("--load", action="store_true", help="keep one core busy during the end-to-end runs")
    ap.add_argument("--dump", type=Path, help="write each development command's reading here (never held-out ones)")
    ap.add_argument("--markdown", type=Path, help="also write the tables here as Markdown (the docs' Speech page)")
    ap.add_argument(
        "--closing",
        type=float,
        default=0.0,
        help="in-process: seconds of the room's hush after each recording, as a client sends the silence "
        "that ended the command (the web page: 0.6; a draft: 0.25)",
    )
    args = ap.parse_args()
    tables: list[tuple[list[tuple[str, ...]], str]] = []

    def show(rows: list[tuple[str, ...]], title: str) -> None:
        print(table(rows, title))
        tables.append((rows, title))

    strategies = args.strategies.split(",")
    sets = load_sets(args.sets.split(","), args.corpus) if args.sets else {}

    settings = Settings(db=Path(tempfile.mkdtemp()) / "unused.db")
    models = Models(settings)
    t0 = time.perf_counter()
    models.preload()
    if any(s in ("llm", "hybrid") for s in strategies):
        _ = models.llm
    load_s = time.perf_counter() - t0
    dump = open(args.dump, "w") if args.dump else None
    acc, stage, total = evaluate(sets, models, settings, strategies, dump, args.closing)
    if dump is not None:
        dump.close()

    print()
    print(f"voice pipeline benchmark — {machine()}")
    print(
        f"models: first {models.stt.config.model}, "
        f"second {models.second_stt.config.model if models.second_stt else 'none'}; "
        f"loaded in {load_s:.1f} s"
    )
    groups = list(sets)
    rows = [("add/edit: exact ordered labels", *groups)]
    for strategy in strategies:
        cells = []
        for g in groups:
            c = acc[g, strategy]
            cells.append(f"{c['ok']}/{c['n']} = {c['ok'] / max(1, c['n']):.1%}" if c["n"] else "-")
        rows.append((strategy, *cells))
    rows.append(("commands acting wrongly (false beacons)", *("" for _ in groups)))
    for strategy in strategies:
        rows.append((f"  {strategy}", *(str(acc[g, strategy]["false"]) for g in groups)))
    rows.append(
        (
            f"beacons at truth (5 cm, 3°), {strategies[0]}",
            *(f"{acc[g, strategies[0]]['pose_ok']}/{acc[g, strategies[0]]['pose_n']}" for g in groups),
        )
    )
    rows.append((f"second model consulted, {strategies[0]}", *(str(acc[g, strategies[0]]["second"]) for g in groups)))
    kw = [acc[g, "keyword"] for g in groups]
    rows.append(
        (
            "take/go/delete said: acted",
            *(f"{c['acted']}/{c['said']} = {c['acted'] / max(1, c['said']):.1%}" for c in kw),
        )
    )
    rows.append(("  said: asked again", *(str(c["asked"]) for c in kw)))
    rows.append(("  not said: acted (must be 0)", *(f"{c['false_acted']}/{c['not_said']}" for c in kw)))
    rows.append(("  not said: asked again", *(str(c["false_asked"]) for c in kw)))
    bg = [acc[g, "talk"] for g in groups]
    rows.append(
        (
            "talk (background): made/moved/deleted, must be 0",
            *(
                f"{c['made']}/{c['add']}, {c['moved']}/{c['edit']}, {c['deleted']}/{c['delete']}"
                + (f" (+{c['acted']} take/go)" if c["acted"] else "")
                for c in bg
            ),
        )
    )
    show(rows, "accuracy per set (dev: tuned on; heldout: never tuned on)")
    show(
        capture_rows(acc, groups),
        "what the service answers, by how the voice was captured (hold: Talk held; listening: voice activity)",
    )

    rows = [("stage (median, in-process)", "1 place", "paper", "3 places", "paper")]
    for name, key in (
        ("STT: encode + prompted reading", "stt"),
        ("extraction: plain reading, rescoring, 2nd model", "extract"),
        ("clustering + poses", "clustering"),
    ):
        paper = {"stt": "stt", "extract": "llm", "clustering": "clustering"}[key]
        rows.append(
            (
                name,
                ms(statistics.median(stage[key, 1])) if stage[key, 1] else "-",
                ms(PAPER[1][paper]),
                ms(statistics.median(stage[key, 3])) if stage[key, 3] else "-",
                ms(PAPER[3][paper]),
            )
        )
    show(rows, "Table V beside ours (paper: small.en STT and Llama-3.1-8B on its server; ours: 2 CPU cores)")

    sys.stdout.flush()  # the accuracy is in: a failure from here on does not lose it

    e2e = {}
    if args.e2e:
        e2e_sets = [s for g in args.e2e_sets.split(",") for s in load_sets([g], args.corpus)[g]]
        e2e = end_to_end(e2e_sets, args.e2e, args.load, {})
    rows = [("pipeline", "n", "p50", "p95", "max")]
    # By what the user did (the spots pointed at: what the time budget is per, and what the user
    # waits for), then by how many of the room's places the command names (background talk and
    # places not in the room included: a command pointing at two spots may name only one).
    by = [
        (("spots", n), f"add/edit, pointer on {n}{'+' if n == 3 else ''} spot{'s' if n > 1 else ''}") for n in (1, 2, 3)
    ]
    by += [(("named", n), f"add/edit naming {n} room place{'s' if n != 1 else ''}") for n in (0, 1, 2, 3)]
    for key, name in [*by, (("keyword", 0), "take/go/delete")]:
        xs = total[key]
        if xs:
            rows.append(
                (f"in-process: {name}", str(len(xs)), ms(statistics.median(xs)), ms(pct(xs, 0.95)), ms(max(xs)))
            )
    for (kind, side), xs in sorted(e2e.get("latency", {}).items()):
        rows.append(
            (f"uvicorn {side}: {kind}", str(len(xs)), ms(statistics.median(xs)), ms(pct(xs, 0.95)), ms(max(xs)))
        )
    drafts = e2e.get("drafts")
    if drafts:
        n = drafts["drafts sent"]
        print(
            f"after a draft: {drafts['drafts used']}/{n} answered from it; "
            f"{drafts['same answer']}/{n} the same outcome and labels as without one; "
            f"the right labels {drafts['right after a draft']}/{n} after a draft, {drafts['right alone']}/{n} without"
        )
    load_note = "another process keeping one core busy during the uvicorn runs" if args.load else "no other load"
    show(rows, f"end of speech -> answer (first {WARMUP} requests per server excluded as warm-up; {load_note})")
    rss = ""
    if e2e:
        rss = (
            f"peak RSS: server with models loaded {e2e['rss']:.0f} MiB (budget 1,536); "
            f"this process {peak_rss_mb():.0f} MiB"
        )
        print(rss)
    if args.markdown is not None:
        # the settings' names (empty: the embedded tiny.en), not the models' directories
        models_line = f"first model {settings.stt_model or 'tiny.en'}, second {settings.stt_second_model or 'none'}"
        write_markdown(args.markdown, tables, models_line, rss)


def write_markdown(path: Path, tables: list[tuple[list[tuple[str, ...]], str]], models_line: str, rss: str) -> None:
    argv = " ".join(sys.argv[1:])
    head = [
        "<!-- written by bench/voice_pipeline.py --markdown: rerun it, do not edit by hand -->",
        "",
        f"Run {time.strftime('%Y-%m-%d')} on {machine()}: `bench/voice_pipeline.py {argv}`; {models_line}."
        + (f" {rss}." if rss else ""),
    ]
    path.write_text("\n\n".join(["\n".join(head), *(markdown_table(r, t) for r, t in tables)]) + "\n")


if __name__ == "__main__":
    main()
