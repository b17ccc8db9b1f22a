"""Label extraction strategies behind one interface.

- ``verified`` (the default): names written in the transcript, and spans that look or sound like
  one, each checked against the audio by the speech model (verify.py). From text alone (no
  audio, /v1/labels/extract) only names written out in full count.
- ``matcher``: fuzzy matching of the transcript's words against names and aliases (rapidfuzz),
  the text alone deciding.
- ``llm``: llama.cpp picks, from the places the transcript could support, those the command
  names; it can choose and order, never add a place nobody's words resemble.
- ``hybrid``: ``verified``, and the LLM is asked only when the pointer rested on more spots than
  places were found.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Protocol

from ..domain.state import LabelState
from ..settings import Strategy
from . import intent, matcher, requests, spans, verify
from .hearing import Hearing
from .spans import Form, Transcript
from .verify import SupportsJudging

# said in the answer when judging stopped at the command's deadline
CUT_SHORT = "no time left to check every word that sounds like a place"


class Judging(SupportsJudging, Protocol):
    """What an extractor asks of the command's hearing (command.Judge has it; tests script it):
    verify's judging, whether the deadline cut it short, and the other model's hearing, which
    checks the names one model rescored."""

    cut_short: bool

    def other(self) -> Hearing | None: ...


@dataclass(frozen=True)
class Extraction:
    labels: list[LabelState]
    method: str  # which strategy decided
    extract_s: float
    notes: list[str] = field(default_factory=list)
    unknown: list[str] = field(default_factory=list)  # places named that the room does not have
    named: int = 0  # places named, known or not: the spots the pointer should have rested on
    spots: list[int] | None = None  # for each label, which of the named places it is (0-based)
    # places were named but the sentence asked for no beacon facing them: why, for the answer
    not_asked: str | None = None
    evidence: requests.Evidence | None = None  # what the request model weighs (None: no place named)
    # how likely the request model finds it that the sentence asked for beacons (None: no place
    # named), and, where the grammar took fewer places than were named, what a request would make
    # (every place named, in spoken order)
    p_request: float | None = None
    as_request: Extraction | None = None

    @property
    def names(self) -> list[str]:
        return [label.name for label in self.labels]


class LabelExtractor(Protocol):
    def extract(
        self, text: str, labels: list[LabelState], judge: Judging | None = None, pointed: int | None = None
    ) -> Extraction:
        """``judge``: the command's hearing that ``text`` was read from (None: the text alone)."""
        ...


class LlmBackend(Protocol):
    def extract(
        self, text: str, names: list[str], aliases: dict[str, list[str]], deadline: float | None = None
    ) -> list[str]: ...


def forms_of(labels: list[LabelState]) -> list[Form]:
    return [
        Form(text, spans.normal(text), label.id)
        for label in labels
        for text in (label.name, *label.aliases)
        if spans.normal(text)
    ]


def _unknown(t: Transcript, known: list[tuple[int, int]]) -> list[tuple[int, int, str]]:
    """Place slots ("facing the piano") that no known place fills."""
    return [(i, j, t.span(i, j)) for i, j in spans.place_slots(t) if all(j <= a or b <= i for a, b in known)]


@dataclass(frozen=True)
class Asked:
    """What the grammar took of the places named, and the evidence the request model weighs."""

    found: list[verify.Mention]  # known places the sentence asks beacons to face
    unknown: list[tuple[int, int, str]]  # places it asks for that the room does not have
    not_asked: str | None  # why nothing was asked, when places were named
    evidence: requests.Evidence | None = None  # None: no place named
    # every place named, in spoken order, had the sentence been a request (the model's reading)
    all_found: list[verify.Mention] = field(default_factory=list)
    all_unknown: list[tuple[int, int, str]] = field(default_factory=list)


