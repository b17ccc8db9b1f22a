"""Matcher, spans, verification logic and the keyword guard: pure text, no models."""

import pytest

from mrpos.backend.domain.geometry import Vec3
from mrpos.backend.domain.state import LabelState
from mrpos.backend.inference import keywords, matcher, spans, verify
from mrpos.backend.inference.extract import forms_of
from mrpos.backend.inference.spans import Transcript


def lab(name, *aliases):
    return LabelState(
        id=name,
        name=name,
        aliases=aliases,
        position=Vec3(0, 0, 0),
        version=1,
        deleted=False,
        created_by="t",
        created_seq=1,
        updated_seq=1,
        created_at="",
        updated_at="",
    )


ROOM = [
    lab("tissue box"),
    lab("chair"),
    lab("water bottle"),
    lab("coffee machine"),
    lab("flower pot", "flowerpot", "plant pot"),
    lab("television", "TV", "telly"),
]


def names(text):
    return [m.label.name for m in matcher.match(text, ROOM)]


@pytest.mark.parametrize(
    "text, expected",
    [
        ("make an object here facing the tissue box", ["tissue box"]),
        (
            "One facing the chair, one facing the coffee machine, and one facing the TV.",
            ["chair", "coffee machine", "television"],
        ),
        (
            "one towards the television, one towards the chair and one towards the tissue box",
            ["television", "chair", "tissue box"],
        ),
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
        ("go", "Go!", True),
        ("go", "go there", True),
        ("go", "No.", False),
        ("go", "I want to know", False),
        ("go", "let's eat lunch", False),
        ("delete", "Delete.", True),
        ("delete", "deleted", True),
        ("delete", "the lead", False),
        ("take", "Take.", True),
        ("take", "table", False),
        ("take", "Text.", False),
    ],
)
def test_keyword_is_the_word_or_its_inflection_never_a_lookalike(keyword, text, heard):
    assert keywords.heard(keyword, text) is heard


@pytest.mark.parametrize(
    "keyword, text, commanded",
    [
        ("go", "Go now.", True),
        ("go", "Okay, go.", True),
        ("delete", "Please delete this one.", True),
        ("go", "I think we should all go to lunch now", False),
        ("take", "can you take the bins out later", False),
        ("go", "No.", False),
    ],
)
def test_a_command_leads_with_its_keyword(keyword, text, commanded):
    assert keywords.commanded(keyword, text) is commanded


@pytest.mark.parametrize(
    "text, tour",
    [
        ("Go through all of them.", True),
        ("Okay, go through them all.", True),
        ("Visit them in order.", True),
        ("Go to each one in turn, please.", True),
        ("Go.", False),
        ("Go to this one.", False),
        ("Let's visit the lab.", False),  # a visit, but no tour word
        ("Go and get all the chairs from the hall.", False),  # about chairs, not the beacons
        ("Visit M in order", True),  # one garbled word is forgiven
        ("I think we should all go to lunch now", False),  # "go" does not lead
        ("we will visit all of them tomorrow after the meeting with the team", False),  # too long for a command
    ],
)
def test_a_tour_is_a_go_or_visit_that_covers_every_beacon(text, tour):
    assert keywords.tour(text) is tour
    if tour:  # the keyword guard lets a tour through as a Go
        assert keywords.commanded("go", text)


def test_the_keyword_is_checked_where_it_was_heard():
    assert keywords.before_keyword("go", "Okay, go.") == ["Okay,"]
    assert keywords.before_keyword("delete", "Delete this.") == [""]
    assert keywords.before_keyword("go", "I think we should go") == []  # not leading: not a command


class _Read:
    def __init__(self, text):
        self.text = text


class _Second:
    """The second model's word probability and its own plain reading, given, and where it was asked about."""

    def __init__(self, odds, plain="Okay, fake this one."):
        self.odds, self.asked, self.plain = odds, [], _Read(plain)

    def next_word_logprob(self, prefixes, spellings):
        self.asked.append(prefixes)
        return [self.odds] * len(prefixes)


