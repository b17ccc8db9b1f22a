"""Label extraction strategies behind one interface: matcher, llm, hybrid (the default)."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Protocol

from ..domain.state import LabelState
from . import matcher


class Strategy(StrEnum):
    MATCHER = "matcher"
    LLM = "llm"
    HYBRID = "hybrid"


@dataclass(frozen=True)
class Extraction:
    labels: list[LabelState]
    method: str  # which strategy decided: "matcher" or "llm"
    extract_s: float
    notes: list[str] = field(default_factory=list)

    @property
    def names(self) -> list[str]:
        return [label.name for label in self.labels]


class LabelExtractor(Protocol):
    def extract(self, text: str, labels: list[LabelState], max_labels: int | None = None) -> Extraction: ...


class LlmBackend(Protocol):
    def extract(self, text: str, names: list[str], aliases: dict[str, list[str]]) -> list[str]: ...


class MatcherExtractor:
    def extract(self, text: str, labels: list[LabelState], max_labels: int | None = None) -> Extraction:
        started = time.perf_counter()
        found = matcher.match(text, labels)
        return Extraction([m.label for m in found], "matcher", time.perf_counter() - started)


# An LLM answer must be heard in the transcript: a label whose name or alias is not even
# loosely present is a guess, and a guess must never create a beacon or move a robot.
GROUNDED = 60.0


def _grounded(text: str, label: LabelState) -> bool:
    return matcher.best_score(text, label) >= GROUNDED


class LlmExtractor:
    def __init__(self, llm: LlmBackend):
        self.llm = llm

    def extract(self, text: str, labels: list[LabelState], max_labels: int | None = None) -> Extraction:
        started = time.perf_counter()
        by_name = {label.name: label for label in labels}
        names = self.llm.extract(text, list(by_name), {label.name: list(label.aliases) for label in labels})
        kept = [by_name[n] for n in names if _grounded(text, by_name[n])]
        notes = [] if len(kept) == len(names) else [f"dropped {len(names) - len(kept)} label(s) not heard in the text"]
        return Extraction(kept, "llm", time.perf_counter() - started, notes)


class HybridExtractor:
    """The matcher decides when it is sure; the LLM is asked only when it is not.

    Unsure: nothing matched, a match scored below matcher.SURE, or more places were named than
    the pointer rested on (``max_labels``), which hints at a misheard or doubled name.
    """

    def __init__(self, llm: LlmExtractor):
        self.matcher = MatcherExtractor()
        self.llm = llm

    def extract(self, text: str, labels: list[LabelState], max_labels: int | None = None) -> Extraction:
        started = time.perf_counter()
        found = matcher.match(text, labels)
        reasons = []
        if not found:
            reasons.append("the matcher found no label")
        if any(m.score < matcher.SURE for m in found):
            reasons.append("a match was fuzzy")
        if max_labels is not None and len(found) > max_labels:
            reasons.append(f"{len(found)} labels named for {max_labels} pointed spots")
        if not reasons:
            return Extraction([m.label for m in found], "matcher", time.perf_counter() - started)
        asked = self.llm.extract(text, labels, max_labels)
        if not asked.labels and found:
            # The LLM found nothing it could ground; the matcher's fuzzy answer is the better one.
            return Extraction([m.label for m in found], "matcher", time.perf_counter() - started, reasons)
        return Extraction(asked.labels, "llm", time.perf_counter() - started, reasons + asked.notes)