def _asked(
    t: Transcript,
    found: list[verify.Mention],
    unknown: list[tuple[int, int, str]],
    notes: list[str],
    judge: Judging | None = None,
    params: verify.Params = verify.CALIBRATED,
    pointed: int | None = None,
) -> Asked:
    """The places the sentence asks beacons to face (intent.py), known and unknown; the rest are
    dropped with a note.

    With ``judge``, a name the words do not relate is given one more chance: the words before
    it that look or sound like a relation ("pacing, but" for "facing the") are tried as one, and
    taken when the audio supports the sentence with it nearly as well as what was written.
    """
    named: list[tuple[int, int, str, verify.Mention | None]] = sorted(
        [(m.start, m.end, m.heard, m) for m in found] + [(i, j, u, None) for i, j, u in unknown],
        key=lambda x: x[0],
    )
    if not named:
        return Asked(found, unknown, None)
    spans_ = [(i, j) for i, j, _, _ in named]
    reading = intent.judge(t, spans_)
    # one misheard relation at a time, each guess judged on the sentence with the last one put in
    text = t
    support: float | None = None  # the audio's support for the likeliest relation not put in
    while judge is not None and len(reading.targets) < len(named):
        better, support = _relation_heard(text, spans_, reading, judge, params, notes)
        if better is None:
            break
        text, spans_, reading = better
    kept = [named[k] for k in reading.targets]
    dropped = [heard for k, (_, _, heard, _) in enumerate(named) if k not in reading.targets]
    if dropped:
        notes.append(", ".join(f"'{h}'" for h in dropped) + f" not taken as a place to face: {reading.why}")
    return Asked(
        [m for *_, m in kept if m is not None],
        [(i, j, u) for i, j, u, m in kept if m is None],
        None if reading.verdict is intent.Intent.REQUEST else reading.why,
        requests.Evidence(text.text, tuple(spans_), pointed, support),
        [m for *_, m in named if m is not None],
        [(i, j, u) for i, j, u, m in named if m is None],
    )


def _relation_heard(
    t: Transcript,
    places: list[tuple[int, int]],
    reading: intent.Reading,
    judge: Judging,
    params: verify.Params,
    notes: list[str],
) -> tuple[tuple[Transcript, list[tuple[int, int]], intent.Reading] | None, float | None]:
    """The sentence with the best-supported misheard relation put in, its places' spans and its
    reading (None when the audio supports none well enough, or there is no time left to ask it);
    and, when none was put in, how well the audio supported the best guess (None: none judged)."""
    guesses = []  # (text, places in it, reading of it, words replaced, relation)
    for k, (i, _) in enumerate(places):
        if k in reading.targets:
            continue
        for s, relation in intent.relation_guesses(t, i):
            text = Transcript(t.with_span(s, i, relation))
            shift = len(text) - len(t)
            moved = [(a + shift, b + shift) if a >= i else (a, b) for a, b in places]
            again = intent.judge(text, moved)
            if k in again.targets and len(again.targets) > len(reading.targets):
                guesses.append((text, moved, again, t.span(s, i), relation))
    guesses = guesses[: max(0, judge.affords(1 + len(guesses)) - 1)]
    if not guesses:
        return None, None
    base, *scored = judge.score([t.text] + [g[0].text for g in guesses])
    tokens = judge.tokens
    gains = [
        verify.support(base, sc, tokens(g[0].text) - tokens(t.text), params)
        for g, sc in zip(guesses, scored, strict=True)
    ]
    gain, (text, moved, again, words, relation) = max(zip(gains, guesses, strict=True), key=lambda x: x[0])
    if gain < params.relation_accept:
        return None, gain
    notes.append(f"'{words}' taken as '{relation}' ({gain:+.1f} nats)")
    return (text, moved, again), None


