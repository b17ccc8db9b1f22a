"""The paper's interactions end to end: real WAVs, real faster-whisper and llama.cpp, real SQLite."""

import io
import json
import math
import wave

import numpy as np
import pytest

from tests.api.helpers import assert_problem, counts
from tests.support.corpus import utterance


def post(client, uid_or_wav, mode=None, pointer=None, **extra):
    if isinstance(uid_or_wav, str):
        u = utterance(uid_or_wav)
        wav, mode, pointer = u.wav.read_bytes(), mode or u.mode, u.pointer if pointer is None else pointer
    else:
        wav = uid_or_wav
    request = {"mode": mode, "pointer": pointer or [], **extra}
    return client.post(
        "/v1/interactions", files={"audio": ("cmd.wav", wav, "audio/wav")}, data={"request": json.dumps(request)}
    )


def yaw_deg(q):
    return math.degrees(math.atan2(2 * (q["x"] * q["z"] + q["w"] * q["y"]), 1 - 2 * (q["x"] ** 2 + q["y"] ** 2)))


def assert_at_truth(beacon, truth):
    assert math.hypot(beacon["position"]["x"] - truth["x"], beacon["position"]["z"] - truth["z"]) < 0.05
    assert beacon["position"]["y"] == 0.0
    assert abs(math.remainder(yaw_deg(beacon["rotation"]) - truth["yaw_deg"], 360)) < 2.0


def test_add_one_beacon(client, room):
    r = post(client, "u01_enus")
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["outcome"] == "created" and body["labels"] == ["tissue box"] and body["method"] == "verified"
    [b] = body["beacons"]
    assert b["label_id"] == room["tissue box"]["id"] and b["created_by"] == "hololens-1"
    assert_at_truth(b, utterance("u01_enus").truth[0])
    timing = {"voice_s", "voice_heard_s", "stt_s", "extract_s", "clustering_s", "total_s", "ahead_s"}
    assert set(body["timing"]) == timing and body["timing"]["ahead_s"] == 0.0  # no draft was sent
    assert body["timing"]["voice_heard_s"] is None  # measured in study trials only
    assert body["timing"]["total_s"] >= body["timing"]["stt_s"] > 0
    assert [x["id"] for x in client.get("/v1/beacons").json()] == [b["id"]]


@pytest.mark.parametrize("uid", ["u02_enus", "u08_mbus2", "u12_mbus1"])
def test_add_three_beacons_in_one_atomic_append(client, room, uid):
    before = counts(client)[0]
    body = post(client, uid).json()
    u = utterance(uid)
    assert body["labels"] == u.labels and body["outcome"] == "created"
    for b, truth in zip(body["beacons"], u.truth, strict=True):
        assert b["label_id"] == room[truth["label"]]["id"]
        assert_at_truth(b, truth)
    events = client.get("/v1/events", params={"after": before}).json()["events"]
    assert [e["type"] for e in events] == ["BeaconCreated"] * 3
    assert len({e["metadata"]["correlation_id"] for e in events}) == 1  # one request: one undo takes all
    assert client.post("/v1/undo").json()["undone"] == [e["seq"] for e in reversed(events)]


def test_dry_run_previews_without_recording(client, room):
    before = counts(client)
    body = post(client, "u06_enus", dry_run=True).json()
    assert body["outcome"] == "preview" and body["beacons"] == []
    assert [c["label"] for c in body["candidates"]] == ["tissue box", "chair"]
    for c, truth in zip(body["candidates"], utterance("u06_enus").truth, strict=True):
        assert_at_truth(c, truth)
    assert counts(client) == before


