"""What the recognisers leave of take, go and delete: how far the keyword rule can get on a set.

Every take/go/delete utterance of a set is read four ways: tiny.en and base, each plain (no
prompt) and steered (the keyword as the prompt). A reading *commands* when it leads a short
sentence with the keyword (keywords.commanded: within the first words, at most a few words). The
shipped rule acts only on plain readings (the steered one hears the keyword in words that merely
sound like it), so:

- said, and some plain reading commands: the share of keywords any rule on unsteered readings
  could act on — its ceiling;
- not said (near misses such as "fake" in take mode, and talk), and some plain reading commands:
  what even the strictest such rule acts on wrongly, unless it vetoes;
- the same with the steered readings counted: what acting on them would add, on both sides.

The shipped rule's own counts come beside them, and the curve of one threshold on the models'
probability of the keyword as the first word (both models' next-word log-probabilities summed, a
plain reading short enough), to show what trading near misses for keywords would cost. Counts
only; held-out utterances are never listed.

Run: .venv/bin/python bench/keyword_ceiling.py [--sets dev,near:dev:12,heldout,near:heldout:10]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from _machine import machine, table  # noqa: E402
from voice_pipeline import counted_sets, said_keyword, share, unlimited_settings  # noqa: E402

from mrpos.backend.inference import keywords  # noqa: E402
from mrpos.backend.inference.audio import decode_wav  # noqa: E402
from mrpos.backend.inference.command import Command, Kind  # noqa: E402
from mrpos.backend.inference.hearing import Hearing  # noqa: E402
from mrpos.backend.inference.models import Models  # noqa: E402
from mrpos.backend.inference.spans import words  # noqa: E402

THRESHOLDS = (-1.0, -2.0, -3.0, -4.0, -5.0, -6.0)
# prefixes the keyword may follow in a short command ("okay, go", "please delete this")
LEAD_INS = ("", "okay", "please")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sets", default="dev,near:dev:12,heldout,near:heldout:10")
    ap.add_argument("--corpus", type=Path, default=Path(tempfile.gettempdir()) / "mrpos-speech-corpus")
    args = ap.parse_args()
    settings = unlimited_settings()
    models = Models(settings)
    second = models.second_stt
    if second is None:
        sys.exit("the keyword ceiling needs the second model (MRPOS_STT_SECOND_MODEL)")
    groups = args.sets.split(",")
    counts: dict[str, defaultdict] = {}
    for c, s in counted_sets(groups, args.corpus, counts):
        for u in s.utterances:
            if u.mode in ("add", "edit"):
                continue
            side = "said" if said_keyword(u) else "not"
            kw = u.mode
            audio = decode_wav(u.wav.read_bytes(), settings.max_audio_s)
            first = Hearing.of(models.stt, audio, None)
            other = first.heard_by(second)
            hearings = (first, other)
            plain = [h.plain.text for h in hearings]
            steered = [h.reading(kw.capitalize() + ".").text for h in hearings]
            c[side] += 1
            c[side, "plain"] += any(keywords.commanded(kw, t) for t in plain)
            c[side, "any"] += any(keywords.commanded(kw, t) for t in (*plain, *steered))
            # the shipped rule on the same first hearing (its second model is heard afresh, as in service)
            shipped = keywords.judge(kw, Command(first, Kind.KEYWORD, models))
            c[side, "rule"] += shipped.verdict is keywords.Verdict.HEARD
            c[side, "rule_asked"] += shipped.verdict is keywords.Verdict.DOUBTFUL
            spellings = keywords.spellings(kw)
            odds = sum(max(h.next_word_logprob(list(LEAD_INS), spellings)) for h in hearings)
            short = len(words(plain[0])) <= keywords.MAX_COMMAND_WORDS
            for t in THRESHOLDS:
                c[side, t] += short and odds >= t
        print(f"  {s.name}: done", flush=True)

    rows = [("take/go/delete utterances", *groups)]
    for side, title in (("said", "keyword said"), ("not", "keyword not said (near misses, talk)")):
        rows.append((title, *(str(counts[g][side]) for g in groups)))
        for key, what in (
            ("rule", "  the shipped rule acts"),
            ("rule_asked", "  the shipped rule asks again"),
            ("plain", "  a plain reading commands (ceiling of unsteered rules)"),
            ("any", "  any reading commands, steered ones too"),
        ):
            rows.append((what, *(share(counts[g][side, key], counts[g][side]) for g in groups)))
    rows.append(("one threshold on both models' odds of the keyword first: said / not said acted", *[""] * len(groups)))
    for t in THRESHOLDS:
        cells = (f"{share(counts[g]['said', t], counts[g]['said'])} / {counts[g]['not', t]}" for g in groups)
        rows.append((f"  >= {t:.0f} nats", *cells))
    print(table(rows, f"keyword ceiling — {machine()}; first model tiny.en, second {settings.stt_second_model}"))


if __name__ == "__main__":
    main()
