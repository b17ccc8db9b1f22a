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


def test_the_participant_s_device_shows_each_step_the_experimenter_sends_and_answers_on_its_own_token(
    client, admin, room
):
    study = make_study(client, admin)
    sid = study["id"]
    enrol(client, sid, "P01", admin)
    enrol(client, sid, "P02", admin)
    assert client.get("/v1/prompts/current").json() is None  # nothing sent to this headset yet
    prompts = f"/v1/studies/{sid}/prompts"

    def send(**body) -> dict:
        r = client.post(prompts, json={"token_name": "hololens-1", "participant": "P01", **body}, **admin)
        assert r.status_code == 201, r.text
        return r.json()

    sent = send(step="instructions", condition="mrpos", stage="Stage 1")
    shown = client.get("/v1/prompts/current").json()
    assert shown["prompt"] == sent and shown["instruction"].startswith("Speech and pointing")
    assert shown["conditions"] == ["mrpos", "manual"] and shown["calibration"] == []
    sent = send(step="calibration")  # replaces the instructions on this device
    shown = client.get("/v1/prompts/current").json()
    places = [label["name"] for label in client.get("/v1/labels").json()]
    assert shown["calibration"] == [f"Make an object here facing {p}" for p in places] and len(places) >= 4
    assert_problem(client.post(f"/v1/prompts/{sent['seq'] - 1}/done"), 409)  # the replaced step
    done = client.post(f"/v1/prompts/{sent['seq']}/done")
    assert done.status_code == 200 and done.json()["done"] is True
    assert client.get("/v1/prompts/current").json() is None
    assert_problem(client.post(f"/v1/prompts/{sent['seq']}/done"), 409)  # finished already
    assert client.get(f"/v1/studies/{sid}", **admin).json()["version"] > 0

    # the sheets answered once per participant, on the participant's own device (no trial ran on it)
    send(step="demographics")
    sheets = f"/v1/studies/{sid}/questionnaires"
    before = counts(client)
    for bad in ([12, 1, 2], [30, 0, 2], [30, 1], [30, 1, None]):
        assert_problem(
            client.post(sheets, json={"participant": "P01", "instrument": "demographics", "answers": bad}), 422
        )
    refused = client.post(
        sheets, json={"participant": "P01", "instrument": "demographics", "condition": "mrpos", "answers": [30, 1, 2]}
    )
    assert_problem(refused, 422)
    assert_problem(
        client.post(sheets, json={"participant": "P02", "instrument": "demographics", "answers": [30, 1, 2]}), 403
    )
    assert counts(client) == before
    r = client.post(sheets, json={"participant": "P01", "instrument": "demographics", "answers": [34, 1, 2]})
    assert r.status_code == 201, r.text
    send(step="overall")
    why = "speaking was quicker than dragging each arrow"
    r = client.post(sheets, json={"participant": "P01", "instrument": "overall", "answers": [0], "text": why})
    assert r.status_code == 201 and r.json()["text"] == why, r.text
    assert_problem(client.post(sheets, json={"participant": "P01", "instrument": "overall", "answers": [2]}), 422)
    # the free answer is the participant's: sealed in the log, open to the experimenter
    logged = client.get("/v1/events", params={"type": "QuestionnaireAnswered"}, **admin).json()["events"][-1]
    assert why not in str(logged["payload"]) and logged["payload"]["sealed"]
    assert [s["text"] for s in client.get(f"/v1/studies/{sid}", **admin).json()["sheets"]] == ["", why]
    z = zipfile.ZipFile(io.BytesIO(client.get(f"/v1/studies/{sid}/report", **admin).content))
    [p01] = list(csv.DictReader(io.TextIOWrapper(z.open("participants.csv"))))
    assert p01 == {
        "participant": "P01",
        "age": "34",
        "ros_experience": "1",
        "xr_experience": "2",
        "preferred": "mrpos",
        "why": why,
    }


def test_steps_that_make_no_sense_are_refused_and_record_nothing(client, admin):
    sid = make_study(client, admin)["id"]
    enrol(client, sid, "P01", admin)
    before = counts(client)
    prompts = f"/v1/studies/{sid}/prompts"
    base = {"token_name": "hololens-1", "participant": "P01"}
    for body, status in [
        ({"step": "sus"}, 422),  # after which condition?
        ({"step": "demographics", "condition": "mrpos"}, 422),  # once per participant
        ({"step": "instructions", "condition": "mrpos", "stage": "Stage 9"}, 422),
        ({"step": "calibration", "token_name": "nobody"}, 422),
        ({"step": "calibration", "participant": "P07"}, 404),
        ({"step": "dance"}, 422),
    ]:
        assert_problem(client.post(prompts, json={**base, **body}, **admin), status)
    assert_problem(client.post(prompts, json={**base, "step": "calibration"}), 403)  # the experimenter's
    assert counts(client) == before


def test_a_study_that_names_its_nasa_tlx_takes_only_that_one(client, admin):
    body = {"name": "raw tlx", "conditions": ["manual"], "tlx": "raw"}
    body["stages"] = [{"name": "A", "targets": [{"position": at(0, 1), "yaw_deg": 0}]}]
    study = client.post("/v1/studies", json=body, **admin).json()
    assert study["tlx"] == "raw"
    enrol(client, study["id"], "P01", admin)
    sheet = {"participant": "P01", "condition": "manual", "instrument": "nasa-tlx", "answers": [50] * 6}
    weighted = {
        **sheet,
        "pairs": ["mental", "mental", "mental", "mental", "mental"]
        + ["physical"] * 4
        + ["temporal"] * 3
        + ["performance"] * 2
        + ["effort"],
    }
    sheets = f"/v1/studies/{study['id']}/questionnaires"
    assert "raw" in assert_problem(client.post(sheets, json=weighted, **admin), 422)["detail"]
    assert client.post(sheets, json=sheet, **admin).status_code == 201