class _Heard:
    """A first hearing whose readings are given."""

    def __init__(self, plain):
        self.plain = _Read(plain)

    def reading(self, prompt):
        return self.plain


class _Command:
    """A command whose first hearing and second model are given, for the judge's rules alone."""

    def __init__(self, plain, second):
        self.first, self._second = _Heard(plain), second

    def second(self):
        return self._second


@pytest.mark.parametrize(
    "odds, verdict",
    [(None, keywords.Verdict.HEARD), (-0.5, keywords.Verdict.HEARD), (-4.0, keywords.Verdict.DOUBTFUL)],
)
def test_a_keyword_the_second_model_doubts_is_asked_about_not_acted_on(odds, verdict):
    second = None if odds is None else _Second(odds)
    judged = keywords.judge("take", _Command("Okay, take this one.", second))
    assert judged.verdict is verdict
    if second is not None:
        assert second.asked == [["Okay,"]]  # asked about the place where the first model heard it


@pytest.mark.parametrize(
    "second_read, verdict",
    [
        ("Take this one.", keywords.Verdict.HEARD),  # both unsteered readings lead with it
        ("Okay, fake this one.", keywords.Verdict.DOUBTFUL),
        ("I think I'll take this one home with me later.", keywords.Verdict.DOUBTFUL),  # in talk, not leading
    ],
)
def test_a_doubted_keyword_acts_only_when_the_second_model_reads_it_leading_too(second_read, verdict):
    judged = keywords.judge("take", _Command("Okay, take this one.", _Second(-4.0, second_read)))
    assert judged.verdict is verdict


# --- spans ---------------------------------------------------------------------------------


def test_a_name_put_in_keeps_how_whisper_wrote_the_span():
    t = Transcript("Text.")
    assert t.with_span(0, 1, "take") == "Take."
    t = Transcript("one facing the light board, please")
    assert t.with_span(3, 5, "whiteboard") == "one facing the whiteboard, please"
    assert t.with_span(3, 4, "TV") == "one facing the TV board, please"
    # inside a sentence the place is written as the room spells it, not as whisper capitalised
    # what it took for a name or a letter ("the Kettle." scored 10 nats below "the kettle.")
    assert Transcript("Put one via facing the K-tail.").with_span(5, 6, "kettle") == "Put one via facing the kettle."
    assert Transcript("An object here facing a Tish box.").with_span(5, 7, "tissue box").endswith("a tissue box.")
    assert Transcript("Okay. Fake this one.").with_span(1, 2, "take") == "Okay. Take this one."  # a new sentence


def test_exact_mentions_take_the_longest_form_and_each_word_once():
    forms = forms_of(ROOM)
    t = Transcript("Make one facing the flower pot, then the TV and the flower pot.")
    assert [(t.span(i, j), f.label_id) for i, j, f in spans.exact_mentions(t, forms)] == [
        ("flower pot", "flower pot"),
        ("tv", "television"),
        ("flower pot", "flower pot"),
    ]


def test_place_slots_find_named_places_known_or_not():
    t = Transcript("make one facing the desk and one facing the cupboard.")
    assert [t.span(i, j) for i, j in spans.place_slots(t)] == ["desk", "cupboard"]
    t = Transcript("Did you see the game last night?")
    assert spans.place_slots(t) == []


def test_a_clause_written_twice_is_found():
    t = Transcript("one facing the chair one facing the chair")
    assert spans.repeated_clause(t) == (4, 8)
    assert spans.repeated_clause(Transcript("put one facing the desk, another facing the desk")) is None


def test_likeness_is_spelling_or_sound():
    [whiteboard] = forms_of([lab("whiteboard")])
    assert spans.likeness("lightboard", whiteboard) >= 80
    [kettle] = forms_of([lab("kettle")])
    assert spans.likeness("cattle", kettle) == 100  # metaphone KTL
    assert spans.likeness("monday", kettle) < 40


