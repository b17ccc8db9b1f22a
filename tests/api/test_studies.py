"""Studies through the real API: a study defined, participants in counterbalanced order, a trial on
a headset's token whose counts and errors are known by construction, answer sheets scored, and
every refusal a problem that records nothing."""

import csv
import math
import subprocess
import sys

import pytest

from tests.api.helpers import TISSUE_BOX, assert_problem, at, enrol, head
from tests.support.server import bearer


def yaw_quat(deg: float) -> dict:
    h = math.radians(deg) / 2
    return {"x": 0.0, "y": math.sin(h), "z": 0.0, "w": math.cos(h)}


@pytest.fixture
def admin(client, tokens):
    return {"headers": bearer(tokens.admin)}


def make_study(client, admin, label_id=None):
    body = {
        "name": "pilot",
        "conditions": ["mrpos", "manual"],
        "stages": [
            {"name": "Stage 1", "targets": [{"position": at(-0.6, 3.54), "yaw_deg": 210.0, "label_id": label_id}]},
            {
                "name": "Stage 2",
                "targets": [
                    {"position": at(1.5, 2.0), "yaw_deg": 0.0},
                    {"position": at(1.2, 0.2), "yaw_deg": 90.0},
                    {"position": at(0.5, -1.5), "yaw_deg": -90.0},
                ],
            },
        ],
    }
    r = client.post("/v1/studies", json=body, **admin)
    assert r.status_code == 201, r.text
    return r.json()


def test_participants_get_the_counterbalanced_order_and_a_code_once(client, admin):
    from mrpos.backend.domain.study import allocation

    study = make_study(client, admin)
    assert isinstance(study["allocation_seed"], int)  # drawn, and recorded with the study
    orders = [
        client.post(f"/v1/studies/{study['id']}/participants", json={"code": f"P{k}"}, **admin).json() for k in range(3)
    ]
    seed, conditions = study["allocation_seed"], study["conditions"]
    assert [o["order"] for o in orders] == [list(allocation(conditions, seed, k)) for k in range(3)]
    assert [o["slot"] for o in orders] == [0, 1, 2]
    assert sorted(map(tuple, (o["order"] for o in orders[:2]))) == [("manual", "mrpos"), ("mrpos", "manual")]
    # the experimenter may choose another order (a participant returning another day)
    chosen = client.post(
        f"/v1/studies/{study['id']}/participants", json={"code": "P9", "order": ["manual", "mrpos"]}, **admin
    )
    assert chosen.status_code == 201 and chosen.json()["order"] == ["manual", "mrpos"]
    before = head(client)
    assert_problem(client.post(f"/v1/studies/{study['id']}/participants", json={"code": "P1"}, **admin), 409)
    assert_problem(client.post(f"/v1/studies/{study['id']}/participants", json={"code": "Ada Lovelace"}, **admin), 422)
    assert head(client) == before
    got = client.get(f"/v1/studies/{study['id']}").json()
    assert [p["code"] for p in got["participants"]] == ["P0", "P1", "P2", "P9"]


