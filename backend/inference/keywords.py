"""The keyword guard for Take, Go and Delete: no keyword, no action.

Background talk must never move a robot or delete a beacon, so a mode acts only when its own
keyword (or a close variant of it) was heard.
"""

from __future__ import annotations

from rapidfuzz import fuzz

from .matcher import words

# Inflections, plus what whisper tiny.en was seen to write for the bare word in the shared corpus.
VARIANTS: dict[str, frozenset[str]] = {
    "take": frozenset({"take", "takes", "taking", "taken", "took", "tech"}),
    "go": frozenset({"go", "goes", "going", "gogo"}),
    "delete": frozenset({"delete", "deletes", "deleted", "deleting"}),
}
# Only long keywords are matched fuzzily: a two-letter "go" is one letter from "no" and "so".
FUZZY_MIN_LEN = 5
FUZZY_SCORE = 80.0


def heard(keyword: str, text: str) -> bool:
    variants = VARIANTS[keyword]
    for w in words(text):
        if w in variants:
            return True
        if len(keyword) >= FUZZY_MIN_LEN and fuzz.ratio(w, keyword) >= FUZZY_SCORE:
            return True
    return False
