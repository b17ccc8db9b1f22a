"""Only commands act: which named places a sentence asks beacons to face (pure text, no models)."""

import pytest

from mrpos.backend.inference import intent
from mrpos.backend.inference.extract import VerifiedExtractor, forms_of
from mrpos.backend.inference.spans import Transcript, exact_mentions
from tests.inference.test_text import ROOM, lab
from tests.support import phrasebook as pb

LAB = [lab(n) for n in ("fridge", "door", "chess board", "window", "sofa")] + ROOM


def targets(text, labels=LAB):
    t = Transcript(text)
    found = exact_mentions(t, forms_of(labels))
    reading = intent.judge(t, [(i, j) for i, j, _ in found])
    by_id = {label.id: label.name for label in labels}
    return [by_id[found[k][2].label_id] for k in reading.targets], reading


@pytest.mark.parametrize(
    "text",
    [
        "the fridge is broken again",
        "See you by the door.",
        "Who moved the window?",
        "Let's play chess board later.",  # a prompt's steering can write the whole name into a plan
        "I left my bag next to the sofa",
        "there is coffee near the fridge",
        "he was looking at the TV all morning",
        "is the TV on?",
        "turn on the TV",
        "move the sofa over here",
        "the chair facing the window is broken",
        "Bin, there's one seat, my keys.",
        "Fridge?",
        "don't put one facing the window",
        "Some ones spilled water on the sofa.",
        "I'm facing the window.",
        "Keep us looking at the sofa all morning.",  # the sentence goes on about something else
        "There is coffee here, the fridge.",  # placed here, but the sentence is talk
        "Take a look at the fridge.",  # a head that is also a noun, after an article: no relation
        "My turn at the door.",
    ],
)
def test_talk_about_a_place_asks_for_nothing(text):
    got, reading = targets(text)
    assert got == [] and reading.verdict is not intent.Intent.REQUEST, reading


@pytest.mark.parametrize(
    "text, expected",
    [
        ("Make an object here facing the tissue box.", ["tissue box"]),  # the paper's own words
        (
            "One facing the chair, one facing the coffee machine, and one facing the TV.",
            ["chair", "coffee machine", "television"],
        ),
        ("one here looking at the fridge", ["fridge"]),
        ("put a goal here toward the door", ["door"]),
        ("Here, facing the window please.", ["window"]),
        ("So it faces the sofa.", ["sofa"]),
        ("Fridge.", ["fridge"]),  # a bare name after a pause
        ("The door, please.", ["door"]),
        ("Um, could you put one, uh, right here facing the chair?", ["chair"]),
        ("first the fridge, then the door", ["fridge", "door"]),
        ("make two, the fridge and the door", ["fridge", "door"]),
        ("the window, this spot", ["window"]),
        ("this one faces the door, this one the window, and this last one the fridge", ["door", "window", "fridge"]),
        ("three of them: the door, the fridge and the window", ["door", "fridge", "window"]),
        ("I want a goal here facing the door", ["door"]),
        ("put one here by the fridge facing the window", ["window"]),  # the fridge only says where
        ("okay, this one should face the TV", ["television"]),
        ("move it here facing the chess board", ["chess board"]),
        ("bring it here and turn it toward the sofa", ["sofa"]),
        ("Here, throw the door, please.", ["door"]),  # "toward" misheard: placed here, nothing talks
        ("Make free, the door, window and the fridge.", ["door", "window", "fridge"]),  # "three" misheard
        ("Make the fridge, the door and the window.", ["fridge", "door", "window"]),  # a list after "make"
        ("First in the fridge, and the door.", ["fridge", "door"]),  # "first the fridge, then the door"
        ("Please one here, I'm facing the window.", ["window"]),  # "um" written "I'm"
        ("Don't be here, facing the window.", ["window"]),  # "over here" misheard: no question
        ("go stand by the sofa", ["sofa"]),  # the paper's room: the robot is sent there
        ("One facing but window.", ["window"]),  # whisper's "but" for "the"
        ("I go here facing the door and a second one facing the sofa", ["door", "sofa"]),  # "a goal" misheard
        ("turn its face toward the window", ["window"]),  # the noun "face", then the relation
        ("I want to go get a facing window.", ["window"]),  # "a facing": a participle is no noun
    ],
)
def test_commands_in_the_shapes_people_say_them(text, expected):
    got, reading = targets(text)
    assert got == expected, reading


def test_unclear_sentences_ask_rather_than_act():
    got, reading = targets("is it facing the door?")
    assert got == [] and reading.verdict is intent.Intent.UNCLEAR and "question" in reading.why
    got, reading = targets("put one by the fridge")  # where, not what it faces
    assert got == [] and reading.verdict is intent.Intent.UNCLEAR


def dev_rooms():
    """Each development room's labels and names."""
    for room in pb.DEV_ROOMS:
        yield [lab(n, *a) for n, a in room.labels.items()], list(room.labels)


def test_every_development_talk_shape_in_every_development_room_asks_for_nothing():
    """The generated corpus's own talk (dev split), with every room's names: what the bench voices."""
    for labels, names in dev_rooms():
        for k, template in enumerate(pb.TALK_TEMPLATES["dev"]):
            a, b = names[k % len(names)], names[(k + 1) % len(names)]
            word = next((n for n in names if " " in n), a).split()[0]
            got, reading = targets(template.format(a=a, b=b, w=word), labels)
            assert got == [], (template, a, reading)


def test_every_development_command_shape_in_every_development_room_asks_for_its_places():
    for labels, names in dev_rooms():
        for k, template in enumerate(pb.COMMAND_SHAPES["dev"]):
            a, b = names[k % len(names)], names[(k + 3) % len(names)]
            for filler in pb.FILLERS["dev"]:
                text = " ".join(template.format(a=a, b=b, f=filler).split()).strip(" ,")
                got, reading = targets(text, labels)
                assert got == ([a, b] if "{b}" in template else [a]), (text, reading)


def test_the_extractor_says_why_talk_made_nothing():
    got = VerifiedExtractor().extract("The fridge is broken again.", LAB)
    assert got.labels == [] and got.not_asked and "not taken as a place to face" in " ".join(got.notes)
    unknown = VerifiedExtractor().extract("is the robot facing the piano?", LAB)
    assert unknown.unknown == [] and unknown.not_asked  # not "no place called piano": nobody asked
    asked = VerifiedExtractor().extract("one facing the fridge and one facing the piano", LAB)
    assert asked.names == ["fridge"] and asked.unknown == ["piano"] and asked.not_asked is None
