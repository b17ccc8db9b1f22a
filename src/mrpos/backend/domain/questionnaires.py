"""The two questionnaires of the paper's study, scored as their authors define them.

SUS (Brooke 1996): ten items answered 1-5; odd items are worded for the system, even items
against it, so they count ``answer - 1`` and ``5 - answer``; the sum times 2.5 is 0-100.
NASA-TLX (Hart & Staveland 1988): six subscales rated 0-100 in steps of 5; the raw TLX is their
mean; the weighted TLX weighs each by how often it was chosen in the 15 pairwise comparisons of
the six (the weights sum to 15).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum
from itertools import combinations

from .errors import InvalidInput


class Instrument(StrEnum):
    SUS = "sus"
    NASA_TLX = "nasa-tlx"
    # answered once per participant (no condition): who they are as the paper reports them, and
    # which method they preferred at the end, and why
    DEMOGRAPHICS = "demographics"
    OVERALL = "overall"


PER_PARTICIPANT = frozenset({Instrument.DEMOGRAPHICS, Instrument.OVERALL})
# demographics: age in years, then prior experience with ROS and with VR/AR/MR, 1 (none) to 5 (expert)
DEMOGRAPHIC_ITEMS = ("age", "ros experience", "vr/ar/mr experience")
EXPERIENCE = range(1, 6)


SUS_ITEMS = 10
TLX_SUBSCALES = ("mental", "physical", "temporal", "performance", "effort", "frustration")
# the pairs a weighted TLX asks about, in the order its 15 answers come
TLX_PAIRS: tuple[tuple[str, str], ...] = tuple(combinations(TLX_SUBSCALES, 2))


@dataclass(frozen=True, slots=True)
class Score:
    """An answer sheet's score (0-100); a TLX also gives its raw mean when it was weighted."""

    score: float
    raw: float | None = None


def item_names(instrument: Instrument) -> list[str]:
    match instrument:
        case Instrument.SUS:
            return [f"item {k}" for k in range(1, SUS_ITEMS + 1)]
        case Instrument.NASA_TLX:
            return list(TLX_SUBSCALES)
        case Instrument.DEMOGRAPHICS:
            return list(DEMOGRAPHIC_ITEMS)
        case Instrument.OVERALL:
            return ["preferred method"]


def answered(instrument: Instrument, answers: Sequence[int | None], pairs: Sequence[str | None] | None) -> None:
    """Refuses a sheet with an item left unanswered, naming the first one: no item has a default."""
    names = item_names(instrument)
    for name, a in zip(names, answers, strict=False):
        if a is None:
            raise InvalidInput(f"{instrument.value}: {name} is unanswered; every item needs an answer")
    for k, chosen in enumerate(pairs or (), start=1):
        if chosen is None:
            raise InvalidInput(f"{instrument.value}: pairwise choice {k} is unanswered; every pair needs a choice")


def sus(answers: Sequence[int]) -> Score:
    if len(answers) != SUS_ITEMS:
        raise InvalidInput(f"SUS has {SUS_ITEMS} items; {len(answers)} answers were given")
    if any(type(a) is not int or not 1 <= a <= 5 for a in answers):
        raise InvalidInput("each SUS answer is a whole number from 1 (strongly disagree) to 5 (strongly agree)")
    # items 1, 3, 5, 7, 9 (index 0, 2, ...) are the positive ones
    return Score(2.5 * sum(a - 1 if i % 2 == 0 else 5 - a for i, a in enumerate(answers)))


def nasa_tlx(ratings: Sequence[int], pairs: Sequence[str] | None = None) -> Score:
    """``ratings``: the six subscales in :data:`TLX_SUBSCALES` order. ``pairs``: for a weighted
    TLX, the subscale chosen in each of :data:`TLX_PAIRS`, in that order."""
    if len(ratings) != len(TLX_SUBSCALES):
        raise InvalidInput(
            f"NASA-TLX rates {len(TLX_SUBSCALES)} subscales ({', '.join(TLX_SUBSCALES)}); got {len(ratings)}"
        )
    if any(type(r) is not int or not 0 <= r <= 100 or r % 5 for r in ratings):
        raise InvalidInput("each NASA-TLX rating is 0 to 100 in steps of 5")
    raw = sum(ratings) / len(ratings)
    if pairs is None:
        return Score(raw)
    if len(pairs) != len(TLX_PAIRS):
        raise InvalidInput(f"a weighted NASA-TLX has {len(TLX_PAIRS)} pairwise choices; got {len(pairs)}")
    for chosen, pair in zip(pairs, TLX_PAIRS, strict=True):
        if chosen not in pair:
            raise InvalidInput(f"the choice between {pair[0]} and {pair[1]} must be one of them, not {chosen!r}")
    weights = Counter(pairs)
    weighted = sum(r * weights[s] for r, s in zip(ratings, TLX_SUBSCALES, strict=True)) / len(TLX_PAIRS)
    return Score(weighted, raw=raw)


def demographics(answers: Sequence[int]) -> None:
    if len(answers) != len(DEMOGRAPHIC_ITEMS):
        raise InvalidInput(f"demographics has {len(DEMOGRAPHIC_ITEMS)} items ({', '.join(DEMOGRAPHIC_ITEMS)})")
    age, *experience = answers
    if type(age) is not int or not 18 <= age <= 120:
        raise InvalidInput("age is a whole number of years, 18 to 120 (participants are adults)")
    if any(type(e) is not int or e not in EXPERIENCE for e in experience):
        raise InvalidInput("prior experience is a whole number from 1 (none) to 5 (expert)")


def overall(answers: Sequence[int], conditions: Sequence[str]) -> None:
    """The method preferred, by its index in the study's conditions."""
    if len(answers) != 1 or type(answers[0]) is not int or not 0 <= answers[0] < len(conditions):
        raise InvalidInput(f"the overall questionnaire names one preferred method: 0 to {len(conditions) - 1}")