def test_take_then_edit_moves_and_reaims_the_beacon(client, room):
    take = utterance("u14_enus")
    spot = take.pointer[-1]
    beacon = client.post(
        "/v1/beacons", json={"position": {"x": spot["x"], "y": 0, "z": spot["z"]}, "label_id": room["chair"]["id"]}
    ).json()
    taken = post(client, "u14_enus").json()
    assert taken["outcome"] == "selected" and taken["beacons"][0]["id"] == beacon["id"]
    assert counts(client)[0] == 7  # six labels and the beacon: selecting records nothing

    edit = post(client, "u13_enus", beacon_id=beacon["id"]).json()
    assert edit["outcome"] == "moved" and edit["labels"] == ["flower pot"]
    [moved] = edit["beacons"]
    assert moved["id"] == beacon["id"] and moved["label_id"] == room["flower pot"]["id"] and moved["version"] == 2
    assert_at_truth(moved, utterance("u13_enus").truth[0])
    assert client.get("/v1/events", params={"after": 7}).json()["events"][0]["type"] == "BeaconMoved"


def test_take_by_raycast_id_and_delete_by_pointing(client, room):
    spot = utterance("u16_enus").pointer[-1]
    near = client.post(
        "/v1/beacons", json={"position": {"x": spot["x"], "y": 0, "z": spot["z"]}, "label_id": room["chair"]["id"]}
    ).json()
    far = client.post(
        "/v1/beacons", json={"position": {"x": spot["x"] + 2, "y": 0, "z": spot["z"]}, "label_id": room["chair"]["id"]}
    ).json()
    assert post(client, "u14_enus", beacon_id=far["id"]).json()["beacons"][0]["id"] == far["id"]
    gone = post(client, "u16_enus").json()
    assert gone["outcome"] == "deleted" and gone["beacons"][0]["id"] == near["id"]
    assert [b["id"] for b in client.get("/v1/beacons").json()] == [far["id"]]


@pytest.mark.parametrize("mode", ["go", "delete", "take"])
def test_background_talk_never_acts(client, room, mode):
    spot = utterance("u16_enus").pointer[-1]
    client.post(
        "/v1/beacons", json={"position": {"x": spot["x"], "y": 0, "z": spot["z"]}, "label_id": room["chair"]["id"]}
    )
    before = counts(client)
    body = post(client, "u18_enus", mode=mode, pointer=utterance("u16_enus").pointer).json()
    assert body["outcome"] == "ignored" and "lunch" in body["reason"] and body["beacons"] == []
    assert counts(client) == before


@pytest.mark.parametrize("uid, why", [("u17_enus", "no place called 'piano'"), ("u18_mbus2", "names no known place")])
def test_add_naming_no_known_place_creates_nothing_and_says_why(client, room, uid, why):
    before = counts(client)
    body = post(client, uid).json()
    assert body["outcome"] == "ignored" and why in body["reason"] and "tissue box" in body["reason"]
    assert counts(client) == before


def test_an_answer_that_ran_out_of_time_says_so(db_path, tokens, room_labels_json):
    """Talk naming no place is heard again by the second model; with no time for it, nothing is
    made, and the reason says the server was busy rather than only that no place was named."""
    from fastapi.testclient import TestClient

    from mrpos.backend.api import create_app
    from mrpos.backend.settings import Settings
    from tests.support.server import bearer

    with TestClient(create_app(Settings(db=db_path, answer_budget_s=0.001)), headers=bearer(tokens.headset)) as c:
        for item in room_labels_json:
            c.post("/v1/labels", json=item)
        before = counts(c)
        body = post(c, "u18_enus").json()  # "hmm, I wonder what is for lunch today"
        assert body["outcome"] == "ignored" and "names no known place" in body["reason"], body
        assert "the server was busy" in body["reason"] and "say it again" in body["reason"], body
        assert counts(c) == before


def test_go_requests_navigation_to_the_pointed_beacon(client, room, robot):
    spot = utterance("u15_enus").pointer[-1]
    b = client.post(
        "/v1/beacons", json={"position": {"x": spot["x"], "y": 0, "z": spot["z"]}, "label_id": room["chair"]["id"]}
    ).json()
    body = post(client, "u15_enus").json()
    assert body["outcome"] == "navigating" and body["beacons"][0]["id"] == b["id"]
    nav = body["navigation"]
    assert nav["status"] == "requested" and nav["beacon_id"] == b["id"]
    assert nav["goal"] == {"position": b["position"], "rotation": b["rotation"]}
    assert client.get(f"/v1/navigations/{nav['id']}").json()["status"] == "requested"
    assert client.get("/v1/events").json()["events"][-1]["type"] == "NavigationRequested"


