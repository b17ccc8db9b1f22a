"""Where a command's recognition time goes: the encoder, the prompted greedy reading, and scoring
a given text against the same encoding.

Streaming the audio in cannot skip the final encode (whisper's encoder attends to the whole
window), but a reading drafted while the person still speaks could be checked at the end instead
of decoded again: this prints what each of the three costs, to size that before building it.
Each add/edit utterance of the sets is encoded once, read with the room's names as the prompt,
and its reading scored back; the first few are warm-up and not counted. No load is added.

Run: .venv/bin/python bench/stt_split.py [--sets shared,room2] [--warmup 3]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from _machine import machine, table  # noqa: E402
from voice_pipeline import counted_sets, ms, pct, room_labels, unlimited_settings  # noqa: E402

from mrpos.backend.inference.audio import decode_wav  # noqa: E402
from mrpos.backend.inference.listen import stt_prompt  # noqa: E402
from mrpos.backend.inference.models import Models  # noqa: E402

STAGES = (
    ("encode", "encoder over the command's window"),
    ("decode", "prompted greedy reading"),
    ("score", "scoring that reading back (one pass)"),
)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sets", default="shared,room2")
    ap.add_argument("--warmup", type=int, default=3)
    ap.add_argument("--corpus", type=Path, default=Path(tempfile.gettempdir()) / "mrpos-speech-corpus")
    args = ap.parse_args()
    settings = unlimited_settings()
    stt = Models(settings).stt
    times: dict[str, list[float]] = defaultdict(list)
    seen = 0
    for _, s in counted_sets(args.sets.split(","), args.corpus, {}):
        prompt = stt_prompt(room_labels(s))
        for u in s.utterances:
            if u.mode not in ("add", "edit"):
                continue
            audio = decode_wav(u.wav.read_bytes(), settings.max_audio_s)
            t0 = time.perf_counter()
            enc = stt.encode(audio)
            t1 = time.perf_counter()
            reading = stt.decode(enc, prompt)
            t2 = time.perf_counter()
            stt.score(enc, [reading.text], prompt)
            t3 = time.perf_counter()
            seen += 1
            if seen > args.warmup:
                for (key, _), span in zip(STAGES, (t1 - t0, t2 - t1, t3 - t2), strict=True):
                    times[key].append(span)
    rows = [("stage (tiny.en, idle)", "n", "p50", "p95", "max")]
    for key, what in STAGES:
        xs = times[key]
        rows.append((what, str(len(xs)), ms(pct(xs, 0.5)), ms(pct(xs, 0.95)), ms(max(xs, default=0.0))))
    title = f"recognition split — {machine()}; sets {args.sets}, first {args.warmup} excluded as warm-up"
    print(table(rows, title))


if __name__ == "__main__":
    main()