def test_a_manual_trial_counts_its_placements_and_scores_them_against_the_stage(client, admin, tokens):
    label = client.post("/v1/labels", json=TISSUE_BOX).json()
    study = make_study(client, admin, label["id"])
    sid = study["id"]
    enrol(client, sid, "P01", admin)
    r = client.post(
        f"/v1/studies/{sid}/trials",
        json={"participant": "P01", "condition": "manual", "stage": "Stage 2", "token_name": "hololens-1"},
        **admin,
    )
    assert r.status_code == 201, r.text
    trial = r.json()
    assert trial["running"] and trial["metrics"]["missing"] == 3
    # a second trial on the same token while this one runs
    again = client.post(
        f"/v1/studies/{sid}/trials",
        json={"participant": "P01", "condition": "mrpos", "stage": "Stage 1", "token_name": "hololens-1"},
        **admin,
    )
    assert_problem(again, 409)
    # the participant (headset token) places three beacons by hand, turns one, undoes a stray one
    client.post("/v1/beacons", json={"position": at(1.5, 2.1), "rotation": yaw_quat(4.0)})
    b2 = client.post("/v1/beacons", json={"position": at(1.2, 0.2), "rotation": yaw_quat(170.0)}).json()
    client.patch(f"/v1/beacons/{b2['id']}", json={"rotation": yaw_quat(92.0)})
    client.post("/v1/beacons", json={"position": at(3.0, 3.0), "rotation": yaw_quat(0.0)})
    assert client.post("/v1/undo").status_code == 200
    client.post("/v1/beacons", json={"position": at(0.5, -1.45), "rotation": yaw_quat(-90.0)})
    # someone else's beacon meanwhile is not the trial's
    client.post(
        "/v1/beacons",
        json={"position": at(1.2, 0.25), "rotation": yaw_quat(90.0)},
        headers=bearer(tokens.other_headset),
    )
    running = client.get(f"/v1/trials/{trial['id']}").json()["metrics"]
    assert running["adds"] == 4 and running["edits"] == 1 and running["undos"] == 1
    ended = client.post(f"/v1/trials/{trial['id']}/end", **admin)
    assert ended.status_code == 200
    m = ended.json()["metrics"]
    assert (m["adds"], m["edits"], m["undos"], m["deletes"], m["ignored"], m["missing"], m["extra"]) == (
        4,
        1,
        1,
        0,
        0,
        0,
        0,
    )
    errors = [(t["location_error_m"], t["rotation_error_deg"]) for t in m["targets"]]
    assert errors == [
        pytest.approx((0.1, 4.0)),
        pytest.approx((0.0, 2.0), abs=1e-9),
        pytest.approx((0.05, 0.0), abs=1e-9),
    ]
    assert ended.json()["metrics"]["duration_s"] > 0
    # after its end nothing more counts
    client.post("/v1/beacons", json={"position": at(0, 0), "rotation": yaw_quat(0.0)})
    assert client.get(f"/v1/trials/{trial['id']}").json()["metrics"] == m
    assert_problem(client.post(f"/v1/trials/{trial['id']}/end", **admin), 409)
    # undo walks past the trial's record to the participant's own last change
    assert client.post("/v1/undo").status_code == 200


