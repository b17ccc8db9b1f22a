"""Real faster-whisper (tiny.en and base, both shipped in PyPI packages) and real llama.cpp
(SmolLM2-135M): transcription, the model as a judge of texts, verified places, keywords, the LLM."""

import time
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from mrpos.backend.inference import keywords, llm, model_files, stt, verify
from mrpos.backend.inference.audio import decode_wav
from mrpos.backend.inference.budget import SecondOpinionGate
from mrpos.backend.inference.command import Command, Kind
from mrpos.backend.inference.extract import HybridExtractor, LlmExtractor, MatcherExtractor, VerifiedExtractor
from mrpos.backend.inference.hearing import Hearing
from mrpos.backend.inference.keywords import Verdict
from mrpos.backend.inference.listen import stt_prompt
from tests.inference.test_text import ROOM
from tests.support.corpus import SPEECH_ROOM2, load_set, utterance


@pytest.fixture(scope="module")
def speech():
    return stt.load(stt.SttConfig(model=stt.bundled_model()))


@pytest.fixture(scope="module")
def base():
    return stt.load(stt.SttConfig(model=stt.bundled_model("base")))


@pytest.fixture(scope="module")
def label_llm():
    return llm.load(llm.LlmConfig(model_path=llm.bundled_model()))


def transcribe(model, uid, prompt=True):
    u = utterance(uid)
    return model.transcribe(decode_wav(u.wav.read_bytes(), 30), stt_prompt(ROOM) if prompt else None)


@pytest.mark.parametrize(
    "uid, expected",
    [
        ("u01_enus", "make an object here facing the tissue box"),
        ("u02_enus", "one facing the chair, one facing the coffee machine, and one facing the tv"),
        ("u16_enus", "delete"),
    ],
)
def test_transcribes_the_shared_commands(speech, uid, expected):
    heard = transcribe(speech, uid, prompt=utterance(uid).mode == "add")
    assert heard.text.lower().rstrip(".") == expected
    assert heard.audio_s == pytest.approx(utterance(uid).wav.stat().st_size / 32000, abs=0.05)
    assert heard.stt_s > 0


def test_same_audio_gives_the_same_transcript(speech):
    texts = {transcribe(speech, "u08_mbus1").text for _ in range(3)}
    assert len(texts) == 1


def test_faster_whisper_full_window_path_agrees_on_a_clear_command(speech):
    full = stt.SpeechToText(replace(speech.config, fit_margin_s=None))
    assert transcribe(full, "u01_enus").text.lower().rstrip(".") == "make an object here facing the tissue box"


def test_model_by_path_must_exist_and_is_loaded_once():
    assert stt.load(stt.SttConfig(model=stt.bundled_model())) is stt.load(stt.SttConfig(model=stt.bundled_model()))
    with pytest.raises(FileNotFoundError):  # a path is never mistaken for a hub name to download
        stt.SpeechToText(stt.SttConfig(model="/nonexistent/model/dir"))
    with pytest.raises(FileNotFoundError):
        llm.LabelLlm(llm.LlmConfig(model_path="/nonexistent.gguf"))


def test_embedded_base_model_is_joined_from_its_two_packages(base):
    folder = model_files.whisper_base_dir()
    parts = [
        f for d in model_files.WHISPER_BASE_PARTS for f in model_files.package_files(d) if "model.bin.part" in f.name
    ]
    assert (folder / "model.bin").stat().st_size == sum(f.stat().st_size for f in parts)
    assert model_files.whisper_base_dir() == folder  # joined once
    heard = transcribe(base, "u01_enus").text.lower()
    assert heard.startswith("make") and heard.rstrip(".").endswith("here facing the tissue box"), heard


def test_the_model_judges_texts_by_what_the_audio_says(speech):
    u = utterance("u05_enus")  # "place a marker here facing the television"
    enc = speech.encode(decode_wav(u.wav.read_bytes(), 30))
    said, other, longer = speech.score(
        enc,
        [
            "Place a marker here facing the television.",
            "Place a marker here facing the telephone.",
            "Place a marker here facing the television and the chair.",
        ],
    )
    assert said > other + 3 and said > longer + 3
    assert speech.score(enc, []) == []


