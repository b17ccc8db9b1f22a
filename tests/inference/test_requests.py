"""The request model: its features, its file (what the script makes from the frozen data), and what
it does with what recognisers really heard."""

import json
import math

import pytest

from mrpos.backend.inference import requests
from mrpos.backend.inference.requests import Capture, Decision, Evidence, Thresholds
from tests.support import requestgen


def test_names_are_masked_so_no_room_is_learnt():
    e = Evidence("Make one here facing the tissue box, please.", ((5, 7),), 1)
    fs = requests.features(e)
    assert not any("tissue" in f or "box" in f for f in fs)
    assert "w:<place>" in fs and "b:the_<place>" in fs
    assert "g:kind=related" in fs and "g:verdict=request" in fs and "p:as_named" in fs


def test_the_words_two_away_from_a_place_are_features_whatever_lies_between():
    # "facing a box" misheard as "facing uh box" keeps what the relation was
    fs = requests.features(Evidence("One facing uh printer.", ((3, 4),), 1))
    assert "s:facing_*_<place>" in fs and "s:<place>_*_</s>" in fs
    fs = requests.features(Evidence("Printer is broken.", ((0, 1),), 1))
    assert "s:<s>_*_<place>" in fs and "s:<place>_*_broken" in fs


def test_the_grammars_vetoes_are_features_not_verdicts():
    fs = requests.features(Evidence("Is the printer on?", ((2, 3),), 1))
    assert "g:veto=a question" in fs and "x:question_mark" in fs
    fs = requests.features(Evidence("The fridge is broken again.", ((1, 2),), 1))
    assert "g:veto=the subject" in fs  # the quoted word is not part of the feature


def test_the_better_the_audio_supports_a_misheard_relation_the_likelier_a_request():
    model = requests.shipped()
    heard, places = "Place be confessing the printer, please.", ((4, 5),)
    p = [model.probability(Evidence(heard, places, 1, relation)) for relation in (-20.0, -10.0, -5.0, -2.5)]
    odds = [math.log(q / (1 - q)) for q in p]
    assert odds == sorted(odds) and odds[-1] - odds[0] > 1.0, odds
    # no guess judged (no time, or no words like a relation): the words alone decide
    assert model.probability(Evidence(heard, places, 1)) < p[-1]


def test_thresholds_decide_by_capture():
    t = Thresholds(act_hold=0.6, ask_hold=0.6, act_listening=0.9, ask_listening=0.7)
    assert t.decide(0.65, Capture.HOLD) is Decision.ACT
    assert t.decide(0.65, Capture.LISTENING) is Decision.IGNORE
    assert t.decide(0.75, Capture.LISTENING) is Decision.ASK
    assert t.decide(0.95, Capture.LISTENING) is Decision.ACT
    assert t.decide(0.5, Capture.HOLD) is Decision.IGNORE


def test_the_shipped_model_is_what_the_script_makes_from_the_frozen_data():
    shipped = json.loads(requestgen.MODEL.read_text())
    fitted = json.loads(requestgen.fit().to_json(requestgen.meta()))
    assert shipped["meta"] == fitted["meta"]
    assert shipped["thresholds"] == pytest.approx(fitted["thresholds"], abs=1e-3)
    assert shipped["bias"] == pytest.approx(fitted["bias"], abs=1e-3)
    assert set(shipped["weights"]) ^ set(fitted["weights"]) <= {
        k for k, v in {**shipped["weights"], **fitted["weights"]}.items() if abs(v) < 1e-3
    }
    for k in set(shipped["weights"]) & set(fitted["weights"]):
        assert shipped["weights"][k] == pytest.approx(fitted["weights"][k], abs=1e-3), k


def test_the_frozen_data_is_what_recognisers_heard_in_both_splits():
    rows = requestgen.load()
    assert {r.split for r in rows} == {"train", "val"}
    for split in ("train", "val"):
        part = [r for r in rows if r.split == split]
        assert sum(r.request for r in part) >= 100 and sum(not r.request for r in part) >= 100
    lines = requestgen.DATA.read_text().splitlines()[1:]
    said, heard = requestgen.COLUMNS.index("said"), requestgen.COLUMNS.index("heard")
    said_heard = [(v[said], v[heard]) for v in (line.split("\t") for line in lines)]
    # what the models wrote, not what was said: most sentences were heard differently
    assert sum(said.lower().strip(".") != heard.lower().strip(".") for said, heard in said_heard) > len(lines) / 2


def test_phrasings_kept_from_training_are_said_only_in_the_validation_rooms():
    rows = requestgen.load()
    assert all(r.split == "val" for r in rows if r.phrasing == "unseen")
    val = [r for r in rows if r.split == "val"]
    for phrasing in ("seen", "unseen"):
        part = [r for r in val if r.phrasing == phrasing]
        assert sum(r.request for r in part) >= 50 and sum(not r.request for r in part) >= 50, phrasing


def test_every_frozen_sentence_is_drawn_again_with_the_phrasing_it_was_made_from():
    # cross-validation by phrasing (requestgen cv) groups the frozen rows by these
    shape = requestgen.shapes()
    rows = requestgen.load()
    assert all((r.room, r.said) in shape for r in rows)
    lists = (*requestgen.REQUESTS.values(), requestgen.EDITS, requestgen.TALK)
    unseen = {t for ts in lists for k, t in enumerate(ts) if requestgen.unseen(k)}
    assert all((shape[(r.room, r.said)] in unseen) == (r.phrasing == "unseen") for r in rows)


