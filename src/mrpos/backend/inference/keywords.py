"""The keyword guard for Take, Go and Delete: no keyword, no action.

Background talk must never move a robot or delete a beacon, so a mode acts only when its own
keyword was heard in a reading that nothing steered: whisper's plain reading of the audio, or,
when that misses it, a second, larger model's plain reading. A reading steered toward the
keyword (the keyword as whisper's prompt) hears it far more often but also hears it in words
that merely sound alike ("the lead" as "delete"); when only that reading has it, the answer is
to ask again, never to act. And when the first model heard it, the second (when there is time
for it) must not find that word improbable at the same place: one model alone hears "fake" as
"take" in noise more often than both do.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from .command import Command
from .spans import Transcript, words

# The keyword and its inflections: "deleted" for "delete it" is the same command.
FORMS: dict[str, frozenset[str]] = {
    "take": frozenset({"take", "takes", "taking", "taken", "took"}),
    "go": frozenset({"go", "goes", "going"}),
    "delete": frozenset({"delete", "deletes", "deleted", "deleting"}),
    # the answer to "a beacon facing the X? say yes" (not "okay": a filler that leads talk too)
    "yes": frozenset({"yes", "yeah", "yep", "yup", "sure"}),
}
DECLINED = frozenset({"no", "nope", "not", "don't", "cancel", "stop", "wait"})
CONSENTS = (("do", "it"), ("go", "ahead"), ("please", "do"))


def consented(text: str) -> bool:
    """Whether a plain reading answers yes ("yes please", "do it") and nothing in it says no."""
    w = words(text)
    if any(x in DECLINED for x in w) or len(w) > MAX_COMMAND_WORDS:
        return False
    return commanded("yes", text) or any(tuple(w[i : i + 2]) in CONSENTS for i in range(min(LEADS_WITHIN, len(w))))


class Verdict(StrEnum):
    HEARD = "heard"
    DOUBTFUL = "doubtful"  # only a steered reading had it: ask again
    ABSENT = "absent"


@dataclass(frozen=True)
class Judgement:
    verdict: Verdict
    heard: str  # the reading the verdict rests on
    how: str  # which reading


# A command is short and leads with its keyword ("go", "okay, go", "please delete this one");
# a sentence that only has the word in it ("I think we should go") is talk, not a command.
LEADS_WITHIN = 3
MAX_COMMAND_WORDS = 6


# Log-probability (nats) below which the second model's doubt stops an action the first model's
# reading asked for: about 5 %, calibrated on the generated development split.
DOUBTED_BELOW = -3.0


def spellings(keyword: str) -> list[str]:
    return [s for form in sorted(FORMS[keyword]) for s in (form, form.capitalize())]


def before_keyword(keyword: str, text: str) -> list[str]:
    """The text before each place where ``keyword`` leads ``text``, as written."""
    t = Transcript(text)
    return [" ".join(t.tokens[:i]) for i in range(min(LEADS_WITHIN, len(t))) if heard(keyword, t.tokens[i])]


def heard(keyword: str, text: str) -> bool:
    return any(w in FORMS[keyword] for w in words(text))


def commanded(keyword: str, text: str) -> bool:
    w = words(text)
    if keyword == "go" and tour(text):
        return True
    return len(w) <= MAX_COMMAND_WORDS and any(x in FORMS[keyword] for x in w[:LEADS_WITHIN])


# A tour — "go through all of them", "visit them in order" — asks for every beacon in turn rather
# than the one pointed at. It is a Go that says what it covers, so it may run a few words longer,
# and "visit" leads it as well as "go". It must be about the beacons and nothing else: a tour word
# (all, each, in order, ...) and, but for one word a recogniser may have garbled, only the words a
# tour is said with — so "go and get all the chairs from the hall" stays talk.
TOUR_WORDS = 9
_TOUR_VERBS = FORMS["go"] | {"visit", "visits", "visiting"}
_TOUR_CUES = frozenset({"all", "every", "each", "everything", "route", "tour"})
_TOUR_PHRASES = (("in", "order"), ("in", "turn"), ("one", "by", "one"), ("one", "after"))
_TOUR_SAID_WITH = (
    _TOUR_VERBS
    | _TOUR_CUES
    | frozenset(
        "through to round around of them the these those one ones in order turn by after another other "
        "beacons beacon goals stops points markers please now okay ok so and then robot do start".split()
    )
)


def tour(text: str) -> bool:
    """Whether a Go asks for every beacon in order."""
    w = words(text)
    if len(w) > TOUR_WORDS or not any(x in _TOUR_VERBS for x in w[:LEADS_WITHIN]):
        return False
    if sum(x not in _TOUR_SAID_WITH for x in w) > (1 if len(w) >= 4 else 0):
        return False
    runs = {tuple(w[i : i + n]) for n in (2, 3) for i in range(len(w) - n + 1)}
    return any(x in _TOUR_CUES for x in w) or any(p in runs for p in _TOUR_PHRASES)


def judge(keyword: str, command: Command) -> Judgement:
    """Was ``keyword`` said? The second model is heard only when needed."""
    hearing = command.first
    plain = hearing.plain.text
    if commanded(keyword, plain):
        other = command.second()
        if other is not None:
            odds = max(other.next_word_logprob(before_keyword(keyword, plain), spellings(keyword)), default=0.0)
            # A doubt is the second model's preference at the first model's place; its own plain
            # reading, made only then, may still lead with the keyword: two unsteered readings
            # agreeing is the evidence the doubt asks for.
            if odds < DOUBTED_BELOW:
                if not commanded(keyword, other.plain.text):
                    return Judgement(Verdict.DOUBTFUL, plain, f"the second model doubts it ({odds:.1f} nats)")
                return Judgement(Verdict.HEARD, plain, "both models' plain readings")
        return Judgement(Verdict.HEARD, plain, "plain reading")
    if heard(keyword, plain):
        return Judgement(Verdict.DOUBTFUL, plain, "said inside a longer sentence")
    other = command.second()
    if other is not None and commanded(keyword, other.plain.text):
        return Judgement(Verdict.HEARD, other.plain.text, "second model's plain reading")
    steered = hearing.reading(keyword.capitalize() + ".").text
    if heard(keyword, steered):
        return Judgement(Verdict.DOUBTFUL, plain, "steered reading only")
    return Judgement(Verdict.ABSENT, plain, "plain reading")