def room2(uid):
    s = load_set(SPEECH_ROOM2)
    labels = s.room.label_states("t")
    return next(u for u in s.utterances if u.id == uid), labels


@pytest.mark.parametrize(
    "uid, places, unknown",
    [
        ("u02_enus", ["chair", "coffee machine", "television"], []),
        ("d03_mbus3s165", ["trash can"], []),  # "the bin": an alias
        ("d26_mbus3s165", ["door"], ["bathtub"]),  # a place the room lacks is named, not matched
        ("d27_mbus3s165", ["desk"], ["cupboard"]),
        # "did anyone see my keys": the prompt writes "bin," into it (Xeon: "bin, anyone see my keys",
        # AMD EPYC: "bin, there's one seat, my keys."): a name in talk is no request
        ("d25_enus+f3s178n29", [], []),
        ("d18_mbus3s165", [], []),  # "take this" in add mode
    ],
)
def test_verified_places_on_real_speech(speech, uid, places, unknown):
    if uid.startswith("u"):
        u, labels = utterance(uid), ROOM
    else:
        u, labels = room2(uid)
    hearing = Hearing.of(speech, decode_wav(u.wav.read_bytes(), 30), stt_prompt(labels))
    judge = Command(hearing).judge()
    got = VerifiedExtractor().extract(hearing.transcript, labels, judge, pointed=max(1, len(u.truth)))
    assert got.names == places, (hearing.transcript, hearing.plain.text, got.notes)
    assert got.unknown == unknown
    assert got.named == len(places) + len(unknown)


def test_a_command_naming_several_places_is_read_with_a_beam():
    from mrpos.backend.inference.extract import forms_of
    from mrpos.backend.inference.listen import Listener
    from mrpos.backend.inference.models import Models
    from mrpos.backend.inference.spans import Transcript
    from mrpos.backend.settings import Settings

    u, labels = room2("d10_mbus2s185n31")  # "a goal here facing the easy chair and a second one ..."
    audio = decode_wav(u.wav.read_bytes(), 30)
    heard, found = {}, {}
    for beam in (1, 3):
        settings = Settings(stt_second_model="", stt_beam_size_several=beam)
        listener = Listener(Models(settings), settings)
        assert listener.hearing(audio, labels, 1).beam_size is None  # one place: the configured greedy reading
        h = listener.hearing(audio, labels, 2)
        assert h.beam_size == beam
        mentions = verify.mentions(Transcript(h.transcript), forms_of(labels), Command(h).judge())
        found[beam] = {m.label_id: m.how for m in mentions}
        heard[beam] = listener.places(audio, labels, 2).extraction
    # greedy, the armchair is only a guess at the edge of what the judge accepts ("these chair", -7 nats);
    # the beam writes it out (and both readings have it)
    assert found[1] == {"armchair": "rescored", "microwave": "prompted reading"}
    assert found[3]["armchair"] == "both readings"
    assert heard[1].names == ["armchair", "microwave"] and "taken as armchair" in " ".join(heard[1].notes)
    # what the sentence asks for is another matter (intent.py): never a place it did not name
    assert set(heard[3].names) <= {"armchair", "microwave"} and heard[3].names


# What tiny.en wrote for these on an Intel Xeon. Another CPU's kernels may read the noisy audio
# a little differently ("Here, throw the wing, do please." on an AMD EPYC), so the text is given
# and the audio judges it: the judge's margins, not one greedy reading, are what must hold.
@pytest.mark.parametrize(
    "uid, written, place, heard",
    [
        (
            "d04_mbus2s185n31",
            "Here, throw the wing to please.",
            "window",
            "wing to",
        ),  # "here, toward the window please"
    ],
)
def test_a_misheard_name_is_recovered_by_the_judge_not_by_spelling(speech, uid, written, place, heard):
    u, labels = room2(uid)
    hearing = Hearing.of(speech, decode_wav(u.wav.read_bytes(), 30), stt_prompt(labels))
    assert MatcherExtractor().extract(written, labels).names == []  # the text alone finds nothing
    verified = VerifiedExtractor().extract(written, labels, Command(hearing).judge(), pointed=1)
    assert verified.names == [place] and any(f"'{heard}' taken as {place}" in n for n in verified.notes)