def test_fewer_pointed_spots_than_named_places_is_a_problem(client, room):
    one_spot = [{"t": i * 0.1, "x": 1.0, "y": 0.0, "z": 1.0} for i in range(30)]
    before = counts(client)
    body = assert_problem(post(client, "u02_enus", pointer=one_spot), 422)
    assert body["pointed"] == 1 and body["named"] == 3
    assert counts(client) == before


def test_retried_interaction_with_idempotency_key_creates_once(client, room):
    key = {"Idempotency-Key": "voice-cmd-1"}
    u = utterance("u01_enus")

    def send():
        return client.post(
            "/v1/interactions",
            files={"audio": ("c.wav", u.wav.read_bytes(), "audio/wav")},
            data={"request": json.dumps({"mode": "add", "pointer": u.pointer})},
            headers=key,
        )

    first, again = send(), send()
    assert first.json() == again.json() and again.headers["Idempotent-Replayed"] == "true"
    assert len(client.get("/v1/beacons").json()) == 1


def silent_wav(seconds: float) -> bytes:
    buf = io.BytesIO()
    with wave.open(buf, "wb") as w:
        w.setnchannels(1), w.setsampwidth(2), w.setframerate(16000)
        w.writeframes(np.zeros(int(seconds * 16000), dtype="<i2").tobytes())
    return buf.getvalue()


def bad_requests():
    ok = utterance("u01_enus")
    wav, ptr = ok.wav.read_bytes(), ok.pointer
    backwards = [dict(p, t=-p["t"]) for p in ptr]
    return [
        ("unknown mode", wav, json.dumps({"mode": "fly", "pointer": ptr}), 422),
        ("request not JSON", wav, "{mode: add", 422),
        ("NaN in pointer", wav, json.dumps({"mode": "add", "pointer": ptr}).replace(str(ptr[0]["x"]), "NaN", 1), 422),
        ("times not increasing", wav, json.dumps({"mode": "add", "pointer": backwards}), 422),
        (
            "too many samples",
            wav,
            json.dumps({"mode": "add", "pointer": [dict(ptr[0], t=i * 0.1) for i in range(3001)]}),
            422,
        ),
        ("unknown field", wav, json.dumps({"mode": "add", "pointer": ptr, "speed": 3}), 422),
        (
            "unknown beacon",
            wav,
            json.dumps({"mode": "take", "pointer": ptr, "beacon_id": "00000000-0000-4000-8000-000000000000"}),
            422,
        ),
        (
            "edit without beacon",
            utterance("u13_enus").wav.read_bytes(),
            json.dumps({"mode": "edit", "pointer": utterance("u13_enus").pointer}),
            422,
        ),
        ("not a WAV", b"OggS" + b"\x00" * 2000, json.dumps({"mode": "add", "pointer": ptr}), 415),
        ("empty WAV", silent_wav(0), json.dumps({"mode": "add", "pointer": ptr}), 422),
        ("too long WAV", silent_wav(31), json.dumps({"mode": "add", "pointer": ptr}), 422),
    ]


@pytest.mark.parametrize("name, wav, request_json, status", bad_requests(), ids=[b[0] for b in bad_requests()])
def test_bad_interaction_requests_are_problems_and_record_nothing(client, room, name, wav, request_json, status):
    before = counts(client)
    r = client.post("/v1/interactions", files={"audio": ("c.wav", wav, "audio/wav")}, data={"request": request_json})
    assert_problem(r, status)
    assert counts(client) == before


def test_missing_parts_and_wrong_role(client, room, tokens):
    from tests.support.server import bearer

    assert_problem(client.post("/v1/interactions", data={"request": json.dumps({"mode": "add"})}), 422)
    assert_problem(client.post("/v1/interactions", files={"audio": ("c.wav", silent_wav(1), "audio/wav")}), 422)
    r = client.post(
        "/v1/interactions",
        files={"audio": ("c.wav", silent_wav(1), "audio/wav")},
        data={"request": json.dumps({"mode": "add"})},
        headers=bearer(tokens.viewer),
    )
    assert_problem(r, 403)