class VerifiedExtractor:
    def __init__(self, params: verify.Params = verify.CALIBRATED):
        self.params = params

    def extract(
        self, text: str, labels: list[LabelState], judge: Judging | None = None, pointed: int | None = None
    ) -> Extraction:
        started = time.perf_counter()
        by_id = {label.id: label for label in labels}
        t = Transcript(text)
        notes = []
        asking = intent.asking(t)
        if asking is not None:  # a question asks for no beacon, whatever it names: nothing to look for
            notes.append(f"not looked for places: {asking}")
        found = verify.mentions(t, forms_of(labels), judge if asking is None else None, self.params, pointed)
        heard_at = [(m.start, m.end) for m in found]  # dropped below or not, these words named a place
        rescored = any(m.how == verify.How.RESCORED for m in found)
        if judge is not None and rescored and (other := judge.other()) is not None:
            checked = verify.second_opinion(t, found, other.score_both, self.params)
            notes += [
                f"'{m.heard}' not taken as {by_id[m.label_id].name}: the second model does not hear it"
                for m in found
                if m not in checked
            ]
            found = checked
        if judge is not None and judge.cut_short:
            notes.append(CUT_SHORT)
        if pointed is not None:
            kept = verify.drop_repeated_clause(t, found, pointed)
            if len(kept) < len(found):
                notes.append("a clause whisper wrote twice was counted once")
            capped = verify.at_most(kept, max(pointed, 1))
            if len(capped) < len(kept):
                notes.append(f"{len(kept)} places heard for {pointed} pointed spots: kept the {len(capped)} best heard")
            found = capped
        for m in found:
            if m.how == verify.How.RESCORED:
                notes.append(f"'{m.heard}' taken as {by_id[m.label_id].name} ({m.support:+.1f} nats)")
        unknown = _unknown(t, heard_at)
        asked = _asked(t, found, unknown, notes, judge, self.params, pointed)
        not_asked = asked.not_asked or asking
        got = _extraction(by_id, asked.found, asked.unknown, started, notes, not_asked)
        if asked.evidence is None:
            return got
        p = requests.shipped().probability(asked.evidence)
        if len(asked.all_found) + len(asked.all_unknown) <= len(asked.found) + len(asked.unknown):
            return replace(got, evidence=asked.evidence, p_request=p)
        # the grammar took fewer places than were named: had it been a request, all of them
        alternative = _extraction(by_id, asked.all_found, asked.all_unknown, started, [], None)
        return replace(got, evidence=asked.evidence, p_request=p, as_request=alternative)


def weighed(got: Extraction, capture: requests.Capture) -> tuple[requests.Decision, Extraction]:
    """What comes of an extraction: the grammar's places are acted on; where it took none of the
    places named, the request model's probability decides (by how the voice was captured) whether
    every place named is acted on, asked about, or nothing is done."""
    thresholds = requests.shipped().thresholds
    if got.labels:
        if got.p_request is not None and got.p_request < thresholds.doubt:
            # the grammar's request, in words the model finds talk-like ("the coat rack faces the
            # water cooler"): asked about when held, left alone when only overheard
            held = capture is requests.Capture.HOLD
            return (requests.Decision.ASK if held else requests.Decision.IGNORE), got
        if _pointer_names_all(got):
            # the grammar lost a relation word ("one to load the kettle, dinner pantry, dinner
            # fridge" kept the kettle alone) but the pointer rested on as many spots as places
            # were named: where the model reads a request for all of them, they act — or, heard
            # only by voice activity and less sure, are asked about, not cut to the grammar's few
            decision = thresholds.decide(got.p_request or 0.0, capture)
            if decision is not requests.Decision.IGNORE:
                return decision, _as_request(got)
        return requests.Decision.ACT, got
    if got.as_request is None or got.p_request is None:
        return requests.Decision.IGNORE, got
    decision = thresholds.decide(got.p_request, capture)
    if decision is requests.Decision.IGNORE:
        return decision, got
    return decision, _as_request(got)


def _pointer_names_all(got: Extraction) -> bool:
    """Whether the pointer dwelt on one spot per place named, and the grammar took fewer."""
    other, evidence = got.as_request, got.evidence
    if other is None or evidence is None or evidence.pointed is None:
        return False
    return other.named == evidence.pointed != got.named


def _as_request(got: Extraction) -> Extraction:
    assert got.as_request is not None
    return replace(got.as_request, notes=got.notes, p_request=got.p_request, evidence=got.evidence)


def _extraction(
    by_id: dict[str, LabelState],
    found: list[verify.Mention],
    unknown: list[tuple[int, int, str]],
    started: float,
    notes: list[str],
    not_asked: str | None,
) -> Extraction:
    order = sorted([(m.start, True) for m in found] + [(i, False) for i, _, _ in unknown])
    spots = [k for k, (_, known) in enumerate(order) if known]
    return Extraction(
        [by_id[m.label_id] for m in found],
        Strategy.VERIFIED.value,
        time.perf_counter() - started,
        notes,
        [u for *_, u in unknown],
        len(order),
        spots,
        not_asked,
    )