def test_a_misheard_relation_is_not_a_request_however_well_the_name_is_recovered(speech):
    """ "face the door" read "Thanks to the tower.": the judge hears "door" in "tower", but nothing
    in the words asks for a beacon ("close the door" would read the same): ask again, do not act."""
    u, labels = room2("d11_mbus2s185n31")
    hearing = Hearing.of(speech, decode_wav(u.wav.read_bytes(), 30), stt_prompt(labels))
    got = VerifiedExtractor().extract("Thanks to the tower.", labels, Command(hearing).judge(), pointed=1)
    assert got.names == [] and got.not_asked is not None
    assert any("'tower' taken as door" in n for n in got.notes), got.notes
    # "Thanks to the" looks like "facing the": the real audio judged it, did not put it in, and the
    # request model is given how well it fitted
    assert got.evidence is not None and got.evidence.relation is not None
    assert got.evidence.relation < verify.CALIBRATED.relation_accept


def test_the_unprompted_reading_is_understood_when_the_prompted_one_leaves_places_out(speech):
    """ "one facing the sink and one facing the door", two spots pointed at: the prompted reading
    lost both names, the unprompted one has the sink and "tower", which the audio judges the door.
    The readings are given (another CPU's kernels may write them a little differently); the real
    model judges them against the real audio."""
    from mrpos.backend.inference.listen import Listener
    from mrpos.backend.inference.models import Models
    from mrpos.backend.settings import Settings

    u, labels = room2("d05_mbus2s185n31")
    settings = Settings(stt_second_model="", answer_budget_s=30.0)
    listener = Listener(Models(settings), settings)

    audio = decode_wav(u.wav.read_bytes(), 30)

    def hearing(prompted: str, plain: str) -> Hearing:
        h = Hearing.of(speech, audio, stt_prompt(labels))
        h._readings.update({h.prompt: stt.Decoded(prompted, 0.0), None: stt.Decoded(plain, 0.0)})
        return h

    lost = "One facing, one facing, one facing, but hour."
    got = listener.places(audio, labels, 2, hearing=hearing(lost, lost))
    assert got.extraction.names == []  # nothing to rescue from: the same reading twice
    got = listener.places(audio, labels, 2, hearing=hearing(lost, "one facing the sink and one facing the tower."))
    assert got.extraction.names == ["sink", "door"]
    assert got.transcript == "one facing the sink and one facing the tower."
    assert any("unprompted reading heard" in n for n in got.notes), got.notes
    assert any("'tower' taken as door" in n for n in got.notes), got.notes


def test_judging_that_would_miss_the_answer_budget_is_left_undone(speech):
    from mrpos.backend.inference.command import OUT_OF_TIME
    from mrpos.backend.inference.listen import Listener
    from mrpos.backend.inference.models import Models
    from mrpos.backend.settings import Settings

    u, labels = room2("d04_mbus2s185n31")  # "wing to" for window: found only by judging
    audio = decode_wav(u.wav.read_bytes(), 30)
    for budget, names in ((30.0, ["window"]), (0.001, [])):
        settings = Settings(stt_second_model="base", answer_budget_s=budget)
        listener = Listener(Models(settings), settings)
        got = listener.places(audio, labels, 1)
        assert got.extraction.names == names
        assert ("no time left to check every word that sounds like a place" in got.notes) == (not names)
        assert (OUT_OF_TIME in got.notes) == (not names)
    # nor asked, with no time for it: and the answer says so, rather than dropping it silently
    assert [n for n in got.notes if "second model" in n] == [OUT_OF_TIME]