def test_stt_and_extract_endpoints(client, room):
    r = client.post("/v1/stt", files={"audio": ("c.wav", utterance("u16_enus").wav.read_bytes(), "audio/wav")})
    body = r.json()
    assert (
        r.status_code == 200
        and body["text"].lower().strip(".") == "delete"
        and body["audio_s"] == pytest.approx(1.486, abs=0.01)
    )
    assert_problem(client.post("/v1/stt", files={"audio": ("c.mp3", b"ID3" + b"\x00" * 99, "audio/mpeg")}), 415)
    got = client.post("/v1/labels/extract", json={"text": "one facing the telly and one facing the chair"}).json()
    assert got["labels"] == ["television", "chair"] and got["method"] == "verified" and got["extract_s"] >= 0
    assert_problem(client.post("/v1/labels/extract", json={"text": "x", "strategy": "magic"}), 422)


def test_extract_with_the_llm_chooses_among_the_places_the_words_support(db_path, tokens, room_labels_json):
    from fastapi.testclient import TestClient

    from mrpos.backend.api import create_app
    from mrpos.backend.settings import Settings
    from tests.support.server import bearer

    # a generous budget: this is about what the model answers, not how fast a busy machine is
    with TestClient(create_app(Settings(db=db_path, llm_budget_s=60)), headers=bearer(tokens.headset)) as c:
        for item in room_labels_json:
            c.post("/v1/labels", json=item)
        llm = c.post("/v1/labels/extract", json={"text": "face the chair", "strategy": "llm"}).json()
        assert llm["method"] == "llm" and llm["labels"] == ["chair"]


def spoken(text: str, voice: str = "en-gb", wpm: int = 160) -> bytes:
    from tests.support import speechgen

    return speechgen.spoken(text, voice, wpm)


def beacon_at_rest(client, room, pointer):
    spot = pointer[-1]
    return client.post(
        "/v1/beacons", json={"position": {"x": spot["x"], "y": 0, "z": spot["z"]}, "label_id": room["chair"]["id"]}
    ).json()


@pytest.mark.parametrize(
    "mode, text",
    [
        ("go", "no"),
        ("go", "oh no"),
        ("go", "I think we should all go to lunch now"),
        ("delete", "the lead"),
        ("delete", "delay it"),
        ("take", "make it"),
    ],
)
def test_words_that_sound_like_the_keyword_never_act(client, room, mode, text):
    pointer = utterance("u16_enus").pointer
    beacon_at_rest(client, room, pointer)
    before = counts(client)
    body = post(client, spoken(text), mode=mode, pointer=pointer).json()
    assert body["outcome"] == "ignored" and body["beacons"] == [] and body["reason"], body
    assert counts(client) == before


@pytest.mark.parametrize("text", ["Go through all of them.", "Visit them in order."])
def test_a_spoken_tour_drives_through_every_beacon_in_the_order_they_were_made(client, room, text):
    made = [
        client.post("/v1/beacons", json={"position": {"x": x, "y": 0, "z": z}, "label_id": room["chair"]["id"]}).json()
        for x, z in ((0.5, 0.5), (1.5, 0.5), (1.0, 1.5))
    ]
    r = post(client, spoken(text, "flite:slt", 150), mode="go", pointer=[], robot_id="robot-2")
    body = r.json()
    assert r.status_code == 200 and body["outcome"] == "navigating", body
    nav = body["navigation"]
    assert nav["robot_id"] == "robot-2"  # the robot the page chose
    assert [w["beacon_id"] for w in nav["waypoints"]] == [b["id"] for b in made]
    assert "route through all 3 beacons" in " ".join(body["notes"])


def test_a_spoken_tour_with_one_beacon_says_to_point_at_it(client, room):
    client.post("/v1/beacons", json={"position": {"x": 0.5, "y": 0, "z": 0.5}, "label_id": room["chair"]["id"]})
    before = counts(client)
    body = post(client, spoken("Go through all of them.", "flite:slt", 150), mode="go", pointer=[]).json()
    assert body["outcome"] == "ignored" and "one beacon" in body["reason"], body
    assert counts(client) == before


