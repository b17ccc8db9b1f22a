"""Deterministic label extraction: fuzzy matching of label names and aliases in the transcript."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

from rapidfuzz import fuzz

from ..domain.state import LabelState
from .spans import words

MAX_SPAN = 3  # words: the longest spoken form of a name we look for ("the coffee machine" is 2 + article)
ACCEPT = 80.0  # rapidfuzz ratio (0-100) a span needs to count as naming a label
EXACT_ONLY_BELOW = 4  # characters: short names ("TV") must match exactly; fuzzily they match noise


@dataclass(frozen=True)
class Match:
    label: LabelState
    score: float
    start: int  # word index in the transcript
    end: int
    heard: str


def _phrases(labels: list[LabelState]) -> list[tuple[str, int, LabelState]]:
    """(normalised form, word count, label) for every name and alias."""
    out = []
    for label in labels:
        for form in (label.name, *label.aliases):
            w = words(form)
            if w:
                out.append((" ".join(w), len(w), label))
    return out


def _score(span: str, phrase: str) -> float:
    if len(phrase.replace(" ", "")) < EXACT_ONLY_BELOW:
        return 100.0 if span == phrase else 0.0
    return fuzz.ratio(span, phrase)


def _spans(tokens: list[str]) -> Iterator[tuple[int, int, str]]:
    for start in range(len(tokens)):
        for length in range(1, MAX_SPAN + 1):
            if start + length > len(tokens):
                break
            yield start, length, " ".join(tokens[start : start + length])


def match(text: str, labels: list[LabelState]) -> list[Match]:
    """Labels named in ``text``, in spoken order; a label named twice appears twice.

    Every span of 1-3 words is scored against every name and alias whose word count is within one
    of the span's; the best-scoring spans are taken greedily so that no word is used twice.
    """
    tokens = words(text)
    phrases = _phrases(labels)
    candidates: list[Match] = []
    for start, length, span in _spans(tokens):
        for phrase, n_words, label in phrases:
            if abs(n_words - length) > 1:
                continue
            score = _score(span, phrase)
            if score >= ACCEPT:
                candidates.append(Match(label, score, start, start + length, span))
    # Best score first; on ties the span closest to the phrase's own length, then the earlier one.
    candidates.sort(key=lambda m: (-m.score, -(m.end - m.start), m.start))
    used = [False] * len(tokens)
    chosen: list[Match] = []
    for m in candidates:
        if not any(used[m.start : m.end]):
            chosen.append(m)
            for i in range(m.start, m.end):
                used[i] = True
    return sorted(chosen, key=lambda m: m.start)
