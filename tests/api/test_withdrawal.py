"""A participant who withdraws is forgotten: their words and answer sheets are sealed with a key of
their own from the start, and destroying it leaves nothing readable — in the database file, its
WAL, or a copy — while the log stays append-only (every earlier event as it was)."""

import json
import uuid
from pathlib import Path

from fastapi.testclient import TestClient

from mrpos.backend.api import create_app
from mrpos.backend.settings import Settings
from mrpos.backend.store.copy import copy_database
from mrpos.backend.store.engine import make_engine
from tests.api.helpers import assert_problem, at, enrol, head
from tests.support import speechgen
from tests.support.server import bearer

SUS = [4, 2, 3, 1, 5, 3, 4, 2, 2, 2]  # 70


def files_hold(db: Path, needle: str) -> list[str]:
    """Which of the database's files hold ``needle`` (as UTF-8) anywhere in their bytes."""
    found = []
    for f in (db, Path(f"{db}-wal"), Path(f"{db}-shm")):
        if f.exists() and needle.encode() in f.read_bytes():
            found.append(f.name)
    return found


def events_table(db: Path, until: int) -> list[tuple]:
    with make_engine(db).connect() as conn:
        return [tuple(r) for r in conn.exec_driver_sql(f"SELECT * FROM events WHERE seq <= {until} ORDER BY seq")]


def test_a_withdrawn_participant_is_forgotten_everywhere_and_the_log_holds(db_path, tokens, room_labels_json, tmp_path):
    app = create_app(Settings(db=db_path, sse_poll_s=0.05))
    admin = {"headers": bearer(tokens.admin)}
    with TestClient(app, headers=bearer(tokens.headset)) as c:
        labels = {x["name"]: c.post("/v1/labels", json=x).json() for x in room_labels_json}
        target = {"position": at(1.0, 0.5), "yaw_deg": 0.0, "label_id": labels["chair"]["id"]}
        study = c.post(
            "/v1/studies",
            json={"name": "w", "conditions": ["mrpos", "manual"], "stages": [{"name": "S1", "targets": [target]}]},
            **admin,
        ).json()
        sid = study["id"]
        for code in ("P01", "P02"):
            enrol(c, sid, code, admin)
        body = {"participant": "P01", "condition": "mrpos", "stage": "S1", "token_name": "hololens-1"}
        trial = c.post(f"/v1/studies/{sid}/trials", json=body, **admin).json()
        wav = speechgen.spoken("make one here facing the chair, please", "en-gb", 150)
        request = {"mode": "add", "pointer": [{"t": 0.1 * k, "x": 1.0, "y": 0.0, "z": 0.5} for k in range(20)]}
        said = c.post(
            "/v1/interactions",
            files={"audio": ("c.wav", wav, "audio/wav")},
            data={"request": json.dumps(request)},
            headers={"Idempotency-Key": str(uuid.uuid4())},
        ).json()
        heard = said["transcript"]
        assert said["outcome"] == "created" and len(heard) > 10, said
        c.post(f"/v1/trials/{trial['id']}/end", **admin)
        sheet = {"participant": "P01", "condition": "mrpos", "instrument": "sus", "answers": SUS}
        assert c.post(f"/v1/studies/{sid}/questionnaires", json=sheet, **admin).status_code == 201
        other = {"participant": "P02", "condition": "mrpos", "instrument": "sus", "answers": [5, 1] * 5}
        c.post(f"/v1/studies/{sid}/questionnaires", json=other, **admin)

        # readable while they take part: the trial's words and their sheet
        assert c.get(f"/v1/trials/{trial['id']}", **admin).json()["commands"][0]["transcript"] == heard
        assert {s["participant"] for s in c.get(f"/v1/studies/{sid}", **admin).json()["sheets"]} == {"P01", "P02"}
        # the log never held the words open; only the stored answer of the request quotes them
        log_text = json.dumps(c.get("/v1/events", params={"after": 0}, **admin).json())
        assert heard not in log_text and "aes256gcm:" in log_text
        assert files_hold(db_path, heard), "the stored answer quotes the transcript before the withdrawal"
        before = head(c)
        log_before = events_table(db_path, before)

        gone = c.post(f"/v1/studies/{sid}/participants/P01/forget", **admin)
        assert gone.status_code == 200, gone.text
        assert gone.json() == {"participant": "P01", "key_destroyed": True, "answers_dropped": 1}

        command = c.get(f"/v1/trials/{trial['id']}", **admin).json()["commands"][0]
        assert command["transcript"] == "" and "forgotten" in command["reason"] and command["outcome"] == "created"
        study = c.get(f"/v1/studies/{sid}", **admin).json()
        assert study["withdrawn"] == ["P01"] and [s["participant"] for s in study["sheets"]] == ["P02"]
        assert c.get(f"/v1/trials/{trial['id']}", **admin).json()["metrics"]["adds"] == 1  # counts stay
        # nothing more is recorded for them, and a second withdrawal is refused
        again = {**body, "stage": "S1"}
        assert_problem(c.post(f"/v1/studies/{sid}/trials", json=again, **admin), 409)
        assert_problem(c.post(f"/v1/studies/{sid}/questionnaires", json=sheet, **admin), 409)
        assert_problem(c.post(f"/v1/studies/{sid}/participants/P01/forget", **admin), 409)
        assert_problem(c.post(f"/v1/studies/{sid}/participants/P09/forget", **admin), 404)
        assert_problem(c.post(f"/v1/studies/{sid}/participants/P02/forget"), 403)  # a headset
        # the next participant registered takes the withdrawn one's allocation slot: balance is kept
        people = {p["code"]: p for p in c.get(f"/v1/studies/{sid}", **admin).json()["participants"]}
        p03 = c.post(f"/v1/studies/{sid}/participants", json={"code": "P03"}, **admin).json()
        assert (p03["slot"], p03["order"]) == (people["P01"]["slot"], people["P01"]["order"])
    # append-only: every event before the withdrawal is byte for byte as it was
    assert events_table(db_path, before) == log_before
    assert files_hold(db_path, heard) == []
    copy = tmp_path / "copy.db"
    copy_database(db_path, copy)
    assert files_hold(copy, heard) == []
