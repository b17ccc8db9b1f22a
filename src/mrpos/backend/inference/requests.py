"""Whether a sentence that names places was a request for beacons facing them: a calibrated model.

The sentence grammar (intent.py) reads constructions; a recogniser loses exactly the words they
are made of ("Place be confessing the printer" for "place a beacon facing the printer"), so a
grammar that vetoes on single words drops misheard requests. This model weighs the evidence
together instead: the grammar's constructions and vetoes as features (not as verdicts), the
words, word pairs, words two away and character n-grams around the names (names masked, so that
no room's words are learnt), how many places were named against the spots the pointer dwelt on,
and how well the audio scores the sentence with a misheard relation put in ("facing the" for
"be confessing the") against the sentence as heard, where extraction tried one and did not take it.

It is logistic regression, trained on transcripts as tiny.en and base *heard* generated speech
(tests/support/requestgen.py makes the data and fits the model; ``backend/data/request-model.json``
is what it writes, and a test refits it from the frozen data and compares). Its answer is a
probability; what is done with it depends on how the voice was captured (the thresholds
shipped with it): held Talk was addressed to the system, voice activity alone may have caught talk.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from enum import StrEnum
from functools import cache
from importlib import resources
from typing import Any

import numpy as np

from . import intent
from .spans import Transcript

MASK = "<place>"


class Capture(StrEnum):
    """How the client cut the voice: held Talk (addressed to the system) or voice activity alone."""

    HOLD = "hold"
    LISTENING = "listening"


class Decision(StrEnum):
    ACT = "act"
    ASK = "ask"
    IGNORE = "ignore"


@dataclass(frozen=True)
class Evidence:
    """What the model scores: the transcript as read (with any misheard relation put in), the
    places' token spans, the spots the pointer dwelt on (None: no pointer) and, where a misheard
    relation was tried and not put in, how well the audio supports the sentence with it against
    the sentence as read (nats, verify.support; None: none tried)."""

    text: str
    places: tuple[tuple[int, int], ...]
    pointed: int | None = None
    relation: float | None = None


# nats (verify.support) at which the audio's support for a misheard relation not put in is weighed
RELATION_CUTS = (-12.0, -8.0, -6.0, -4.0, -3.0, -2.0)


def _bucket(n: int, top: int) -> str:
    return str(n) if n < top else f"{top}+"


def features(e: Evidence) -> list[str]:
    """The evidence as named binary features."""
    t = Transcript(e.text)
    reading = intent.judge(t, list(e.places))
    out = [f"g:verdict={reading.verdict.value}"]
    if e.places and len(reading.targets) == len(e.places):
        out.append("g:all")
    for kind, veto in zip(reading.kinds, reading.vetoes, strict=True):
        out += [f"g:kind={kind}", f"g:veto={veto}", f"g:kind={kind}&veto={veto}"]
    in_place = {k for i, j in e.places for k in range(i, j)}
    seq: list[str] = []
    for k, norm in enumerate(t.norms):
        if k in in_place:
            if not seq or seq[-1] != MASK:
                seq.append(MASK)
        else:
            seq += norm.split()
    others = [w for w in seq if w != MASK]
    padded = ["<s>", *seq, "</s>"]
    out += [f"w:{w}" for w in seq]
    out += [f"b:{a}_{b}" for a, b in zip(padded, padded[1:], strict=False)]
    # The word two before a place and two after it, whatever lies between: "facing _ <place>",
    # "<place> _ broken" survive a misheard article, and a new phrasing keeps them more often than
    # its bigrams (template-grouped cross-validation: log loss lower on every one of 7 fold draws)
    wide = ["<s>", *padded, "</s>"]
    for k, w in enumerate(wide):
        if w == MASK:
            out += [f"s:{wide[k - 2]}_*_{MASK}", f"s:{MASK}_*_{wide[k + 2]}"]
    for w in others:
        s = f"#{w}#"
        out += [f"c:{s[i : i + 3]}" for i in range(len(s) - 2)]
    unknown = sum(w not in intent.COMMAND_VOCABULARY for w in others)
    out.append(f"x:other_words={_bucket(unknown, 4)}")
    out.append(f"x:words={_bucket(len(others), 8)}")
    if t.text.endswith("?"):
        out.append("x:question_mark")
    out.append(f"n:places={_bucket(len(e.places), 3)}")
    if e.relation is not None:
        # cumulative, so that each step up in the audio's support can only add its own weight
        out.append("a:relation_tried")
        out += [f"a:relation>={cut:g}" for cut in RELATION_CUTS if e.relation >= cut]
    if e.pointed is None or e.pointed == 0:
        out.append("p:none")
    elif len(e.places) == e.pointed:
        out.append("p:as_named")
    elif len(e.places) < e.pointed:
        out.append("p:more_spots")
    else:
        out.append("p:fewer_spots")
    return sorted(set(out))


@dataclass(frozen=True)
class Thresholds:
    """Probabilities above which a command the grammar took no place of acts, or is asked about,
    per capture; and below which a request the grammar took is talk-like (``doubt``): asked about
    when Talk was held, left alone when the voice was only overheard."""

    act_hold: float
    ask_hold: float
    act_listening: float
    ask_listening: float
    doubt: float = 0.0

    def decide(self, p: float, capture: Capture) -> Decision:
        act, ask = (
            (self.act_hold, self.ask_hold) if capture is Capture.HOLD else (self.act_listening, self.ask_listening)
        )
        if p >= act:
            return Decision.ACT
        return Decision.ASK if p >= ask else Decision.IGNORE


@dataclass(frozen=True)
class RequestModel:
    bias: float
    weights: dict[str, float]
    thresholds: Thresholds

    def probability(self, e: Evidence) -> float:
        z = self.bias + sum(self.weights.get(f, 0.0) for f in features(e))
        return 1.0 / (1.0 + math.exp(-z))

    def to_json(self, meta: dict[str, Any]) -> str:
        body = {
            "meta": meta,
            "bias": round(self.bias, 6),
            "thresholds": vars(self.thresholds),
            "weights": {k: round(v, 6) for k, v in sorted(self.weights.items())},
        }
        return json.dumps(body, indent=1, sort_keys=True) + "\n"

    @classmethod
    def from_json(cls, text: str) -> RequestModel:
        body = json.loads(text)
        return cls(float(body["bias"]), dict(body["weights"]), Thresholds(**body["thresholds"]))


MODEL_FILE = "request-model.json"


@cache
def shipped() -> RequestModel:
    """The model that ships in the wheel (backend/data)."""
    return RequestModel.from_json(resources.files("mrpos.backend.data").joinpath(MODEL_FILE).read_text())


# --- fitting ------------------------------------------------------------------------------------
MIN_COUNT = 2  # a feature seen fewer times in training is not learnt
# The prior's precision on each weight: the grid value with the lowest log loss on the validation
# rooms' phrasings that training never saw (python -m tests.support.requestgen tune).
L2 = 3.0


def fit(
    rows: list[tuple[Evidence, bool]], thresholds: Thresholds, l2: float = L2, without: tuple[str, ...] = ()
) -> RequestModel:
    """L2-regularised logistic regression over ``rows`` (evidence, was it a request), by L-BFGS.

    ``without``: kinds of feature (prefixes, "s:") left unlearnt, to measure what they add."""
    from scipy.optimize import minimize

    feats = [[f for f in features(e) if not f.startswith(without)] for e, _ in rows]
    counts: dict[str, int] = {}
    for fs in feats:
        for f in fs:
            counts[f] = counts.get(f, 0) + 1
    vocab = sorted(f for f, c in counts.items() if c >= MIN_COUNT)
    index = {f: k for k, f in enumerate(vocab)}
    x = np.zeros((len(rows), len(vocab)))
    for r, fs in enumerate(feats):
        for f in fs:
            if f in index:
                x[r, index[f]] = 1.0
    y = np.array([1.0 if ok else 0.0 for _, ok in rows])

    def loss(w: np.ndarray) -> tuple[float, np.ndarray]:
        z = x @ w[1:] + w[0]
        # log(1 + e^z) - y z, written to stay finite for large |z|
        nll = float(np.sum(np.logaddexp(0.0, z) - y * z))
        g = 1.0 / (1.0 + np.exp(-z)) - y
        grad = np.concatenate([[g.sum()], x.T @ g + l2 * w[1:]])
        return nll + 0.5 * l2 * float(w[1:] @ w[1:]), grad

    best = minimize(loss, np.zeros(len(vocab) + 1), jac=True, method="L-BFGS-B", options={"maxiter": 500})
    w = best.x
    return RequestModel(
        float(w[0]), {f: float(w[k + 1]) for f, k in index.items() if abs(w[k + 1]) >= 1e-4}, thresholds
    )
