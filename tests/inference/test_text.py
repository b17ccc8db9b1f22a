"""Matcher and keyword guard: pure text, no models."""

import pytest

from backend.domain.geometry import Vec3
from backend.domain.state import LabelState
from backend.inference import keywords, matcher


def lab(name, *aliases):
    return LabelState(id=name, name=name, aliases=aliases, position=Vec3(0, 0, 0), version=1, deleted=False,
                      created_by="t", created_seq=1, updated_seq=1, created_at="", updated_at="")


ROOM = [lab("tissue box"), lab("chair"), lab("water bottle"), lab("coffee machine"),
        lab("flower pot", "flowerpot", "plant pot"), lab("television", "TV", "telly")]


def names(text):
    return [m.label.name for m in matcher.match(text, ROOM)]


@pytest.mark.parametrize(
    "text, expected",
    [
        ("make an object here facing the tissue box", ["tissue box"]),
        ("One facing the chair, one facing the coffee machine, and one facing the TV.", ["chair", "coffee machine", "television"]),
        ("one towards the television, one towards the chair and one towards the tissue box", ["television", "chair", "tissue box"]),
        ("Make one facing the flowerpot and another one facing the coffee machine.", ["flower pot", "coffee machine"]),
        ("put one by the plant pot", ["flower pot"]),
        ("face the chair, then the chair again", ["chair", "chair"]),  # repeats only when spoken
        ("one facing but chair", ["chair"]),
        ("Place a market here facing the televison.", ["television"]),  # fuzzy
        ("I wonder what is for lunch today?", []),
        ("make one here facing the piano", []),
        ("tv", ["television"]),
        ("it is the tea with ice", []),  # short alias: never fuzzy ("tea" is not "TV")
        ("", []),
    ],
)
def test_matcher_finds_named_labels_in_spoken_order(text, expected):
    assert names(text) == expected


def test_matcher_uses_each_word_once_and_reports_scores():
    [m] = matcher.match("the coffee machine", ROOM)
    assert m.label.name == "coffee machine" and m.score == 100 and m.heard == "coffee machine"
    fuzzy = matcher.match("the cofee machine", ROOM)[0]
    assert matcher.ACCEPT <= fuzzy.score < 100


@pytest.mark.parametrize(
    "keyword, text, heard",
    [
        ("go", "Go!", True), ("go", "go there", True), ("go", "No.", False), ("go", "I want to know", False),
        ("go", "let's eat lunch", False), ("delete", "Delete.", True), ("delete", "dilete it", True),
        ("delete", "the lead", False), ("take", "Take.", True), ("take", "Tech.", True), ("take", "table", False),
    ],
)
def test_keyword_guard(keyword, text, heard):
    assert keywords.heard(keyword, text) is heard
