"""Which of the room's places a command names, each checked against the audio itself.

Candidates come from the prompted transcript: names written out in full, and spans that look
or sound like a name ("lightboard" for whiteboard, "mat door" for back door). Whisper then
judges each candidate: the transcript with the name put in is scored against the transcript
as written (:meth:`Hearing.score_both`), once with the room's names as the prompt and once without,
and the two differences averaged: without the prompt the model's taste for common words
argues against every name, with it the prompt argues for every name.
A name written out (exactly, or spelled nearly right: "televison") is kept when the plain
(unprompted) reading has it too; when only the prompted reading has it, it must stand where a
place is expected ("facing the _") or in a sentence shaped like a command — the prompt makes
whisper write names into talk that is about something else ("bin, anyone see my keys"). Words
that merely look or sound like a name are tried only when the pointer rested on more spots than
written names fill, and a name is taken for them when the audio supports it nearly as well as
what was written, and clearly better than any other place of the room put into the same words
(only a name the words look or sound like is ever taken; the others are its rivals).

The user points at one spot per place, so a command never names more places than the pointer
rested on: the best-supported ones are kept, in spoken order.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum
from typing import Protocol

from . import spans
from .spans import Form, Transcript


@dataclass(frozen=True)
class Params:
    """Calibrated on the generated development split (bench/voice_pipeline.py), never on the
    held-out split or the shared recordings."""

    accept: float = -7.0  # nats: how much less likely than what was written a name may be
    # a rescored name must also be supported this well by the second model, when there is one
    accept_second: float = -4.0
    margin: float = 2.0  # nats: how much better than any other place for the same words
    token_bonus: float = 1.0  # nats per token a name adds: summed scores favour shorter texts
    looks: float = 60.0  # likeness (0-100) a span needs to be tried as a name
    looks_after_cue: float = 50.0  # ... when it stands where a place is expected ("facing the _")
    per_form: int = 3  # spans tried per name or alias
    # nats: how much less likely than what was written a sentence with a misheard relation put
    # in may be ("pacing, but window" -> "facing the window"; intent.py)
    relation_accept: float = -1.5


CALIBRATED = Params()  # the defaults: one shared instance, so that signatures need no call


class How(StrEnum):
    """How a name was found: written by both readings, by the prompted one only, or put in by
    rescoring what was written (the values are what an answer's notes say)."""

    BOTH = "both readings"
    PROMPTED = "prompted reading"
    RESCORED = "rescored"


@dataclass(frozen=True)
class Mention:
    label_id: str
    start: int  # token span in the transcript
    end: int
    heard: str  # the words as written
    how: How
    support: float  # nats: rescored names, how much less likely than what was written (<= 0)

    in_slot: bool = False  # right after a word that announces a place ("facing the", "and")
    form: str = ""  # rescored: the name or alias put in

    @property
    def rank(self) -> float:
        if self.how == How.BOTH:
            return 100.0
        if self.how == How.PROMPTED:
            return 60.0 if self.in_slot else 50.0
        return self.support

    @property
    def sure(self) -> bool:
        """So sure that more of these than pointed spots means the user named too many."""
        return self.how == How.BOTH or (self.how == How.PROMPTED and self.in_slot)


def support(
    base: tuple[float, float], changed: tuple[float, float], added_tokens: int = 0, p: Params = CALIBRATED
) -> float:
    """How much more likely (nats, < 0: less) the audio finds a changed text than what was written:
    the differences without the prompt and with it averaged (one argues against every name, the
    other for it), plus ``token_bonus`` per token the change adds (summed scores favour shorter
    texts)."""
    return ((changed[0] - base[0]) + (changed[1] - base[1])) / 2 + p.token_bonus * added_tokens


# Texts -> (log-likelihood without the prompt, with it), one pair per text.
Scorer = Callable[[list[str]], list[tuple[float, float]]]


class SupportsJudging(Protocol):
    """What finding names asks of a command's hearing (command.Judge has it; tests script it)."""

    def plain(self) -> Transcript | None:
        """The unprompted reading (None: there is none), decoded when first asked for."""
        ...

    def score(self, texts: list[str]) -> list[tuple[float, float]]:
        """Each text's log-likelihood for the audio without the prompt and with it."""
        ...

    def tokens(self, text: str) -> int: ...

    def affords(self, texts: int) -> int:
        """How many of so many texts :meth:`score` can still judge in time."""
        ...


def mentions(
    t: Transcript,
    forms: list[Form],
    judge: SupportsJudging | None = None,
    p: Params = CALIBRATED,
    enough: int | None = None,
) -> list[Mention]:
    """Places named in ``t`` (spoken order), in three phases: names written, corroborated by the
    plain reading, and rescored (words that look or sound like a name, judged against the audio).
    Without ``judge`` only the first, and every name written is kept.

    ``enough``: when that many names are written out where places are expected (one per pointed
    spot), nothing else is tried: the common, clear command costs neither the plain reading nor
    any scoring.
    """
    exact = spans.exact_mentions(t, forms)
    if enough is not None and sum(spans.after_cue(t, i) for i, _, _ in exact) >= enough:
        return [
            Mention(f.label_id, i, j, t.span(i, j), How.PROMPTED, 0.0, True)
            for i, j, f in exact
            if spans.after_cue(t, i)
        ]
    chosen = corroborated(t, written(t, forms, exact), judge.plain() if judge is not None else None, forms)
    # Words that only look or sound like a name are tried only for a spot the pointer rested on
    # that no written name fills: recovery where the pointing says a place is missing.
    if judge is None or not forms or (enough is not None and len(chosen) >= enough):
        return chosen
    return rescored(t, forms, chosen, judge, p)


def _covered(length: int, found: list[tuple[int, int, Form]]) -> list[bool]:
    """For each token of a transcript, whether one of ``found`` holds it."""
    taken = [False] * length
    for i, j, _ in found:
        for k in range(i, j):
            taken[k] = True
    return taken


def written(
    t: Transcript, forms: list[Form], exact: list[tuple[int, int, Form]] | None = None
) -> list[tuple[int, int, Form]]:
    """Names written out in full, and spelled nearly right ("televison") on the words no full name
    holds, in spoken order. ``exact``: the full ones, when already found."""
    exact = spans.exact_mentions(t, forms) if exact is None else exact
    spelled = [(i, j, f) for i, j, f, _ in spans.spelled_mentions(t, forms, _covered(len(t), exact))]
    return sorted(exact + spelled, key=lambda m: m[0])


def corroborated(
    t: Transcript, names: list[tuple[int, int, Form]], plain: Transcript | None, forms: list[Form]
) -> list[Mention]:
    """The written ``names``, each as both readings wrote it or the prompted one only. With the
    plain reading at hand, a name only the prompted one wrote is kept where a place is expected
    or in a sentence shaped like a command: the prompt writes names into talk."""
    in_plain: dict[str, int] = defaultdict(int)
    if plain is not None:
        for *_, f in written(plain, forms):
            in_plain[f.label_id] += 1
    chosen: list[Mention] = []
    shaped = spans.command_shaped(t)
    for i, j, f in names:
        how = How.PROMPTED
        if in_plain[f.label_id] > 0:
            in_plain[f.label_id] -= 1
            how = How.BOTH
        slot = spans.after_cue(t, i)
        if how == How.PROMPTED and plain is not None and not slot and not shaped:
            continue
        chosen.append(Mention(f.label_id, i, j, t.span(i, j), how, 0.0, slot))
    return chosen


def rescored(
    t: Transcript, forms: list[Form], chosen: list[Mention], judge: SupportsJudging, p: Params = CALIBRATED
) -> list[Mention]:
    """``chosen`` and the names taken for words no chosen name holds that look or sound like one,
    in spoken order. The likeliest-looking spans are tried first, as many as can be judged in
    time; a span whose rivals cannot be judged in time is not taken."""
    taken = [False] * len(t)
    for m in chosen:
        for k in range(m.start, m.end):
            taken[k] = True
    looked: list[tuple[float, int, int, Form]] = []
    for f in forms:
        looks = []
        for i, j, text in t.spans(range(max(1, f.n_words - 1), f.n_words + 2)):
            if any(taken[i:j]) or text == f.norm:
                continue
            like = spans.likeness(text, f)
            if like >= p.looks or (like >= p.looks_after_cue and spans.after_cue(t, i)):
                looks.append((like, i, j))
        looked += [(like, i, j, f) for like, i, j in sorted(looks, reverse=True)[: p.per_form]]
    looked.sort(key=lambda x: -x[0])  # stable: ties keep the room's order
    looked = looked[: max(0, judge.affords(1 + len(looked)) - 1)]  # what was written is judged too
    tried = [(i, j, f, t.with_span(i, j, f.text)) for _, i, j, f in looked]
    if not tried:
        return chosen
    base, *scored = judge.score([t.text] + [h for *_, h in tried])
    base_tokens = judge.tokens(t.text)

    def gain(h: str, s: tuple[float, float]) -> float:
        return support(base, s, judge.tokens(h) - base_tokens, p)

    pool = [Tried(gain(h, s), i, j, f, True) for (i, j, f, h), s in zip(tried, scored, strict=True)]
    # The other places are scored only for spans that would be taken: the common command that
    # needs no rescoring, or whose rescoring finds nothing, costs no more.
    challenged: set[tuple[int, int]] = set()
    while True:
        taken_now = _taken(t, pool, chosen, p)
        spans_now = {(m.start, m.end) for m in taken_now} - challenged
        if not spans_now:
            return sorted(chosen + taken_now, key=lambda m: m.start)
        challenged |= spans_now
        rivals = _rivals(t, [c for c in pool if (c.start, c.end) in spans_now], forms)
        texts = [t.with_span(i, j, f.text) for i, j, f in rivals]
        if judge.affords(len(texts)) < len(texts):
            pool = [c for c in pool if (c.start, c.end) not in spans_now]  # unchallenged: not taken
            continue
        pool += [
            Tried(gain(h, s), i, j, f, False) for (i, j, f), h, s in zip(rivals, texts, judge.score(texts), strict=True)
        ]


@dataclass(frozen=True)
class Tried:
    """A place put into a span of the transcript, and how well the audio supports it (nats)."""

    gain: float
    start: int
    end: int
    form: Form
    candidate: bool  # its spelling gave reason to try it; a rival only competes


def _taken(t: Transcript, pool: list[Tried], chosen: list[Mention], p: Params) -> list[Mention]:
    """The candidates taken: well supported, on words no other name holds, clearly ahead of
    every other place tried in the same words."""
    out: list[Mention] = []
    for c in sorted(pool, key=lambda c: -c.gain):
        if not c.candidate or c.gain < p.accept:
            continue
        if any(_overlap(c, m) for m in chosen + out):
            continue
        rivals = [r.gain for r in pool if r.form.label_id != c.form.label_id and _overlap(r, c)]
        if rivals and c.gain - max(rivals) < p.margin:
            continue
        i, j = c.start, c.end
        out.append(
            Mention(
                c.form.label_id, i, j, t.span(i, j), How.RESCORED, round(c.gain, 2), spans.after_cue(t, i), c.form.text
            )
        )
    return out


def _overlap(a: Tried | Mention, b: Tried | Mention) -> bool:
    """Whether two token spans share a token."""
    return not (a.end <= b.start or b.end <= a.start)


def _rivals(t: Transcript, taken: list[Tried], forms: list[Form]) -> list[tuple[int, int, Form]]:
    """Every other place of the room put into each span of ``taken``, as its likeliest-looking form.

    A rival is never taken itself (its spelling gave no reason to try it: "vron" is no window
    however the audio scores it), but words the audio fits as well to another place name
    neither: "un-shirt" (for armchair, in noise) is no window when "door" fits it better.
    """
    have = {(c.start, c.end, c.form.label_id) for c in taken}
    best: dict[tuple[int, int, str], tuple[float, Form]] = {}
    for i, j in sorted({(c.start, c.end) for c in taken}):
        text = t.span(i, j)
        for f in forms:
            key = (i, j, f.label_id)
            if key in have:
                continue
            like = spans.likeness(text, f)
            if key not in best or like > best[key][0]:
                best[key] = (like, f)
    return [(i, j, f) for (i, j, _), (_, f) in best.items()]


def second_opinion(t: Transcript, found: list[Mention], score: Scorer, p: Params = CALIBRATED) -> list[Mention]:
    """Rescored names the second model also supports; the others are dropped."""
    rescored = [m for m in found if m.how == How.RESCORED]
    if not rescored:
        return found
    base, *subs = score([t.text] + [t.with_span(m.start, m.end, m.form) for m in rescored])
    gains = [support(base, s) for s in subs]
    doubted = {id(m) for m, gain in zip(rescored, gains, strict=True) if gain < p.accept_second}
    return [m for m in found if id(m) not in doubted]


def at_most(found: list[Mention], n: int) -> list[Mention]:
    """At most ``n`` mentions, the best supported, in spoken order — except that sure ones are
    all kept: then the user did name more places than they pointed at, and must be told so
    rather than have some of them dropped."""
    if len(found) <= n:
        return found
    sure = [m for m in found if m.sure]
    rest = sorted((m for m in found if not m.sure), key=lambda m: (-m.rank, m.start))
    keep = sure + rest[: max(0, n - len(sure))]
    return sorted(keep, key=lambda m: m.start)


def drop_repeated_clause(t: Transcript, found: list[Mention], pointed: int | None) -> list[Mention]:
    """Whisper sometimes writes a clause twice; that is one place, not two, when the pointer
    says so (more places than spots pointed at)."""
    if pointed is None or len(found) <= pointed:
        return found
    copy = spans.repeated_clause(t)
    if copy is None:
        return found
    a, b = copy
    return [m for m in found if not (a <= m.start and m.end <= b)]
