"""Drafts: a command's audio understood while its voice closes, and the command answered from that
only where nothing but silence followed, in the same room. Real WAVs, real faster-whisper, real SQLite."""

import io
import json
import wave
from dataclasses import dataclass

import numpy as np
import pytest

from tests.api.helpers import assert_problem, counts
from tests.api.test_interactions import bad_requests, post
from tests.support.corpus import utterance
from tests.support.speechgen import pcm_wav

RATE = 16_000


def pcm(uid: str) -> np.ndarray:
    with wave.open(io.BytesIO(utterance(uid).wav.read_bytes())) as w:
        assert (w.getframerate(), w.getnchannels(), w.getsampwidth()) == (RATE, 1, 2)
        return np.frombuffer(w.readframes(w.getnframes()), dtype="<i2")


def quiet(seconds: float, seed: int = 0) -> np.ndarray:
    """A room's hush: noise some 60 dB under full scale, as the web page's microphone hears one."""
    return (np.random.default_rng(seed).normal(0, 30, int(seconds * RATE))).astype("<i2")


def send_draft(client, samples: np.ndarray, mode: str, pointer: list[dict]):
    return client.post(
        "/v1/interactions/drafts",
        files={"audio": ("so-far.wav", pcm_wav(samples), "audio/wav")},
        data={"request": json.dumps({"mode": mode, "pointer": pointer})},
    )


def test_a_command_that_only_silence_followed_is_answered_from_its_draft(client, room):
    u = utterance("u01_enus")
    before = counts(client)
    so_far = pcm("u01_enus")
    d = send_draft(client, so_far, "add", u.pointer)
    assert d.status_code == 200, d.text
    draft = d.json()
    assert "tissue box" in draft["transcript"].lower() and draft["heard_s"] > 0 and draft["expires_in_s"] > 0
    assert counts(client) == before  # a draft records nothing
    closed = np.concatenate([so_far, quiet(0.4)])
    body = post(client, pcm_wav(closed), "add", u.pointer, draft_id=draft["draft_id"]).json()
    assert body["outcome"] == "created" and body["labels"] == ["tissue box"]
    assert body["transcript"] == draft["transcript"]
    timing = body["timing"]
    # understood whole in the closing silence: all of speech to text and extraction was done ahead
    assert timing["ahead_s"] > 0 and timing["ahead_s"] == pytest.approx(timing["stt_s"] + timing["extract_s"])


def test_a_draft_made_in_another_room_or_pointing_elsewhere_is_not_used(client, room):
    u = utterance("u01_enus")
    so_far = pcm("u01_enus")
    closed = pcm_wav(np.concatenate([so_far, quiet(0.4)]))
    draft = send_draft(client, so_far, "add", u.pointer).json()
    client.post("/v1/labels", json={"name": "piano", "position": {"x": 3, "y": 0, "z": 3}}).raise_for_status()
    moved_room = post(client, closed, "add", u.pointer, draft_id=draft["draft_id"]).json()
    assert moved_room["outcome"] == "created" and moved_room["timing"]["ahead_s"] == 0.0
    draft = send_draft(client, so_far, "add", u.pointer).json()
    two_spots = u.pointer + [dict(p, t=p["t"] + 10, x=p["x"] + 1.5) for p in u.pointer]
    elsewhere = post(client, closed, "add", two_spots, draft_id=draft["draft_id"], dry_run=True).json()
    assert elsewhere["timing"]["ahead_s"] == 0.0


