"""A study session as a lab runs one: consent before the first trial, practice rounds apart, a
clean room per trial (and the room given back), and the condition enforced on spoken commands."""

import csv
import io
import zipfile

import pytest

from tests.api.helpers import assert_problem, at, counts, enrol, head
from tests.api.test_studies import make_study, yaw_quat

TRIAL = {"participant": "P01", "condition": "manual", "stage": "Stage 1", "token_name": "hololens-1"}


@pytest.fixture
def admin(client, tokens):
    from tests.support.server import bearer

    return {"headers": bearer(tokens.admin)}


def start(client, admin, study_id: str, **over) -> dict:
    r = client.post(f"/v1/studies/{study_id}/trials", json={**TRIAL, **over}, **admin)
    assert r.status_code == 201, r.text
    return r.json()


def test_a_trial_starts_only_after_the_participant_s_consent_to_a_version_of_the_study_s_text(client, admin):
    texts = [{"version": "v1", "text": "I agree to take part."}, {"version": "v2", "text": "I agree, as amended."}]
    stages = [{"name": "Stage 1", "targets": [{"position": at(0, 1), "yaw_deg": 0.0}]}]
    body = {"name": "consented", "conditions": ["manual", "mrpos"], "stages": stages, "consent": texts}
    study = client.post("/v1/studies", json=body, **admin).json()
    assert study["consent"] == texts
    sid = study["id"]
    client.post(f"/v1/studies/{sid}/participants", json={"code": "P01"}, **admin)
    refused = assert_problem(client.post(f"/v1/studies/{sid}/trials", json=TRIAL, **admin), 409)
    assert "consent" in refused["detail"] and refused["consent_versions"] == ["v1", "v2"]
    before = counts(client)
    consent = f"/v1/studies/{sid}/participants/P01/consent"
    assert "'v3'" in assert_problem(client.post(consent, json={"version": "v3"}, **admin), 422)["detail"]
    assert_problem(client.post(f"/v1/studies/{sid}/participants/P02/consent", json={"version": "v1"}, **admin), 404)
    assert_problem(client.post(consent, json={"version": "v1"}), 403)  # the experimenter records it, not a headset
    assert_problem(client.post(consent, json={}, **admin), 422)
    assert counts(client) == before  # refused: nothing recorded
    r = client.post(consent, json={"version": "v2"}, **admin)
    assert r.status_code == 201, r.text
    agreed = r.json()
    assert agreed["participant"] == "P01" and agreed["version"] == "v2" and agreed["at"].endswith("Z")
    [p01] = client.get(f"/v1/studies/{sid}", **admin).json()["participants"]
    assert p01["consent"] == agreed
    start(client, admin, sid)


def test_a_study_without_consent_texts_takes_the_kit_s_template_and_bad_texts_are_refused(client, admin):
    study = make_study(client, admin)
    [template] = study["consent"]
    assert template["text"].startswith("TEMPLATE:")  # a lab sees it must be replaced
    body = {
        "name": "s",
        "conditions": ["manual"],
        "stages": [{"name": "A", "targets": [{"position": at(0, 1), "yaw_deg": 0}]}],
    }
    before = counts(client)
    twice = [{"version": "v1", "text": "a"}, {"version": "v1", "text": "b"}]
    assert_problem(client.post("/v1/studies", json={**body, "consent": twice}, **admin), 422)
    assert_problem(client.post("/v1/studies", json={**body, "consent": [{"version": "v1", "text": ""}]}, **admin), 422)
    assert_problem(
        client.post("/v1/studies", json={**body, "consent": [{"version": " v1", "text": "x"}]}, **admin), 422
    )
    assert counts(client) == before