def test_a_go_the_first_model_mishears_is_heard_by_the_second(client, room, robot):
    u = utterance("u15_mbus1")  # tiny.en writes "No."; whisper base writes "Go!"
    b = beacon_at_rest(client, room, u.pointer)
    body = post(client, "u15_mbus1").json()
    assert body["outcome"] == "navigating" and body["beacons"][0]["id"] == b["id"], body


def test_a_keyword_only_a_steered_reading_hears_asks_again(db_path, tokens, room_labels_json):
    from fastapi.testclient import TestClient

    from mrpos.backend.api import create_app
    from mrpos.backend.settings import Settings
    from tests.support.server import bearer

    app = create_app(Settings(db=db_path, stt_second_model=""))  # no second opinion to ask
    with TestClient(app, headers=bearer(tokens.headset)) as c:
        for item in room_labels_json:
            c.post("/v1/labels", json=item)
        u = utterance("u15_mbus1")
        spot = u.pointer[-1]
        c.post("/v1/beacons", json={"position": {"x": spot["x"], "y": 0, "z": spot["z"]}})
        before = counts(c)
        body = post(c, "u15_mbus1").json()
        assert body["outcome"] == "ignored" and "say 'go' again" in body["reason"], body
        assert counts(c) == before


@pytest.mark.parametrize(
    "mode, text",
    [
        ("add", "the chair is broken again"),
        ("add", "see you by the coffee machine"),
        ("add", "who moved the flower pot?"),
        ("add", "I left my bag next to the television"),
        ("edit", "the water bottle is empty"),
        ("delete", "did anyone see the tissue box"),
    ],
)
def test_talk_that_names_a_place_makes_moves_and_deletes_nothing(client, room, mode, text):
    pointer = utterance("u01_enus").pointer
    b = beacon_at_rest(client, room, pointer)
    before = counts(client)
    extra = {"beacon_id": b["id"]} if mode == "edit" else {}
    body = post(client, spoken(text), mode=mode, pointer=pointer, **extra).json()
    assert body["outcome"] == "ignored" and body["beacons"] == [], body
    if mode != "delete":
        assert "did not sound like a request for a beacon" in body["reason"], body
        assert any("not taken as a place to face" in n for n in body["notes"]), body
    assert counts(client) == before


def test_talk_the_first_model_reads_as_talk_is_never_made_a_request_by_the_second(db_path, tokens, room_labels_json):
    """Readings that disagree on whether a request was made get the safe answer. With a 6 s
    encoder margin, base (the second model) read "the water bottle is empty" as the bare name
    "water bottle," and the beacon moved (AMD EPYC): a second reading that drops most of the words
    the first heard does not make a request of what the first judged talk."""
    from fastapi.testclient import TestClient

    from mrpos.backend.api import create_app
    from mrpos.backend.settings import Settings
    from tests.support.server import bearer

    app = create_app(Settings(db=db_path, stt_fit_margin_s=6.0, answer_budget_s=100))
    with TestClient(app, headers=bearer(tokens.headset)) as c:
        made = {item["name"]: c.post("/v1/labels", json=item).json() for item in room_labels_json}
        pointer = utterance("u01_enus").pointer
        b = beacon_at_rest(c, made, pointer)
        before = counts(c)
        body = post(c, spoken("the water bottle is empty"), mode="edit", pointer=pointer, beacon_id=b["id"]).json()
        assert body["outcome"] == "ignored" and body["beacons"] == [], body
        assert not any("the second model heard" in n for n in body["notes"]), body
        assert counts(c) == before


@pytest.mark.parametrize(
    "text, label",
    [
        ("so it faces the chair", "chair"),
        ("one here looking at the coffee machine", "coffee machine"),
        ("television", "television"),  # a bare name, the pointer resting on a spot
    ],
)
def test_commands_in_other_shapes_still_make_their_beacon(client, room, text, label):
    body = post(client, spoken(text), mode="add", pointer=utterance("u01_enus").pointer).json()
    assert body["outcome"] == "created" and body["labels"] == [label], body