def test_keywords_are_judged_on_unsteered_readings(speech, base):
    both = SimpleNamespace(second_stt=base, second_gate=SecondOpinionGate(100.0))  # time for the second model

    def command(audio, models=None):
        return Command(Hearing.of(speech, audio, None), Kind.KEYWORD, models)

    go_as_no = decode_wav(utterance("u15_mbus1").wav.read_bytes(), 30)  # tiny.en writes "No."
    alone = command(go_as_no)
    assert not keywords.heard("go", alone.first.plain.text)
    assert keywords.judge("go", alone).verdict is Verdict.DOUBTFUL  # no second model: ask again, do not guess
    second = keywords.judge("go", command(go_as_no, both))
    assert second.verdict is Verdict.HEARD and second.how == "second model's plain reading"
    delete = decode_wav(utterance("u16_enus").wav.read_bytes(), 30)
    assert keywords.judge("delete", command(delete)).verdict is Verdict.HEARD
    assert keywords.judge("delete", command(delete, both)).verdict is Verdict.HEARD  # the second agrees: no doubt
    talk = decode_wav(utterance("u18_enus").wav.read_bytes(), 30)  # "hmm, I wonder what is for lunch today"
    for mode in ("take", "go", "delete"):
        assert keywords.judge(mode, command(talk, both)).verdict is Verdict.ABSENT


@pytest.mark.parametrize("model", ["speech", "base"])
def test_the_next_word_is_a_probability_over_every_word_the_model_could_write(model, request):
    stt_model = request.getfixturevalue(model)
    heard = Hearing.of(stt_model, decode_wav(utterance("u16_enus").wav.read_bytes(), 30), None)  # "Delete."
    [delete, take, go] = [heard.next_word_logprob([""], keywords.spellings(k))[0] for k in ("delete", "take", "go")]
    # the word said holds the mass the others lack (-0.9 nats for tiny.en on a Xeon, -1.1 for base
    # on an AMD EPYC: the kernels differ, the order does not)
    assert delete > -2.0 and delete > max(take, go) + 3.0
    assert take < -5.0 and go < -5.0  # words not said: next to none of it
    assert float(np.logaddexp.reduce([delete, take, go])) <= 0.0  # shares of one whole
    [after_please] = heard.next_word_logprob(["Please"], keywords.spellings("delete"))
    assert after_please < delete  # the audio has no "please" before it: the prefix is part of the question


def test_llm_chooses_only_among_places_the_words_support(label_llm):
    chooser = LlmExtractor(label_llm, budget_s=30)
    assert chooser.extract("face the chair", ROOM).names == ["chair"]
    assert chooser.extract("one facing the chair and one facing the TV", ROOM).names == ["chair", "television"]
    started = time.perf_counter()
    assert chooser.extract("did anyone see my keys", ROOM).names == []  # nothing to choose from: not asked
    assert time.perf_counter() - started < 0.05


def test_a_late_llm_answer_is_abandoned(label_llm):
    started = time.perf_counter()
    assert label_llm.extract("one facing the chair", ["chair"], {}, deadline=time.perf_counter()) == []
    assert time.perf_counter() - started < 0.5
    assert label_llm.extract("one facing the chair", ["chair"], {}) == ["chair"]  # and the model still answers


def test_example_places_are_never_the_rooms():
    a, b = llm.example_places(["red crate", "bird cage", "stool"], {"stool": ["blue stool"]})
    assert {a, b}.isdisjoint({"red crate", "bird cage", "blue stool"}) and a != b


def test_hybrid_asks_the_llm_only_when_fewer_places_were_found_than_pointed_at(label_llm):
    class Counting:
        calls = 0

        def extract(self, text, names, aliases, deadline=None):
            Counting.calls += 1
            return label_llm.extract(text, names, aliases, deadline)

    hybrid = HybridExtractor(LlmExtractor(Counting(), budget_s=30))
    sure = hybrid.extract("one facing the chair and one facing the TV", ROOM, pointed=2)
    assert sure.names == ["chair", "television"] and sure.method == "verified" and Counting.calls == 0
    # three spots pointed at, two places said: the LLM is asked, and may only choose among those said
    asked = hybrid.extract("one facing the chair and one facing the TV", ROOM, pointed=3)
    assert Counting.calls == 1 and set(asked.names) <= {"chair", "television"}