def test_metrics_are_the_same_after_the_projections_are_rebuilt(client, admin, db_path):
    study = make_study(client, admin)
    enrol(client, study["id"], "P01", admin)
    t = client.post(
        f"/v1/studies/{study['id']}/trials",
        json={"participant": "P01", "condition": "manual", "stage": "Stage 1", "token_name": "hololens-1"},
        **admin,
    ).json()
    client.post("/v1/beacons", json={"position": at(-0.5, 3.5), "rotation": yaw_quat(200.0)})
    before = client.post(f"/v1/trials/{t['id']}/end", **admin).json()
    done = subprocess.run(
        [sys.executable, "-m", "mrpos.backend.cli", "--db", str(db_path), "db", "rebuild-projections"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    after = client.get(f"/v1/trials/{t['id']}").json()
    assert after == before
    assert after["metrics"]["targets"][0]["rotation_error_deg"] == pytest.approx(10.0)


def test_answer_sheets_are_scored_and_a_headset_enters_only_its_own_participant(client, admin, tokens):
    study = make_study(client, admin)
    sid = study["id"]
    for code in ("P01", "P02"):
        enrol(client, sid, code, admin)
    t = client.post(
        f"/v1/studies/{sid}/trials",
        json={"participant": "P01", "condition": "mrpos", "stage": "Stage 1", "token_name": "hololens-1"},
        **admin,
    ).json()
    client.post(f"/v1/trials/{t['id']}/end", **admin)
    sus = client.post(
        f"/v1/studies/{sid}/questionnaires",
        json={
            "participant": "P01",
            "condition": "mrpos",
            "instrument": "sus",
            "answers": [4, 2, 3, 1, 5, 3, 4, 2, 2, 2],
        },
    )
    assert sus.status_code == 201 and sus.json()["score"] == 70.0
    tlx = client.post(
        f"/v1/studies/{sid}/questionnaires",
        json={
            "participant": "P02",
            "condition": "manual",
            "instrument": "nasa-tlx",
            "answers": [50, 20, 40, 60, 30, 10],
        },
        **admin,
    )
    assert tlx.status_code == 201 and tlx.json()["score"] == 35.0
    before = head(client)
    # the headset ran P01, not P02
    forbidden = client.post(
        f"/v1/studies/{sid}/questionnaires",
        json={"participant": "P02", "condition": "mrpos", "instrument": "sus", "answers": [3] * 10},
    )
    assert_problem(forbidden, 403)
    for bad in ([3] * 9, [3] * 9 + [6], [3] * 9 + [0]):
        assert_problem(
            client.post(
                f"/v1/studies/{sid}/questionnaires",
                json={"participant": "P01", "condition": "mrpos", "instrument": "sus", "answers": bad},
            ),
            422,
        )
    assert_problem(
        client.post(
            f"/v1/studies/{sid}/questionnaires",
            json={
                "participant": "P01",
                "condition": "mrpos",
                "instrument": "nasa-tlx",
                "answers": [50, 20, 40, 60, 30, 12],
            },
        ),
        422,
    )
    assert head(client) == before
    sheets = client.get(f"/v1/studies/{sid}").json()["sheets"]
    assert [(s["participant"], s["instrument"], s["score"]) for s in sheets] == [
        ("P01", "sus", 70.0),
        ("P02", "nasa-tlx", 35.0),
    ]


def test_bad_studies_and_trials_are_refused_and_record_nothing(client, admin, tokens):
    before = head(client)
    # only admins run studies
    assert_problem(
        client.post(
            "/v1/studies",
            json={
                "name": "x",
                "conditions": ["mrpos"],
                "stages": [{"name": "s", "targets": [{"position": at(0, 0), "yaw_deg": 0}]}],
            },
        ),
        403,
    )
    bad_bodies = [
        {
            "name": "x",
            "conditions": ["mrpos", "mrpos"],
            "stages": [{"name": "s", "targets": [{"position": at(0, 0), "yaw_deg": 0}]}],
        },
        {
            "name": "x",
            "conditions": ["gesture"],
            "stages": [{"name": "s", "targets": [{"position": at(0, 0), "yaw_deg": 0}]}],
        },
        {"name": "x", "conditions": ["mrpos"], "stages": []},
        {"name": "x", "conditions": ["mrpos"], "stages": [{"name": "s", "targets": []}]},
        {
            "name": "x",
            "conditions": ["mrpos"],
            "stages": [{"name": "s", "targets": [{"position": at(0, 0), "yaw_deg": 0}]}] * 2,
        },
    ]
    for body in bad_bodies:
        assert_problem(client.post("/v1/studies", json=body, **admin), 422)
    missing_label = {
        "name": "x",
        "conditions": ["mrpos"],
        "stages": [
            {
                "name": "s",
                "targets": [{"position": at(0, 0), "yaw_deg": 0, "label_id": "00000000-0000-4000-8000-000000000000"}],
            }
        ],
    }
    assert_problem(client.post("/v1/studies", json=missing_label, **admin), 404)
    assert head(client) == before
    study = make_study(client, admin)
    enrol(client, study["id"], "P01", admin)
    before = head(client)
    trials = f"/v1/studies/{study['id']}/trials"
    base = {"participant": "P01", "condition": "mrpos", "stage": "Stage 1", "token_name": "hololens-1"}
    assert_problem(client.post(trials, json={**base, "participant": "P02"}, **admin), 404)
    assert_problem(client.post(trials, json={**base, "stage": "Stage 9"}, **admin), 422)
    assert_problem(client.post(trials, json={**base, "token_name": "nobody"}, **admin), 422)
    assert_problem(client.post(trials, json={**base, "token_name": "wall-display"}, **admin), 422)  # a viewer
    assert_problem(client.post("/v1/studies/00000000-0000-4000-8000-000000000000/trials", json=base, **admin), 404)
    assert head(client) == before


def test_a_spoken_trial_records_every_command_and_counts_each_once(client, admin, room):
    """Real speech (shared WAVs, faster-whisper and llama.cpp): one Add that makes a beacon, one
    sentence of talk in Add mode that is ignored but recorded, then the trial's metrics."""
    from mrpos.backend.inference.audio import decode_wav
    from tests.api.test_interactions import post
    from tests.support.corpus import utterance

    truth = utterance("u01_enus").truth[0]
    target = {"position": at(truth["x"], truth["z"]), "yaw_deg": truth["yaw_deg"], "label_id": room["tissue box"]["id"]}
    study = client.post(
        "/v1/studies",
        json={
            "name": "spoken",
            "conditions": ["mrpos", "manual"],
            "stages": [{"name": "Stage 1", "targets": [target]}],
        },
        **admin,
    ).json()
    enrol(client, study["id"], "P01", admin)
    body = {"participant": "P01", "condition": "mrpos", "stage": "Stage 1", "token_name": "hololens-1"}
    trial = client.post(f"/v1/studies/{study['id']}/trials", json=body, **admin).json()
    made = post(client, "u01_enus").json()
    assert made["outcome"] == "created"
    talk = post(client, "u18_enus", mode="add", pointer=utterance("u01_enus").pointer).json()
    assert talk["outcome"] == "ignored" and talk["beacons"] == []
    ended = client.post(f"/v1/trials/{trial['id']}/end", **admin).json()
    m = ended["metrics"]
    # the paper's count (the study declared no other): the Add performed; the ignored one apart
    assert (m["adds"], m["edits"], m["ignored"], m["missing"], m["extra"]) == (1, 0, 1, 0, 0)
    assert m["targets"][0]["beacon_id"] == made["beacons"][0]["id"]
    assert m["targets"][0]["location_error_m"] < 0.05 and m["targets"][0]["rotation_error_deg"] < 2.0
    heard = [(c["mode"], c["outcome"]) for c in ended["commands"]]
    assert heard == [("add", "created"), ("add", "ignored")]
    # each command's time as the paper's Table V breaks it down, and their sum: the paper's measure
    timing = [c["timing"] for c in ended["commands"]]
    assert ended["commands"][0]["labels"] == ["tissue box"] and ended["commands"][1]["labels"] == []
    for t, uid in zip(timing, ["u01_enus", "u18_enus"], strict=True):
        assert t["voice_s"] == pytest.approx(decode_wav(utterance(uid).wav.read_bytes(), 30).seconds, abs=0.01)
        assert 0 < t["voice_heard_s"] <= t["voice_s"] and t["stt_s"] > 0 and t["total_s"] >= t["stt_s"]
    parts = ("voice_s", "stt_s", "extract_s", "clustering_s")
    assert m["generation_s"] == pytest.approx(sum(t[k] for t in timing for k in parts))
    assert ended["commands"][1]["transcript"] == talk["transcript"] and ended["commands"][1]["reason"] == talk["reason"]
    # outside a trial an ignored command still records nothing
    before = head(client)
    post(client, "u18_enus", mode="add", pointer=utterance("u01_enus").pointer)
    assert head(client) == before


def mrpos(db_path, *args):
    done = subprocess.run(
        [sys.executable, "-m", "mrpos.backend.cli", "--db", str(db_path), *args],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_the_paper_study_from_the_command_line_to_its_report(client, admin, room, db_path, tmp_path):
    out = mrpos(db_path, "study", "paper")
    study_id = out.split()[1].rstrip(":")
    study = client.get(f"/v1/studies/{study_id}").json()
    assert [len(s["targets"]) for s in study["stages"]] == [1, 3]
    stage1 = study["stages"][0]["targets"][0]
    assert stage1["yaw_deg"] == 210.0 and stage1["label_id"] == room["tissue box"]["id"]
    for code in ("P01", "P02"):
        enrol(client, study_id, code, admin)
    # each participant does Stage 1 in both conditions, placing the beacon by hand 0.1 m and 0.2 m off
    for k, code in enumerate(("P01", "P02")):
        for condition, off in (("manual", 0.1 + 0.1 * k), ("mrpos", 0.05)):
            body = {"participant": code, "condition": condition, "stage": "Stage 1", "token_name": "hololens-1"}
            t = client.post(f"/v1/studies/{study_id}/trials", json=body, **admin).json()
            p = stage1["position"]
            client.post("/v1/beacons", json={"position": at(p["x"] + off, p["z"]), "rotation": yaw_quat(210.0)})
            client.post(f"/v1/trials/{t['id']}/end", **admin)
            answers = [5, 1] * 5 if condition == "mrpos" else [3] * 10
            r = client.post(
                f"/v1/studies/{study_id}/questionnaires",
                json={"participant": code, "condition": condition, "instrument": "sus", "answers": answers},
            )
            assert r.status_code == 201, r.text
    report = tmp_path / "report"
    said = mrpos(db_path, "study", "report", study_id, "--out", str(report))
    assert "4 trials, 4 answer sheets" in said
    with (report / "trials.csv").open() as f:
        rows = list(csv.DictReader(f))
    orders = {p["code"]: p["order"] for p in client.get(f"/v1/studies/{study_id}").json()["participants"]}
    assert [(r["participant"], r["condition"], r["order"]) for r in rows] == [
        (p, c, str(orders[p].index(c) + 1)) for p in ("P01", "P02") for c in ("manual", "mrpos")
    ]
    assert [float(r["location_error_mean_m"]) for r in rows] == pytest.approx([0.1, 0.05, 0.2, 0.05])
    assert all(float(r["rotation_error_mean_deg"]) == pytest.approx(0.0, abs=1e-6) for r in rows)
    with (report / "summary.csv").open() as f:
        summary = {(r["stage"], r["condition"], r["metric"]): r for r in csv.DictReader(f)}
    assert float(summary["", "mrpos", "sus"]["mean"]) == 100.0 and float(summary["", "manual", "sus"]["mean"]) == 50.0
    assert "17.21" in (report / "report.html").read_text()


def test_the_stage_button_reads_its_trial_and_ends_it_only_when_allowed(client, admin, room):
    assert client.get("/v1/trials/current").json() is None
    preset = client.get("/v1/studies/presets/paper").json()
    assert [s["name"] for s in preset["stages"]] == ["Stage 1", "Stage 2"]
    assert preset["stages"][1]["targets"][2]["label_id"] == room["television"]["id"]
    study = client.post("/v1/studies", json=preset, **admin).json()
    enrol(client, study["id"], "P01", admin)
    body = {"participant": "P01", "condition": "manual", "stage": "Stage 1", "token_name": "hololens-1"}
    locked = client.post(f"/v1/studies/{study['id']}/trials", json=body, **admin).json()
    shown = client.get("/v1/trials/current").json()
    assert (shown["id"], shown["condition"], shown["stage"], shown["participant_ends"]) == (
        locked["id"],
        "manual",
        "Stage 1",
        False,
    )
    before = head(client)
    assert_problem(client.post(f"/v1/trials/{locked['id']}/end"), 403)  # the headset, not allowed
    assert head(client) == before
    client.post(f"/v1/trials/{locked['id']}/end", **admin)
    free = client.post(f"/v1/studies/{study['id']}/trials", json={**body, "participant_ends": True}, **admin).json()
    assert client.post(f"/v1/trials/{free['id']}/end").status_code == 200  # the participant says they are done
    assert client.get("/v1/trials/current").json() is None


def test_me_names_the_token_and_its_role(client, admin):
    assert client.get("/v1/me").json() == {"name": "hololens-1", "role": "headset", "robot_id": None}
    assert client.get("/v1/me", **admin).json()["role"] == "admin"
    assert_problem(client.get("/v1/me", headers={"Authorization": "Bearer nope"}), 401)


def test_the_report_downloads_as_a_zip_for_admins_only(client, admin, room):
    import io
    import zipfile

    study = client.post("/v1/studies", json=client.get("/v1/studies/presets/paper").json(), **admin).json()
    enrol(client, study["id"], "P01", admin)
    body = {"participant": "P01", "condition": "mrpos", "stage": "Stage 1", "token_name": "hololens-1"}
    t = client.post(f"/v1/studies/{study['id']}/trials", json=body, **admin).json()
    client.post("/v1/beacons", json={"position": at(-0.6, 3.5), "rotation": yaw_quat(210.0)})
    client.post(f"/v1/trials/{t['id']}/end", **admin)
    assert_problem(client.get(f"/v1/studies/{study['id']}/report"), 403)  # a headset
    r = client.get(f"/v1/studies/{study['id']}/report", **admin)
    assert r.status_code == 200 and r.headers["content-type"] == "application/zip"
    assert 'filename="MRPoS-paper-two-stages-report.zip"' in r.headers["content-disposition"]
    z = zipfile.ZipFile(io.BytesIO(r.content))
    assert {"report.html", "trials.csv", "tests.csv", "generation_s.svg"} <= set(z.namelist())
    rows = list(csv.DictReader(io.TextIOWrapper(z.open("trials.csv"))))
    assert [(r["participant"], r["condition"], r["stage"]) for r in rows] == [("P01", "mrpos", "Stage 1")]
    [allocated] = list(csv.DictReader(io.TextIOWrapper(z.open("allocation.csv"))))
    p01 = client.get(f"/v1/studies/{study['id']}").json()["participants"][0]
    assert allocated == {
        "seed": str(study["allocation_seed"]),
        "participant": "P01",
        "slot": "0",
        "order": " > ".join(p01["order"]),
        "withdrawn": "False",
    }
    assert_problem(client.get("/v1/studies/00000000-0000-4000-8000-000000000000/report", **admin), 404)


def test_a_sheet_entered_again_replaces_the_earlier_one_in_the_report_and_the_log_keeps_both(client, admin):
    import io
    import zipfile

    study = make_study(client, admin)
    sid = study["id"]
    enrol(client, sid, "P01", admin)
    before = head(client)
    for answers in ([4, 2, 3, 1, 5, 3, 4, 2, 2, 2], [5, 1, 5, 1, 5, 1, 5, 1, 5, 1]):  # 70, then 100
        sheet = {"participant": "P01", "condition": "mrpos", "instrument": "sus", "answers": answers}
        assert client.post(f"/v1/studies/{sid}/questionnaires", json=sheet, **admin).status_code == 201
    kinds = [e["type"] for e in client.get("/v1/events", params={"after": before}, **admin).json()["events"]]
    assert kinds == ["QuestionnaireAnswered", "QuestionnaireAnswered"]
    z = zipfile.ZipFile(io.BytesIO(client.get(f"/v1/studies/{sid}/report", **admin).content))
    rows = list(csv.DictReader(io.TextIOWrapper(z.open("questionnaires.csv"))))
    assert [(r["participant"], r["instrument"], r["score"]) for r in rows] == [("P01", "sus", "100")]
    items = list(csv.DictReader(io.TextIOWrapper(z.open("questionnaire_items.csv"))))
    assert [r["answer"] for r in items] == ["5", "1"] * 5


def test_the_counting_rule_is_declared_at_creation_and_cannot_be_changed(client, admin):
    body = {"name": "every attempt", "conditions": ["mrpos", "manual"], "count_ignored": True}
    body["stages"] = [{"name": "S1", "targets": [{"position": at(0.0, 1.0), "yaw_deg": 0.0}]}]
    study = client.post("/v1/studies", json=body, **admin).json()
    assert study["count_ignored"] is True
    assert client.get(f"/v1/studies/{study['id']}", **admin).json()["count_ignored"] is True
    assert make_study(client, admin)["count_ignored"] is False  # the paper's count by default
    before = head(client)
    assert_problem(client.patch(f"/v1/studies/{study['id']}", json={"count_ignored": False}, **admin), 405)
    assert_problem(client.post("/v1/studies", json={**body, "count_ignored": "yes"}, **admin), 422)
    assert head(client) == before


@pytest.mark.parametrize(
    "instrument, answers, pairs, named",
    [
        ("sus", [4, 2, None, 1, 5, 3, 4, 2, 2, 2], None, "item 3"),
        ("nasa-tlx", [50, None, 50, 50, 50, 50], None, "physical"),
        ("nasa-tlx", [50] * 6, ["mental"] * 3 + [None] + ["mental"] * 11, "pairwise choice 4"),
    ],
)
def test_a_sheet_with_an_unanswered_item_is_refused_naming_it(client, admin, instrument, answers, pairs, named):
    study = make_study(client, admin)
    enrol(client, study["id"], "P01", admin)
    before = head(client)
    sheet = {"participant": "P01", "condition": "mrpos", "instrument": instrument, "answers": answers}
    if pairs is not None:
        sheet["pairs"] = pairs
    r = client.post(f"/v1/studies/{study['id']}/questionnaires", json=sheet, **admin)
    assert f"{named} is unanswered" in assert_problem(r, 422)["detail"]
    assert head(client) == before


def test_a_placement_by_hand_records_its_gesture_time_for_the_trial(client, admin, room):
    study = make_study(client, admin)
    enrol(client, study["id"], "P01", admin)
    body = {"participant": "P01", "condition": "manual", "stage": "Stage 1", "token_name": "hololens-1"}
    trial = client.post(f"/v1/studies/{study['id']}/trials", json=body, **admin).json()
    made = client.post("/v1/beacons", json={"position": at(-0.6, 3.5), "rotation": yaw_quat(200.0), "placed_in_s": 1.8})
    assert made.status_code == 201, made.text
    moved = client.patch(
        f"/v1/beacons/{made.json()['id']}",
        json={"position": at(-0.6, 3.54), "rotation": yaw_quat(210.0), "placed_in_s": 0.9},
    )
    assert moved.status_code == 200, moved.text
    before = head(client)
    for bad in (-1.0, 1e9, "fast"):
        assert_problem(
            client.post("/v1/beacons", json={"position": at(0, 0), "rotation": yaw_quat(0), "placed_in_s": bad}), 422
        )
    assert head(client) == before
    m = client.post(f"/v1/trials/{trial['id']}/end", **admin).json()["metrics"]
    assert (m["adds"], m["edits"]) == (1, 1) and m["generation_s"] == pytest.approx(2.7)
    events = client.get("/v1/events", params={"after": 0}, **admin).json()["events"]
    assert [e["payload"].get("placed_in_s") for e in events if e["type"].startswith("Beacon")] == [1.8, 0.9]
