import math

import pytest

from tests.api.helpers import IDENTITY, TISSUE_BOX, assert_problem, at, counts


def yaw_deg(q: dict) -> float:
    return math.degrees(math.atan2(2 * (q["x"] * q["z"] + q["w"] * q["y"]), 1 - 2 * (q["x"] ** 2 + q["y"] ** 2)))


def test_beacon_created_for_a_label_faces_it_across_the_floor(client):
    label = client.post("/v1/labels", json=TISSUE_BOX).json()
    r = client.post("/v1/beacons", json={"position": at(0.0, 0.0), "label_id": label["id"]})
    assert r.status_code == 201 and r.headers["ETag"] == '"1"'
    b = r.json()
    assert b["label_id"] == label["id"] and b["created_by"] == "hololens-1"
    assert yaw_deg(b["rotation"]) == pytest.approx(math.degrees(math.atan2(-1.2, 2.5)))
    assert b["rotation"]["x"] == 0 and b["rotation"]["z"] == 0


def test_given_rotation_is_normalised(client):
    b = client.post("/v1/beacons", json={"position": at(1, 1), "rotation": {"x": 0, "y": 3, "z": 0, "w": 4}}).json()
    assert b["rotation"] == {"x": 0.0, "y": 0.6, "z": 0.0, "w": 0.8}


def test_moving_a_beacon_keeps_it_facing_its_label_and_null_label_detaches_it(client):
    label = client.post("/v1/labels", json=TISSUE_BOX).json()
    b = client.post("/v1/beacons", json={"position": at(0, 0), "label_id": label["id"]}).json()
    moved = client.patch(f"/v1/beacons/{b['id']}", json={"position": at(-1.2, 0.0)}).json()
    assert yaw_deg(moved["rotation"]) == pytest.approx(0.0)  # the label is straight ahead (+z)
    assert moved["version"] == 2
    detached = client.patch(f"/v1/beacons/{b['id']}", json={"label_id": None}).json()
    assert detached["label_id"] is None and detached["rotation"] == moved["rotation"]
    turned = client.patch(f"/v1/beacons/{b['id']}", json={"rotation": {"x": 0, "y": 1, "z": 0, "w": 0}}).json()
    assert yaw_deg(turned["rotation"]) == pytest.approx(180.0)


def test_beacon_crud_and_unknown_references(client):
    before = counts(client)
    body = assert_problem(
        client.post("/v1/beacons", json={"position": at(0, 0), "label_id": "00000000-0000-4000-8000-000000000000"}),
        422,
    )
    assert "label_id" in body["detail"]
    assert_problem(client.post("/v1/beacons", json={"position": at(0, 0)}), 422)  # nothing to face
    assert counts(client) == before
    b = client.post("/v1/beacons", json={"position": at(0, 0), "rotation": IDENTITY}).json()
    assert [x["id"] for x in client.get("/v1/beacons").json()] == [b["id"]]
    assert_problem(client.get("/v1/beacons/00000000-0000-4000-8000-000000000000"), 404)
    assert client.delete(f"/v1/beacons/{b['id']}").json()["deleted"] is True
    assert client.get("/v1/beacons").json() == []
    assert_problem(client.patch(f"/v1/beacons/{b['id']}", json={"position": at(1, 1)}), 404)
