from tests.api.helpers import CHAIR, IDENTITY, TISSUE_BOX, assert_problem, at, counts
from tests.support.server import bearer


def undo(client, seq, **kw):
    return client.post(f"/v1/events/{seq}/undo", **kw)


def test_undo_of_each_kind_appends_its_compensation(client):
    chair = client.post("/v1/labels", json=CHAIR).json()  # 1
    client.patch(f"/v1/labels/{chair['id']}", json={"name": "stool"})  # 2
    r = undo(client, 2)
    assert r.status_code == 200
    assert r.json()["undone"] == [2] and r.json()["events"][0]["type"] == "LabelRenamed"  # 3
    assert client.get(f"/v1/labels/{chair['id']}").json()["name"] == "chair"

    client.patch(f"/v1/labels/{chair['id']}", json={"position": at(9, 9)})  # 4
    undo(client, 4)  # 5
    assert client.get(f"/v1/labels/{chair['id']}").json()["position"] == CHAIR["position"]

    b = client.post("/v1/beacons", json={"position": at(0, 0), "label_id": chair["id"]}).json()  # 6
    client.patch(f"/v1/beacons/{b['id']}", json={"position": at(1, 1)})  # 7
    undo(client, 7)  # 8
    assert client.get(f"/v1/beacons/{b['id']}").json()["rotation"] == b["rotation"]
    client.delete(f"/v1/beacons/{b['id']}")  # 9
    assert undo(client, 9).json()["events"][0]["type"] == "BeaconRestored"  # 10
    restored = client.get(f"/v1/beacons/{b['id']}").json()
    assert restored["position"] == b["position"] and restored["version"] == 5
    assert undo(client, 6).json()["events"][0]["type"] == "BeaconDeleted"  # undo of create = delete; 11
    assert client.get("/v1/beacons").json() == []


def test_undo_of_an_event_that_is_not_the_latest_on_its_stream_is_409_naming_the_later_ones(client):
    b = client.post("/v1/beacons", json={"position": at(0, 0), "rotation": IDENTITY}).json()  # 1
    client.patch(f"/v1/beacons/{b['id']}", json={"position": at(1, 1)})  # 2
    client.patch(f"/v1/beacons/{b['id']}", json={"position": at(2, 2)})  # 3
    before = counts(client)
    body = assert_problem(undo(client, 2), 409)
    assert body["later_events"] == [3] and "3 (BeaconMoved)" in body["detail"]
    assert counts(client) == before


def test_undo_of_undo_is_redo_and_an_event_is_undone_only_once(client):
    b = client.post("/v1/beacons", json={"position": at(0, 0), "rotation": IDENTITY}).json()  # 1
    client.patch(f"/v1/beacons/{b['id']}", json={"position": at(1, 1)})  # 2
    undo(client, 2)  # 3
    assert client.get(f"/v1/beacons/{b['id']}").json()["position"] == at(0, 0)
    body = assert_problem(undo(client, 2), 409)
    assert "already undone by event 3" in body["detail"]
    redo = undo(client, 3).json()  # 4
    assert redo["undone"] == [3] and redo["events"][0]["metadata"]["undoes"] == 3
    assert client.get(f"/v1/beacons/{b['id']}").json()["position"] == at(1, 1)


def test_history_is_never_rewritten(client):
    client.post("/v1/labels", json=CHAIR)
    b = client.post("/v1/beacons", json={"position": at(0, 0), "rotation": IDENTITY}).json()
    client.patch(f"/v1/beacons/{b['id']}", json={"position": at(1, 1)})
    log_before = client.get("/v1/events").json()["events"]
    client.post("/v1/undo")
    client.post("/v1/undo")
    log_after = client.get("/v1/events").json()["events"]
    assert log_after[: len(log_before)] == log_before and len(log_after) == len(log_before) + 2


def test_undo_own_latest_walks_back_through_the_callers_changes_only(client, tokens):
    other = bearer(tokens.other_headset)
    label = client.post("/v1/labels", json=TISSUE_BOX).json()  # 1 mine
    b = client.post("/v1/beacons", json={"position": at(0, 0), "label_id": label["id"]}).json()  # 2 mine
    client.post("/v1/labels", json=CHAIR, headers=other)  # 3 theirs
    client.patch(f"/v1/labels/{label['id']}", json={"name": "tissues", "position": at(-1, 3)})  # 4+5 mine, one request

    r = client.post("/v1/undo").json()
    assert sorted(r["undone"]) == [4, 5]  # the whole last request, rename and move together
    assert client.get(f"/v1/labels/{label['id']}").json()["name"] == "tissue box"
    assert client.post("/v1/undo").json()["undone"] == [2]  # my beacon, not their chair
    assert client.get("/v1/beacons").json() == []
    assert client.post("/v1/undo").json()["undone"] == [1]
    assert_problem(client.post("/v1/undo"), 404)
    assert [x["name"] for x in client.get("/v1/labels").json()] == ["chair"]
    assert b["id"]


def test_undo_own_latest_refuses_when_someone_changed_the_thing_since(client, tokens):
    b = client.post("/v1/beacons", json={"position": at(0, 0), "rotation": IDENTITY}).json()
    client.patch(f"/v1/beacons/{b['id']}", json={"position": at(5, 5)}, headers=bearer(tokens.other_headset))
    before = counts(client)
    body = assert_problem(client.post("/v1/undo"), 409)
    assert body["later_events"] == [2]
    assert counts(client) == before


def now_log(client) -> str:
    return client.get("/v1/events", params={"limit": 1}).json()["log"]


def test_time_travel_shows_the_state_after_any_event(client):
    chair = client.post("/v1/labels", json=CHAIR).json()  # 1
    b = client.post("/v1/beacons", json={"position": at(0, 0), "label_id": chair["id"]}).json()  # 2
    client.patch(f"/v1/beacons/{b['id']}", json={"position": at(1, 1)})  # 3
    client.delete(f"/v1/labels/{chair['id']}")  # 4

    s0 = client.get("/v1/state", params={"at": 0}).json()
    assert s0 == {"log": now_log(client), "seq": 0, "labels": [], "beacons": []}
    s2 = client.get("/v1/state", params={"at": 2}).json()
    assert [x["name"] for x in s2["labels"]] == ["chair"] and s2["beacons"][0]["position"] == at(0, 0)
    s3 = client.get("/v1/state", params={"at": 3}).json()
    assert s3["beacons"][0]["position"] == at(1, 1) and s3["beacons"][0]["version"] == 2
    now = client.get("/v1/state").json()
    assert now["seq"] == 4 and now["labels"] == [] and now["beacons"] == client.get("/v1/beacons").json()
    assert client.get("/v1/state", params={"at": 4}).json() == now