def test_no_phrasing_of_the_held_out_split_is_learnt():
    """The held-out corpus judges the model on phrasings nobody wrote into its data; one that
    slipped in ("have you seen the {a}") would be judged on a sentence it was taught."""
    from tests.support import phrasebook as pb

    held_out = {
        *[t for ts in pb.ADD_TEMPLATES["heldout"].values() for t in ts],
        *pb.EDIT_TEMPLATES["heldout"],
        *pb.TALK_TEMPLATES["heldout"],
        *pb.COMMAND_SHAPES["heldout"],
        *pb.FILLERS["heldout"],
    }
    ours = [
        *[t for ts in requestgen.REQUESTS.values() for t in ts],
        *requestgen.EDITS,
        *requestgen.TALK,
        *requestgen.FILLERS,
    ]
    held_out.discard("")  # saying nothing more is no phrasing
    assert held_out and not held_out & set(ours)


def _auc(phrasings):
    model = requests.shipped()
    val = [r for r in requestgen.load() if r.split == "val" and r.phrasing in phrasings]
    req = [model.probability(r.evidence) for r in val if r.request]
    talk = [model.probability(r.evidence) for r in val if not r.request]
    return requestgen.auc(req, talk)


def test_on_the_validation_rooms_requests_score_above_talk():
    assert _auc({"seen", "unseen"}) > 0.95


def test_on_sentence_shapes_never_trained_on_requests_still_score_above_talk():
    # a new user's phrasings are none of ours: the model must generalise to shapes it never saw
    assert _auc({"unseen"}) > 0.95


def test_listening_never_acts_on_validation_talk_the_grammar_left_undecided():
    model = requests.shipped()
    t = model.thresholds
    assert t.act_listening >= t.act_hold >= 0.5 and t.ask_listening <= t.act_listening
    for r in requestgen.load():
        if r.split != "val" or r.request:
            continue
        if r.taken_by_grammar():
            continue
        assert t.decide(model.probability(r.evidence), Capture.LISTENING) is not Decision.ACT, r.evidence.text


@pytest.mark.parametrize(
    "heard, places",
    [
        ("An object here facing a Tish box.", ((5, 7),)),  # the paper's own example
        ("Place be confessing the printer, please.", ((4, 5),)),
        (
            "Nick for the printer, the flower pot, the coffee machine and the water bottle.",
            ((3, 4), (5, 7), (8, 10), (12, 14)),
        ),
    ],
)
def test_misheard_requests_of_the_kind_the_paper_rescues_act_when_held(heard, places):
    model = requests.shipped()
    e = Evidence(heard, places, len(places))
    p = model.probability(e)
    assert model.thresholds.decide(p, Capture.HOLD) is Decision.ACT, p
    assert model.thresholds.decide(p, Capture.LISTENING) is not Decision.IGNORE, p


@pytest.mark.parametrize(
    "heard, places",
    [
        ("Is the printer on?", ((2, 3),)),
        ("The fridge is broken again.", ((1, 2),)),
        ("Who moved the chair?", ((3, 4),)),
        ("I left my bag next to the sofa.", ((6, 7),)),
    ],
)
def test_talk_about_a_place_does_not_act_even_when_held(heard, places):
    model = requests.shipped()
    p = model.probability(Evidence(heard, places, 1))
    assert model.thresholds.decide(p, Capture.HOLD) is not Decision.ACT, p
    assert model.thresholds.decide(p, Capture.LISTENING) is Decision.IGNORE, p


def _weighed(text, pointed, capture):
    from mrpos.backend.inference.extract import VerifiedExtractor, weighed
    from tests.inference.test_text import lab

    labels = [lab(n) for n in ("kettle", "pantry", "fridge", "door")]
    decision, got = weighed(VerifiedExtractor().extract(text, labels, None, pointed), capture)
    return decision, got.names


def test_a_relation_lost_between_names_is_read_from_the_pointer():
    # "one toward the kettle, then the pantry, then the fridge" as tiny.en heard it: the grammar
    # keeps the kettle alone; three spots pointed at say all three were meant
    heard = "One toward the kettle, dinner pantry, dinner fridge."
    assert _weighed(heard, 3, Capture.HOLD) == (Decision.ACT, ["kettle", "pantry", "fridge"])
    # overheard, the model must be surer to act on what the grammar did not take: all three are
    # then acted on or asked about, never cut to the kettle alone
    decision, names = _weighed(heard, 3, Capture.LISTENING)
    assert decision in (Decision.ACT, Decision.ASK) and names == ["kettle", "pantry", "fridge"]


def test_the_grammars_places_stand_when_the_pointer_does_not_say_otherwise():
    heard = "One facing the kettle, then to load the pantry."
    assert _weighed(heard, 1, Capture.HOLD) == (Decision.ACT, ["kettle"])
    # a third spot is not a third place: the pointer must match the places named, not exceed them
    assert _weighed(heard, 3, Capture.HOLD) == (Decision.ACT, ["kettle"])
    assert _weighed(heard, 2, Capture.HOLD) == (Decision.ACT, ["kettle", "pantry"])


def test_two_talk_readings_count_as_the_less_sure_and_a_placeless_one_as_none():
    from mrpos.backend.inference.extract import Extraction
    from mrpos.backend.inference.listen import as_sure_as_both
    from tests.inference.test_text import lab

    def reading(p, labels=()):
        return Extraction([lab(n) for n in labels], "verified", 0.0, p_request=p)

    assert as_sure_as_both(reading(0.9), reading(0.2)) == 0.2  # both talk: the less sure
    # the second named no place at all: the first's places may be the prompt's, not the voice's
    assert as_sure_as_both(reading(0.9), reading(None)) == 0.0
    assert as_sure_as_both(reading(0.9), reading(0.2, ["kettle"])) == 0.9  # the second: a request
    assert as_sure_as_both(reading(None), reading(0.2)) is None