def test_a_draft_whose_voice_went_on_is_not_used(client, room):
    """The person paused mid-sentence: the draft heard half a command, the command is heard whole."""
    u = utterance("u01_enus")
    whole = pcm("u01_enus")
    draft = send_draft(client, whole[: len(whole) // 2], "add", u.pointer[: len(u.pointer) // 2]).json()
    body = post(client, pcm_wav(whole), "add", u.pointer, draft_id=draft["draft_id"]).json()
    assert body["outcome"] == "created" and body["labels"] == ["tissue box"]
    assert body["timing"]["ahead_s"] == 0.0 and body["timing"]["stt_s"] > 0


def test_a_draft_serves_one_command_of_its_own_mode(client, room):
    u = utterance("u01_enus")
    so_far = pcm("u01_enus")
    closed = pcm_wav(np.concatenate([so_far, quiet(0.3)]))
    draft = send_draft(client, so_far, "add", u.pointer).json()
    other_mode = post(client, closed, "take", u.pointer, draft_id=draft["draft_id"]).json()
    assert other_mode["timing"]["ahead_s"] == 0.0
    again = post(client, closed, "add", u.pointer, draft_id=draft["draft_id"]).json()  # taken once, then gone
    assert again["outcome"] == "created" and again["timing"]["ahead_s"] == 0.0
    unknown = post(client, closed, "add", u.pointer, draft_id="00000000-0000-4000-8000-000000000000").json()
    assert unknown["outcome"] == "created" and unknown["timing"]["ahead_s"] == 0.0


def test_a_keyword_command_is_answered_from_its_draft(client, room):
    u = utterance("u16_enus")  # "delete" while pointing at the beacon
    spot = u.pointer[-1]
    client.post(
        "/v1/beacons", json={"position": {"x": spot["x"], "y": 0, "z": spot["z"]}, "label_id": room["chair"]["id"]}
    )
    so_far = pcm("u16_enus")
    draft = send_draft(client, so_far, "delete", u.pointer).json()
    body = post(client, pcm_wav(np.concatenate([so_far, quiet(0.35)])), "delete", u.pointer, draft_id=draft["draft_id"])
    assert body.json()["outcome"] == "deleted" and body.json()["timing"]["ahead_s"] > 0


DRAFT_CASES = {"unknown mode", "request not JSON", "NaN in pointer", "times not increasing", "too many samples"}
DRAFT_CASES |= {"unknown field", "not a WAV", "empty WAV", "too long WAV"}


BAD_DRAFTS = [b for b in bad_requests() if b[0] in DRAFT_CASES]


@pytest.mark.parametrize("name, wav, request_json, status", BAD_DRAFTS, ids=[b[0] for b in BAD_DRAFTS])
def test_bad_drafts_are_problems_and_keep_nothing(client, room, name, wav, request_json, status):
    before = counts(client)
    r = client.post(
        "/v1/interactions/drafts", files={"audio": ("c.wav", wav, "audio/wav")}, data={"request": request_json}
    )
    assert_problem(r, status)
    assert counts(client) == before


def test_drafts_are_forgotten_after_their_time():
    from mrpos.backend.inference.audio import Audio
    from mrpos.backend.inference.listen import Understood
    from mrpos.backend.services.drafts import Drafts

    now = [0.0]
    drafts = Drafts(ttl_s=10.0, clock=lambda: now[0])
    audio = Audio(np.zeros(RATE, np.float32), RATE, 1)
    understood = Understood("take", 0.1)
    first = drafts.keep("hololens-1", "take", audio, understood)
    drafts.keep("hololens-1", "take", audio, understood)  # the voice went on
    assert drafts.take("hololens-1", first.id, "take") is None  # replaced
    kept = drafts.keep("hololens-1", "take", audio, understood)
    assert drafts.take("phone-1", kept.id, "take") is None  # another token's
    assert drafts.take("hololens-1", kept.id, "take") is kept
    stale = drafts.keep("hololens-1", "take", audio, understood)
    now[0] = 10.0
    assert drafts.take("hololens-1", stale.id, "take") is None


def test_releasing_a_moment_keeps_the_one_that_replaced_it():
    from mrpos.backend.services.moments import Latest

    @dataclass(frozen=True)
    class Moment:
        id: str
        expires: float

    held: Latest[Moment] = Latest(ttl_s=10.0, clock=lambda: 0.0)
    old = held.hold("phone-1", Moment("a", held.expiry()))
    new = held.hold("phone-1", Moment("b", held.expiry()))
    held.release("phone-1", old)  # e.g. a question answered just as a new one was asked
    assert held.get("phone-1") is new
    held.release("phone-1", new)
    assert held.get("phone-1") is None


@pytest.mark.parametrize("closes_in_s", [-0.1, 2.5, "soon"])
def test_a_draft_says_how_soon_its_voice_closes_within_reason(client, room, closes_in_s):
    u = utterance("u01_enus")
    before = counts(client)
    r = client.post(
        "/v1/interactions/drafts",
        files={"audio": ("so-far.wav", u.wav.read_bytes(), "audio/wav")},
        data={"request": json.dumps({"mode": "add", "pointer": u.pointer, "closes_in_s": closes_in_s})},
    )
    assert_problem(r, 422)
    assert counts(client) == before
