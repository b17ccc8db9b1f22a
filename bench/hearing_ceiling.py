"""How much of each command the recognisers leave to understand: a ceiling no reading of their text can pass.

For every add/edit command that names places of its room, the audio is read by each model the
pipeline has, with the room's names as the prompt and without, greedily and with a beam of 5.
A place counts as *heard* when some run of words in one of those readings looks like its name or
an alias (letters only, difflib ratio >= --ratio) at least as much as like any other place of the
room. A command whose places are not all heard cannot be understood from what was heard, by any
rule or model over the transcripts, however it is tuned: the share of commands with every place
heard bounds what the pipeline can reach on that set with these recognisers (generously: order,
and whether the sentence was a request, are not asked).

With --pipeline the commands are also understood as the service does (Talk held, no time limit
unless MRPOS_ANSWER_BUDGET_S says otherwise), and each command the pipeline lost is counted by
where it was lost: heard in the first model's prompted reading (the one every command gets), so
lost in understanding; heard only in another reading; or not heard at all. Those lost in
understanding are counted again by the step that lost them (LOST_AT): no place reached the
request model, the model weighed them below acting, or the service acted on other places.

Run: .venv/bin/python bench/hearing_ceiling.py [--sets shared,room2,dev,heldout] [--ratio 0.6] [--pipeline]
Prints counts only; held-out commands are never listed one by one.
"""

from __future__ import annotations

import argparse
import difflib
import re
import sys
import tempfile
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from _machine import machine, table  # noqa: E402
from voice_pipeline import counted_sets, pointer_samples, share, talk, unlimited_settings  # noqa: E402

from mrpos.backend.domain.pointer import cluster, dwells  # noqa: E402
from mrpos.backend.inference.audio import decode_wav  # noqa: E402
from mrpos.backend.inference.extract import weighed  # noqa: E402
from mrpos.backend.inference.listen import Listener, stt_prompt  # noqa: E402
from mrpos.backend.inference.models import Models  # noqa: E402
from mrpos.backend.inference.requests import Capture, Decision  # noqa: E402
from mrpos.backend.settings import Settings  # noqa: E402


def letters(text: str) -> str:
    return re.sub(r"[^a-z]", "", text.lower())


def likeness(window: str, name: str) -> float:
    return difflib.SequenceMatcher(None, window, letters(name)).ratio()


def heard(place: str, spellings: dict[str, tuple[str, ...]], readings: list[str], ratio: float) -> bool:
    """Whether some run of one to three words of a reading looks like ``place`` at least
    ``ratio`` and no less than like any other place."""
    for text in readings:
        ws = [letters(w) for w in text.split()]
        ws = [w for w in ws if w]
        for i in range(len(ws)):
            for k in (1, 2, 3):
                if i + k > len(ws):
                    break
                window = "".join(ws[i : i + k])
                best = {p: max(likeness(window, s) for s in ss) for p, ss in spellings.items()}
                if best[place] >= ratio and best[place] >= max(best.values()):
                    return True
    return False


# Where the service lost a command, as bench/hearing_ceiling.py --pipeline counts it.
LOST_AT = {
    "unweighed": "no place reached the request model",  # dropped as written into talk, or not taken as a name
    "doubted": "weighed by the request model, not acted on",
    "other_places": "acted, on other places or some",
}


def understood(listener: Listener, audio, labels, u, expected: list[str], settings: Settings) -> str | None:
    """None when the service, Talk held, acts on exactly the command's places in order; otherwise
    where it lost them (a key of LOST_AT)."""
    pointed = dwells(cluster(pointer_samples(u), settings.d_th))
    ext = listener.places(audio, labels, pointed).extraction
    decision, got = weighed(ext, Capture.HOLD)
    if decision is Decision.ACT and got.names == expected:
        return None
    if decision is Decision.ACT and got.names:
        return "other_places"
    return "unweighed" if ext.evidence is None else "doubted"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sets", default="shared,room2,dev,heldout")
    ap.add_argument("--corpus", type=Path, default=Path(tempfile.gettempdir()) / "mrpos-speech-corpus")
    ap.add_argument("--ratio", type=float, default=0.6)
    ap.add_argument("--pipeline", action="store_true", help="count where the pipeline's lost commands were lost")
    args = ap.parse_args()
    settings = unlimited_settings()
    models = Models(settings)
    listener = Listener(models, settings) if args.pipeline else None
    readers = [("first", models.stt), ("second", models.second_stt)]
    readers = [(n, m) for n, m in readers if m is not None]
    groups = args.sets.split(",")
    counts: dict[str, defaultdict] = {}
    for c, s in counted_sets(groups, args.corpus, counts):
        labels = s.room.label_states("ceiling")
        spellings = {lab.name: (lab.name, *lab.aliases) for lab in labels}
        prompt = stt_prompt(labels)
        for u in s.utterances:
            expected = u.expected(s.room) if u.mode in ("add", "edit") else []
            if talk(u) or not expected:
                continue
            audio = decode_wav(u.wav.read_bytes(), settings.max_audio_s)
            readings: dict[str, list[str]] = {}
            for name, model in readers:
                enc = model.encode(audio)
                readings[name] = [model.decode(enc, p, beam).text for p in (prompt, None) for beam in (1, 5)]
            every = [t for ts in readings.values() for t in ts]
            got = [heard(p, spellings, every, args.ratio) for p in expected]
            if listener is not None:
                lost = understood(listener, audio, labels, u, expected, settings)
                c["right"] += lost is None
                if lost is not None:
                    prompted = [readings["first"][0]]
                    in_first = all(heard(p, spellings, prompted, args.ratio) for p in expected)
                    c["lost_heard_first"] += in_first
                    if in_first:
                        c["first", lost] += 1
                    c["lost_heard_other"] += all(got) and not in_first
                    c["lost_unheard"] += not all(got)
            first = [heard(p, spellings, readings["first"], args.ratio) for p in expected]
            c["n"] += 1
            c["all"] += all(got)
            c["first"] += all(first)
            c["places"] += len(expected)
            c["places_heard"] += sum(got)
        print(f"  {s.name} done", flush=True)

    rows = [("commands naming room places (add/edit)", *groups)]
    rows.append(
        ("every place heard, any reading of any model", *(share(counts[g]["all"], counts[g]["n"]) for g in groups))
    )
    rows.append(
        ("every place heard, first model's readings", *(share(counts[g]["first"], counts[g]["n"]) for g in groups))
    )
    rows.append(("places heard", *(share(counts[g]["places_heard"], counts[g]["places"]) for g in groups)))
    if args.pipeline:
        acted = (share(counts[g]["right"], counts[g]["n"]) for g in groups)
        rows.append(("the pipeline (Talk held): acted right", *acted))
        for key, title in (
            ("lost_heard_first", "  lost, every place in the first prompted reading"),
            ("lost_heard_other", "  lost, heard only in another reading"),
            ("lost_unheard", "  lost, a place in no reading"),
        ):
            rows.append((title, *(str(counts[g][key]) for g in groups)))
            if key == "lost_heard_first":
                for at, why in LOST_AT.items():
                    rows.append((f"    {why}", *(str(counts[g]["first", at]) for g in groups)))
    title = f"hearing ceiling — {machine()}; a place heard: letters alike >= {args.ratio}, best of the room"
    print(table(rows, title))


if __name__ == "__main__":
    main()