# --- verification logic, with a scripted judge (the real one is tested in test_models.py) ----


class Scripted:
    """A judge: the base text (the first one asked about) scores 0, each listed text its delta,
    anything else -50; ``plain``, the unprompted reading (None: there is none); ``left``, how many
    texts it has time to judge in all (None: any number)."""

    cut_short = False

    def other(self):
        return None  # no second model

    def __init__(self, deltas: dict[str, float], plain: str | None = None, left: int | None = None):
        self.deltas, self._plain, self.left = deltas, plain, left
        self.first: list[str] = []
        self.asked: list[list[str]] = []  # each call's texts
        self.plain_asked = 0

    def plain(self):
        self.plain_asked += 1
        return None if self._plain is None else Transcript(self._plain)

    def score(self, texts):
        self.asked.append(texts)
        self.first[:] = self.first or texts[:1]
        return [(0.0, 0.0) if t in self.first else (self.deltas.get(t, -50.0),) * 2 for t in texts]

    def tokens(self, text):
        return 0  # no token bonus: the deltas are the whole of each gain

    def affords(self, texts):
        if self.left is None:
            return texts
        fit = min(texts, self.left)
        self.left -= fit
        return fit


scripted = Scripted


def ids(found):
    return [m.label_id for m in found]


def test_how_well_the_audio_supports_a_relation_not_put_in_is_weighed_as_evidence():
    from mrpos.backend.inference.extract import VerifiedExtractor
    from mrpos.backend.inference.requests import features

    heard, labels = "Place be confessing the printer, please.", [lab("printer")]
    one, other = "Place be facing the printer, please.", "Place facing the printer, please."
    got = VerifiedExtractor().extract(heard, labels, scripted({one: -1.0, other: -3.0}), pointed=1)
    # supported well enough: put in, and the request is the grammar's
    assert got.names == ["printer"] and got.evidence is not None
    assert got.evidence.text == one and got.evidence.relation is None
    got = VerifiedExtractor().extract(heard, labels, scripted({one: -7.0, other: -5.0}), pointed=1)
    # not put in: the grammar takes no place, and the best guess's support is the model's to weigh
    assert got.names == [] and got.evidence is not None
    assert got.evidence.text == heard and got.evidence.relation == -5.0
    fs = features(got.evidence)
    assert "a:relation_tried" in fs and "a:relation>=-6" in fs and "a:relation>=-4" not in fs
    # no time to judge any guess: nothing is known of the audio
    got = VerifiedExtractor().extract(heard, labels, scripted({one: -1.0}, left=0), pointed=1)
    assert got.evidence is not None and got.evidence.relation is None
    assert not any(f.startswith("a:") for f in features(got.evidence))


def test_a_misheard_name_is_kept_when_the_audio_supports_it_and_no_rival_does():
    t = Transcript("Here, towards the map door please.")
    rooms = forms_of([lab("back door"), lab("desk"), lab("window")])
    ok = scripted({"Here, towards the back door please.": -3.0})
    assert ids(verify.mentions(t, rooms, ok)) == ["back door"]
    weak = scripted({"Here, towards the back door please.": -12.0})
    assert ids(verify.mentions(t, rooms, weak)) == []


def test_a_name_is_not_taken_when_another_place_fits_the_words_as_well():
    t = Transcript("one facing the bensk")  # looks like both
    forms = forms_of([lab("bench"), lab("desk")])
    close = scripted({"one facing the bench": -2.0, "one facing the desk": -2.5})
    assert ids(verify.mentions(t, forms, close)) == []
    clear = scripted({"one facing the bench": -2.0, "one facing the desk": -9.0})
    assert ids(verify.mentions(t, forms, clear)) == ["bench"]


