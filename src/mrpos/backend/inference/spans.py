"""Transcripts as words: where a place's name stands, what sounds like it, and texts with it put in.

Pure text, no models. A transcript is kept as its whitespace-separated tokens (as whisper wrote
them, with case and punctuation) so that a name can be put in place of a span and the result
still reads like whisper's own writing; matching uses the tokens' normalised words.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass

import jellyfish
from rapidfuzz import fuzz

_WORD = re.compile(r"[a-z0-9']+")
_TRAILING = re.compile(r"[,.;:!?…]+$")
_SENTENCE_END = re.compile(r"[.!?…]$")  # a token that ends a sentence


def words(text: str) -> list[str]:
    """Lower-case words of ``text``, punctuation dropped ("TV," -> "tv")."""
    return _WORD.findall(text.lower())


def normal(text: str) -> str:
    return " ".join(words(text))


@dataclass(frozen=True)
class Form:
    """One way of saying a place: its name or an alias, normalised, with the label it names."""

    text: str  # as the user wrote it ("TV")
    norm: str  # "tv"
    label_id: str

    @property
    def n_words(self) -> int:
        return len(self.norm.split())


class Transcript:
    """A transcript's tokens, each with its normalised words."""

    def __init__(self, text: str):
        self.text = text.strip()
        self.tokens = self.text.split()
        self.norms = [normal(t) for t in self.tokens]

    def __len__(self) -> int:
        return len(self.tokens)

    def span(self, i: int, j: int) -> str:
        return " ".join(n for n in self.norms[i:j] if n)

    def spans(self, lengths: range) -> Iterator[tuple[int, int, str]]:
        """(start, end, normalised text) of every span of ``lengths`` tokens that holds a word."""
        for i in range(len(self.tokens)):
            for n in lengths:
                j = i + n
                if j > len(self.tokens):
                    break
                text = self.span(i, j)
                if text and self.norms[i] and self.norms[j - 1]:
                    yield i, j, text

    def with_span(self, i: int, j: int, replacement: str) -> str:
        """The transcript with tokens ``i:j`` replaced, keeping how whisper wrote the place.

        A capital at a sentence's start stays (whisper's model scores "Take." far above "take."
        there), and so does the punctuation after the span. Inside a sentence the place is
        written as the room spells it: whisper capitalises what it took for a name or a letter
        ("facing the K-tail."), and "the Kettle." scored 10 nats below "the kettle.".
        """
        first, last = self.tokens[i], self.tokens[j - 1]
        new = replacement
        starts = i == 0 or bool(_SENTENCE_END.search(self.tokens[i - 1]))
        if starts and first[:1].isupper() and new[:1].islower():
            new = new[0].upper() + new[1:]
        tail = _TRAILING.search(last)
        if tail and not _TRAILING.search(new):
            new += tail.group(0)
        return " ".join([*self.tokens[:i], new, *self.tokens[j:]])

    def find(self, form: Form) -> list[tuple[int, int]]:
        """Where ``form`` is written word for word (token boundaries)."""
        target = form.norm
        out = []
        for i, j, text in self.spans(range(1, form.n_words + 1)):
            if text == target:
                out.append((i, j))
        return out


def exact_mentions(t: Transcript, forms: list[Form]) -> list[tuple[int, int, Form]]:
    """Every place written out in full, longest forms first, no token used twice, in spoken order."""
    used = [False] * len(t)
    out = []
    for form in sorted(forms, key=lambda f: -len(f.norm)):
        for i, j in t.find(form):
            if not any(used[i:j]):
                out.append((i, j, form))
                for k in range(i, j):
                    used[k] = True
    return sorted(out, key=lambda m: m[0])


# A span spelled this much like a name (rapidfuzz ratio) is that name without asking the audio:
# "televison", "white board", "teachers desk". Shorter names must be written exactly.
SPELLED = 80.0
SPELLED_MIN_CHARS = 4