def _only_if_asked(t: Transcript, labels: list[LabelState], got: Extraction) -> Extraction:
    """For strategies that read names without token spans (matcher, LLM): nothing at all when the
    sentence, read with the names written in it, asks for no beacon."""
    if not got.labels:
        return got
    written = [(i, j) for i, j, _ in verify.written(t, forms_of(labels))]
    reading = intent.judge(t, written)
    if not written or reading.verdict is intent.Intent.REQUEST:
        return got
    return Extraction([], got.method, got.extract_s, [*got.notes, reading.why], got.unknown, 0, None, reading.why)


class MatcherExtractor:
    def extract(
        self, text: str, labels: list[LabelState], judge: Judging | None = None, pointed: int | None = None
    ) -> Extraction:
        started = time.perf_counter()
        found = matcher.match(text, labels)
        t = Transcript(text)
        # the matcher's word indices are over the same normalised words, not tokens: unknowns by words
        named = [m.label.name for m in found]
        unknown = [u for *_, u in _unknown(t, []) if u not in {spans.normal(n) for n in named}]
        got = Extraction(
            [m.label for m in found],
            Strategy.MATCHER.value,
            time.perf_counter() - started,
            unknown=unknown,
            named=len(found) + len(unknown),
        )
        return _only_if_asked(t, labels, got)


# How closely some words must look or sound like a place for the LLM to be offered it: closer
# than verify's candidates (the LLM has no audio to check against).
SUPPORTED = 75.0


def supported(t: Transcript, labels: list[LabelState]) -> list[LabelState]:
    """Places some words of ``t`` look or sound like: all an LLM may choose from."""
    ids = set()
    for f in forms_of(labels):
        for _, _, text in t.spans(range(max(1, f.n_words - 1), f.n_words + 2)):
            if spans.likeness(text, f) >= SUPPORTED:
                ids.add(f.label_id)
                break
    return [label for label in labels if label.id in ids]


class LlmExtractor:
    def __init__(self, llm: LlmBackend, budget_s: float = 1.0):
        self.llm = llm
        self.budget_s = budget_s

    def extract(
        self, text: str, labels: list[LabelState], judge: Judging | None = None, pointed: int | None = None
    ) -> Extraction:
        started = time.perf_counter()
        choices = supported(Transcript(text), labels)
        by_name = {label.name: label for label in choices}
        notes = []
        names: list[str] = []
        if choices:
            names = self.llm.extract(
                text, list(by_name), {c.name: list(c.aliases) for c in choices}, deadline=started + self.budget_s
            )
            if time.perf_counter() - started > self.budget_s:
                notes.append(f"the LLM took over {self.budget_s:g} s and was stopped")
        found = [by_name[n] for n in names if n in by_name]
        got = Extraction(found, Strategy.LLM.value, time.perf_counter() - started, notes, named=len(found))
        return _only_if_asked(Transcript(text), labels, got)


class HybridExtractor:
    """``verified`` decides; the LLM is asked (among supported places) only when fewer places
    were found than the pointer rested on."""

    def __init__(self, llm: LlmExtractor, params: verify.Params = verify.CALIBRATED):
        self.verified = VerifiedExtractor(params)
        self.llm = llm

    def extract(
        self, text: str, labels: list[LabelState], judge: Judging | None = None, pointed: int | None = None
    ) -> Extraction:
        started = time.perf_counter()
        first = self.verified.extract(text, labels, judge, pointed)
        if pointed is None or len(first.labels) >= pointed or first.not_asked is not None:
            return first
        asked = self.llm.extract(text, labels, judge, pointed)
        if len(asked.labels) <= len(first.labels) or (pointed is not None and len(asked.labels) > pointed):
            return Extraction(
                first.labels,
                first.method,
                time.perf_counter() - started,
                first.notes + asked.notes,
                first.unknown,
                first.named,
            )
        return Extraction(
            asked.labels,
            Strategy.LLM.value,
            time.perf_counter() - started,
            first.notes + asked.notes + ["the LLM found more places than were verified"],
            first.unknown,
            max(first.named, len(asked.labels)),
        )
