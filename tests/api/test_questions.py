"""Asking instead of dropping: a question's beacons are made by a yes (spoken or pressed) and by
nothing else — a no, another sentence or the time running out records nothing."""

import json

import pytest

from mrpos.backend.domain import poses
from mrpos.backend.domain.pointer import Sample, cluster
from mrpos.backend.store import queries
from tests.api.helpers import assert_problem, counts, enrol
from tests.support import speechgen

ACTOR = "hololens-1"  # the headset token's name (tests/conftest.py)


def ask(client, *names: str, mode: str = "add", taken: str | None = None):
    """A question held for the headset, as the service holds one for a command it asks about."""
    store = client.app.state.services.store
    with store.read() as tx:
        by_name = {label.name: label for label in queries.list_labels(tx.conn)}
    samples = [Sample(0.1 * k, 1.0 + 2.0 * (k // 10), 0.0, 0.5) for k in range(10 * len(names))]
    candidates = poses.calculate([by_name[n] for n in names], cluster(samples))
    return client.app.state.services.asks.ask(ACTOR, mode, "heard something", candidates, taken)


def post_voice(client, text: str, mode: str = "add", **extra):
    request = {"mode": mode, "pointer": [{"t": 0.0, "x": 0.0, "y": 0.0, "z": 0.0}], **extra}
    wav = speechgen.spoken(text, "en-gb", 150)
    return client.post(
        "/v1/interactions",
        files={"audio": ("cmd.wav", wav, "audio/wav")},
        data={"request": json.dumps(request)},
    )


def test_the_yes_button_makes_what_was_asked_once(client, room):
    q = ask(client, "tissue box", "chair")
    before = counts(client)
    r = client.post(f"/v1/interactions/questions/{q.id}", json={"answer": "yes"})
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["outcome"] == "created" and body["labels"] == ["tissue box", "chair"]
    assert [b["label_id"] for b in body["beacons"]] == [room["tissue box"]["id"], room["chair"]["id"]]
    assert counts(client)[0] == before[0] + 2  # two BeaconCreated events, nothing else
    again = client.post(f"/v1/interactions/questions/{q.id}", json={"answer": "yes"})
    assert "answered or expired" in assert_problem(again, 404)["detail"]
    assert counts(client)[0] == before[0] + 2


def test_no_drops_the_question_and_records_nothing(client, room):
    q = ask(client, "tissue box")
    before = counts(client)
    body = client.post(f"/v1/interactions/questions/{q.id}", json={"answer": "no"}).json()
    assert body["outcome"] == "ignored" and body["beacons"] == [] and "nothing was made" in body["reason"]
    assert counts(client) == before
    assert_problem(client.post(f"/v1/interactions/questions/{q.id}", json={"answer": "yes"}), 404)


def test_an_expired_question_cannot_be_confirmed(client, room):
    asks = client.app.state.services.asks
    now = [1000.0]
    asks.clock = lambda: now[0]
    q = ask(client, "tissue box")
    now[0] += 10.5
    before = counts(client)
    assert_problem(client.post(f"/v1/interactions/questions/{q.id}", json={"answer": "yes"}), 404)
    assert counts(client) == before


@pytest.mark.parametrize("answer", ["maybe", "", None])
def test_a_bad_answer_is_refused_and_keeps_the_question(client, room, answer):
    q = ask(client, "tissue box")
    before = counts(client)
    r = client.post(f"/v1/interactions/questions/{q.id}", json={"answer": answer})
    assert_problem(r, 422)
    assert counts(client) == before
    assert client.app.state.services.asks.pending(ACTOR) is q


def test_another_token_cannot_answer_a_question(client, room, tokens):
    q = ask(client, "tissue box")
    other = {"Authorization": f"Bearer {tokens.other_headset}"}
    assert_problem(client.post(f"/v1/interactions/questions/{q.id}", json={"answer": "yes"}, headers=other), 404)
    assert client.app.state.services.asks.pending(ACTOR) is q


def test_a_spoken_yes_makes_what_was_asked(client, room):
    q = ask(client, "chair")
    r = post_voice(client, "yes please")
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["outcome"] == "created", body
    assert [b["label_id"] for b in body["beacons"]] == [room["chair"]["id"]]
    assert body["beacons"][0]["position"] == {"x": q.candidates[0].position.x, "y": 0.0, "z": 0.5}
    assert client.app.state.services.asks.pending(ACTOR) is None


def test_a_spoken_no_drops_the_question(client, room):
    ask(client, "chair")
    before = counts(client)
    body = post_voice(client, "no, not that").json()
    assert body["outcome"] == "ignored" and body["beacons"] == []
    assert counts(client) == before
    assert client.app.state.services.asks.pending(ACTOR) is None


def test_capture_must_be_hold_or_listening(client, room):
    before = counts(client)
    r = post_voice(client, "make one here facing the chair", capture="shouting")
    assert "capture" in assert_problem(r, 422)["detail"]
    assert counts(client) == before


def test_in_a_trial_the_yes_is_recorded_and_counted_as_the_add_it_made(client, room, tokens):
    from tests.api.helpers import at
    from tests.support.server import bearer

    admin = {"headers": bearer(tokens.admin)}
    target = {"position": at(1.0, 0.5), "yaw_deg": 0.0, "label_id": room["chair"]["id"]}
    study = client.post(
        "/v1/studies",
        json={"name": "asked", "conditions": ["mrpos", "manual"], "stages": [{"name": "S1", "targets": [target]}]},
        **admin,
    ).json()
    enrol(client, study["id"], "P01", admin)
    body = {"participant": "P01", "condition": "mrpos", "stage": "S1", "token_name": ACTOR}
    trial = client.post(f"/v1/studies/{study['id']}/trials", json=body, **admin).json()
    q = ask(client, "chair")  # the command that asked is recorded when it asks (outcome asked)
    made = client.post(f"/v1/interactions/questions/{q.id}", json={"answer": "yes"}).json()
    ended = client.post(f"/v1/trials/{trial['id']}/end", **admin).json()
    assert [(c["mode"], c["outcome"]) for c in ended["commands"]] == [("yes", "created")]
    m = ended["metrics"]
    assert (m["adds"], m["edits"], m["missing"]) == (1, 0, 0)  # by the paper's count: the Add it performed
    assert m["targets"][0]["beacon_id"] == made["beacons"][0]["id"]