def spelled_mentions(t: Transcript, forms: list[Form], taken: list[bool]) -> list[tuple[int, int, Form, float]]:
    """Names written nearly right, best first taken, no token used twice (nor any in ``taken``)."""
    found = []
    for f in forms:
        if len(f.norm.replace(" ", "")) < SPELLED_MIN_CHARS:
            continue
        for i, j, text in t.spans(range(max(1, f.n_words - 1), f.n_words + 2)):
            r = fuzz.ratio(text, f.norm)
            if r >= SPELLED and text != f.norm:
                found.append((r, -(j - i), i, j, f))
    used = list(taken)
    out = []
    for r, _, i, j, f in sorted(found, key=lambda x: (-x[0], x[1], x[2])):
        if not any(used[i:j]):
            out.append((i, j, f, r))
            for k in range(i, j):
                used[k] = True
    return sorted(out, key=lambda m: m[0])


def phonetic(text: str) -> str:
    return "".join(jellyfish.metaphone(w) for w in text.split())


def likeness(span: str, form: Form) -> float:
    """How much ``span`` looks or sounds like ``form`` (0-100): spelling or metaphone code."""
    spelled = fuzz.ratio(span, form.norm)
    if len(form.norm.replace(" ", "")) < 4:  # "tv": a short code matches anything
        return spelled
    return max(spelled, fuzz.ratio(phonetic(span), phonetic(form.norm)))


# Words after which a place's name is expected ("facing the X", "toward X", "and the X").
CUES = frozenset("the a an facing face faces toward towards at to by near and then".split())


def after_cue(t: Transcript, i: int) -> bool:
    return i > 0 and bool(t.norms[i - 1]) and t.norms[i - 1].split()[-1] in CUES


# Words a command to place or move a beacon is made of; talk about something else rarely has one.
COMMAND_WORDS = frozenset(
    """facing face faces toward towards looking pointing oriented here there put place make add create
    mark set move shift bring turn spot beacon goal marker point one two three 1 2 3""".split()
)


def command_shaped(t: Transcript) -> bool:
    return any(w in COMMAND_WORDS for n in t.norms for w in n.split())


def repeated_clause(t: Transcript, min_words: int = 3) -> tuple[int, int] | None:
    """(start, end) of a clause written twice in a row: whisper's loop, not the speaker's.

    The second copy's tokens are returned; None when nothing repeats.
    """
    norms = t.norms
    n = len(norms)
    for size in range(n // 2, min_words - 1, -1):
        for i in range(0, n - 2 * size + 1):
            if (
                norms[i : i + size] == norms[i + size : i + 2 * size]
                and sum(1 for w in norms[i : i + size] if w) >= min_words
            ):
                return i + size, i + 2 * size
    return None


# "facing the X", "toward the X", "looking at the X"; then ", the Y" / "and the Y" for lists.
DIRECTIONS = frozenset("facing face faces toward towards at to oriented looking pointing".split())
LIST_JOINS = frozenset("and then".split())
ARTICLES = frozenset("the a an".split())
_STOPS = frozenset("and then please here there now one another this that it so but or".split())


def place_slots(t: Transcript, max_words: int = 3) -> list[tuple[int, int]]:
    """Token spans where a place is named by the shape of the sentence, known place or not.

    A slot is the noun phrase after a direction ("facing the piano") or after a list join that
    follows a slot ("..., and the bathtub"). Used to say which named places the room lacks and to
    keep each named place at its own pointed spot; never to accept a name.
    """
    out: list[tuple[int, int]] = []
    n = len(t)
    i = 0
    while i < n:
        w = t.norms[i]
        prev = t.norms[i - 1].split()[-1] if i > 0 and t.norms[i - 1] else ""
        listing = bool(out) and out[-1][1] >= i - 2 and (prev in LIST_JOINS or t.tokens[i - 1].endswith(","))
        if w in ARTICLES and (prev in DIRECTIONS or listing):
            j = i + 1
            while j < n and j - i - 1 < max_words and t.norms[j] and t.norms[j] not in _STOPS:
                j += 1
                if _TRAILING.search(t.tokens[j - 1]):
                    break
            if j > i + 1:
                out.append((i + 1, j))
                i = j
                continue
        i += 1
    return out