def test_each_trial_starts_in_a_clean_room_and_its_end_may_give_the_room_back(client, admin):
    study = make_study(client, admin)
    sid = study["id"]
    enrol(client, sid, "P01", admin)
    label = client.post("/v1/labels", json={"name": "lamp", "position": at(2, 2)}, **admin).json()
    earlier = [client.post("/v1/beacons", json={"position": at(x, 1), "rotation": yaw_quat(0)}).json() for x in (1, 2)]
    trial = start(client, admin, sid)
    assert sorted(trial["cleared"]) == sorted(b["id"] for b in earlier)
    assert client.get("/v1/beacons").json() == []  # cleared, as events
    assert [x["id"] for x in client.get("/v1/labels").json()] == [label["id"]]  # the labels stay
    deleted = client.get("/v1/events", params={"type": "BeaconDeleted"}).json()["events"]
    assert sorted(e["stream_id"] for e in deleted) == sorted(b["id"] for b in earlier)
    assert all(e["seq"] < trial_seq(client, trial["id"]) for e in deleted)  # before the trial: not its actions
    made = client.post("/v1/beacons", json={"position": at(-0.6, 3.54), "rotation": yaw_quat(210)}).json()
    assert_problem(client.post(f"/v1/trials/{trial['id']}/end", json={"restore": True}), 403)  # the experimenter's
    ended = client.post(f"/v1/trials/{trial['id']}/end", json={"restore": True}, **admin).json()
    m = ended["metrics"]
    assert (m["adds"], m["deletes"], m["missing"]) == (1, 0, 0)  # the room given back after the end
    assert m["targets"][0]["beacon_id"] == made["id"]
    assert sorted(b["id"] for b in client.get("/v1/beacons").json()) == sorted(b["id"] for b in earlier)
    assert [e["type"] for e in client.get("/v1/events", params={"after": head(client) - 4}).json()["events"]] == [
        "TrialEnded",
        "BeaconDeleted",
        "BeaconRestored",
        "BeaconRestored",
    ]
    # the next trial may keep the room as it stands
    kept = start(client, admin, sid, stage="Stage 2", clear_room=False)
    assert kept["cleared"] == [] and len(client.get("/v1/beacons").json()) == 2
    client.post(f"/v1/trials/{kept['id']}/end", **admin)


def trial_seq(client, trial_id: str) -> int:
    [started] = [
        e
        for e in client.get("/v1/events", params={"type": "TrialStarted"}).json()["events"]
        if e["stream_id"] == trial_id
    ]
    return started["seq"]


def test_a_practice_round_is_listed_apart_and_in_no_statistic(client, admin):
    study = make_study(client, admin)
    sid = study["id"]
    enrol(client, sid, "P01", admin)
    practice = start(client, admin, sid, practice=True)
    assert practice["practice"] is True
    client.post("/v1/beacons", json={"position": at(0, 0), "rotation": yaw_quat(0)})
    client.post(f"/v1/trials/{practice['id']}/end", **admin)
    scored = start(client, admin, sid)
    assert scored["practice"] is False
    client.post("/v1/beacons", json={"position": at(-0.6, 3.54), "rotation": yaw_quat(210)})
    client.post(f"/v1/trials/{scored['id']}/end", **admin)
    z = zipfile.ZipFile(io.BytesIO(client.get(f"/v1/studies/{sid}/report", **admin).content))
    rows = list(csv.DictReader(io.TextIOWrapper(z.open("trials.csv"))))
    assert len(rows) == 1 and rows[0]["adds"] == "1"
    [listed] = list(csv.DictReader(io.TextIOWrapper(z.open("practice.csv"))))
    assert (listed["participant"], listed["condition"], listed["adds"]) == ("P01", "manual", "1")
    summary = list(csv.DictReader(io.TextIOWrapper(z.open("summary.csv"))))
    adds = [r for r in summary if r["stage"] == "Stage 1" and r["condition"] == "manual" and r["metric"] == "adds"]
    assert [r["n"] for r in adds] == ["1"]  # the practice round is not a second trial of the stage


def test_a_manual_trial_refuses_spoken_commands_and_counts_each_as_an_attempt(client, admin, room):
    from tests.api.test_interactions import post

    study = make_study(client, admin)
    sid = study["id"]
    enrol(client, sid, "P01", admin)
    trial = start(client, admin, sid)
    before = head(client)
    body = assert_problem(post(client, "u01_enus"), 409)
    assert body["type"] == "urn:mrpos:problem:spoken-commands-off" and body["trial_id"] == trial["id"]
    assert "by hand" in body["detail"]
    assert client.get("/v1/beacons").json() == []
    [attempt] = client.get(f"/v1/trials/{trial['id']}").json()["commands"]
    assert (attempt["mode"], attempt["outcome"], attempt["labels"]) == ("add", "refused", [])
    assert head(client) == before + 1  # the attempt, and nothing else
    assert_problem(post(client, "u01_enus", dry_run=True), 409)  # a preview is refused too, unrecorded
    assert head(client) == before + 1
    ended = client.post(f"/v1/trials/{trial['id']}/end", **admin).json()
    assert (ended["metrics"]["refused"], ended["metrics"]["adds"], ended["metrics"]["ignored"]) == (1, 0, 0)
    # in a speech-and-pointing trial the same command acts
    spoken = start(client, admin, sid, condition="mrpos")
    assert post(client, "u01_enus").json()["outcome"] == "created"
    client.post(f"/v1/trials/{spoken['id']}/end", **admin)