def test_every_place_of_the_room_is_a_rival_but_only_lookalikes_are_taken():
    t = Transcript("right here, facing the un-shirt.")  # looks a little like "window", not like "armchair"
    forms = forms_of([lab("window"), lab("armchair")])
    assert spans.likeness("un shirt", forms[0]) >= 50 > spans.likeness("un shirt", forms[1])
    window, armchair = "right here, facing the window.", "right here, facing the armchair."
    # the audio fits the words to the armchair as well as to the window: neither is taken
    assert ids(verify.mentions(t, forms, scripted({window: -5.0, armchair: -4.0}))) == []
    assert ids(verify.mentions(t, forms, scripted({window: -5.0, armchair: -6.0}))) == []
    # ... and when it clearly fits the window best, the window is taken
    assert ids(verify.mentions(t, forms, scripted({window: -5.0, armchair: -12.0}))) == ["window"]
    # a place whose spelling gave no reason to try it is never taken, however the audio scores it
    assert ids(verify.mentions(t, forms, scripted({window: -20.0, armchair: -1.0}))) == []


def test_rescoring_keeps_to_the_time_left_likeliest_looking_spans_first():
    t = Transcript("right here, facing the un-shirt.")
    forms = forms_of([lab("window"), lab("armchair")])
    window, armchair = "right here, facing the window.", "right here, facing the armchair."
    deltas = {window: -5.0, armchair: -12.0}
    assert ids(verify.mentions(t, forms, scripted(deltas))) == ["window"]
    # no time for any judging: nothing is scored, nothing taken
    none_left = scripted(deltas, left=0)
    assert verify.mentions(t, forms, none_left) == [] and none_left.asked == []
    # time for two texts in all: the transcript and the span most like a name, put in ...
    tight = scripted(deltas, left=2)
    assert verify.mentions(t, forms, tight) == []
    assert len(tight.asked[0]) == 2 and tight.asked[0][1] == window
    # ... but no time for the window's rivals: it is not taken unchallenged
    assert len(tight.asked) == 1


def test_a_name_only_the_prompt_wrote_into_talk_is_dropped():
    forms = forms_of([lab("trash can", "bin"), lab("desk")])
    talk = Transcript("bin, anyone see my keys.")
    assert verify.mentions(talk, forms, scripted({}, plain="Big only one see my keys.")) == []
    command = Transcript("put one facing the bin")
    [m] = verify.mentions(command, forms, scripted({}, plain="put one facing the been"))
    assert (m.label_id, m.how, m.in_slot) == ("trash can", "prompted reading", True)
    both = verify.mentions(command, forms, scripted({}, plain="Put one facing the bin."))
    assert [m.how for m in both] == ["both readings"]
    fast_judge = scripted({}, plain="")
    fast = verify.mentions(command, forms, fast_judge, enough=1)
    assert ids(fast) == ["trash can"] and fast_judge.plain_asked == 0  # one name where a place goes, one spot: done
    # without a judge: every name written is kept, as the prompted reading wrote it
    assert [m.how for m in verify.mentions(talk, forms)] == ["prompted reading"]


def test_never_more_places_than_spots_pointed_at_unless_all_are_sure():
    sure = verify.Mention("chair", 0, 1, "chair", verify.How.BOTH, 0.0)
    weak = verify.Mention("desk", 3, 4, "desk", verify.How.RESCORED, -5.0)
    weaker = verify.Mention("door", 6, 7, "door", verify.How.RESCORED, -6.5)
    assert ids(verify.at_most([sure, weak, weaker], 2)) == ["chair", "desk"]
    assert ids(verify.at_most([sure, weak, weaker], 1)) == ["chair"]
    twice = verify.Mention("tv", 5, 6, "tv", verify.How.BOTH, 0.0)
    assert ids(verify.at_most([sure, twice], 1)) == ["chair", "tv"]  # the user named too many: say so
