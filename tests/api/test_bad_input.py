"""Every kind of bad input gets a problem+json 4xx a person can read, and changes nothing."""

import pytest

from tests.api.helpers import IDENTITY, TISSUE_BOX, assert_problem, at, counts

JSON = {"content-type": "application/json"}
NO_SUCH = "00000000-0000-4000-8000-000000000000"


@pytest.fixture
def seeded(client):
    label = client.post("/v1/labels", json=TISSUE_BOX).json()
    beacon = client.post("/v1/beacons", json={"position": at(0, 0), "label_id": label["id"]}).json()
    return client, label, beacon


CASES = [
    # (name, method, path template, kwargs, status)
    ("malformed json", "post", "/v1/labels", {"content": b'{"name": "x", ', "headers": JSON}, 400),
    ("not an object", "post", "/v1/labels", {"content": b"[1, 2]", "headers": JSON}, 422),
    (
        "NaN position",
        "post",
        "/v1/labels",
        {"content": b'{"name":"x","position":{"x":NaN,"y":0,"z":0}}', "headers": JSON},
        422,
    ),
    (
        "Infinity position",
        "post",
        "/v1/labels",
        {"content": b'{"name":"x","position":{"x":Infinity,"y":0,"z":0}}', "headers": JSON},
        422,
    ),
    (
        "overflowing number",
        "post",
        "/v1/beacons",
        {"content": b'{"position":{"x":1e999,"y":0,"z":0},"rotation":{"x":0,"y":0,"z":0,"w":1}}', "headers": JSON},
        422,
    ),
    (
        "zero quaternion",
        "post",
        "/v1/beacons",
        {"json": {"position": at(0, 0), "rotation": {"x": 0, "y": 0, "z": 0, "w": 0}}},
        422,
    ),
    (
        "NaN quaternion",
        "post",
        "/v1/beacons",
        {"content": b'{"position":{"x":0,"y":0,"z":0},"rotation":{"x":NaN,"y":0,"z":0,"w":1}}', "headers": JSON},
        422,
    ),
    (
        "quaternion missing w",
        "post",
        "/v1/beacons",
        {"json": {"position": at(0, 0), "rotation": {"x": 0, "y": 0, "z": 0}}},
        422,
    ),
    ("empty name", "post", "/v1/labels", {"json": {"name": "   ", "position": at(0, 0)}}, 422),
    ("name too long", "post", "/v1/labels", {"json": {"name": "n" * 65, "position": at(0, 0)}}, 422),
    ("invisible char in name", "post", "/v1/labels", {"json": {"name": "do\u200bor2", "position": at(0, 0)}}, 422),
    ("look-alike letters", "post", "/v1/labels", {"json": {"name": "d\u043e\u043er2", "position": at(0, 0)}}, 422),
    ("rename to look-alike", "patch", "/v1/labels/{label}", {"json": {"name": "cha\u00adir"}}, 422),
    (
        "alias too long",
        "post",
        "/v1/labels",
        {"json": {"name": "ok", "aliases": ["a" * 65], "position": at(0, 0)}},
        422,
    ),
    ("unknown field", "post", "/v1/labels", {"json": {"name": "ok", "position": at(0, 0), "colour": "red"}}, 422),
    ("missing position", "post", "/v1/labels", {"json": {"name": "ok"}}, 422),
    (
        "string coordinate",
        "post",
        "/v1/labels",
        {"json": {"name": "ok", "position": {"x": "left", "y": 0, "z": 0}}},
        422,
    ),
    # ids in paths are UUIDs (an action like /v1/labels/extract is never read as one): others name nothing
    ("bad uuid in path", "patch", "/v1/beacons/not-a-guid", {"json": {"position": at(1, 1)}}, 404),
    ("unknown beacon", "patch", f"/v1/beacons/{NO_SUCH}", {"json": {"position": at(1, 1)}}, 404),
    ("unknown label to face", "patch", "/v1/beacons/{beacon}", {"json": {"label_id": NO_SUCH}}, 422),
    (
        "patch zero quaternion",
        "patch",
        "/v1/beacons/{beacon}",
        {"json": {"rotation": {"x": 0, "y": 0, "z": 0, "w": 0}}},
        422,
    ),
    ("delete unknown label", "delete", f"/v1/labels/{NO_SUCH}", {}, 404),
    (
        "bad If-Match",
        "patch",
        "/v1/labels/{label}",
        {"json": {"name": "new"}, "headers": {"If-Match": "yesterday"}},
        422,
    ),
    ("stale If-Match", "patch", "/v1/labels/{label}", {"json": {"name": "new"}, "headers": {"If-Match": '"7"'}}, 412),
    (
        "body over the limit",
        "post",
        "/v1/labels",
        {"content": b'{"name":"' + b"x" * 1_100_000 + b'"}', "headers": JSON},
        413,
    ),
    ("undo unknown event", "post", "/v1/events/999/undo", {}, 404),
    ("undo seq 0", "post", "/v1/events/0/undo", {}, 422),
    ("time travel past the end", "get", "/v1/state?at=999", {}, 404),
    ("negative after", "get", "/v1/events?after=-1", {}, 422),
    ("limit too large", "get", "/v1/events?limit=100000", {}, 422),
    ("bad Last-Event-ID", "get", "/v1/events/stream", {"headers": {"Last-Event-ID": "xyz"}}, 400),
]


@pytest.mark.parametrize("name, method, path, kwargs, status", CASES, ids=[c[0] for c in CASES])
def test_bad_input_is_a_problem_and_records_nothing(seeded, name, method, path, kwargs, status):
    client, label, beacon = seeded
    before = counts(client)
    r = getattr(client, method)(path.format(label=label["id"], beacon=beacon["id"]), **kwargs)
    assert_problem(r, status)
    assert counts(client) == before
    assert client.get(f"/v1/labels/{label['id']}").json() == label
    assert client.get(f"/v1/beacons/{beacon['id']}").json() == beacon


def test_validation_problems_say_where_the_error_is(client):
    body = assert_problem(client.post("/v1/beacons", json={"position": {"x": 0, "y": 0}, "rotation": IDENTITY}), 422)
    assert body["errors"][0]["where"] == "position.z"
    assert "position.z" in body["detail"]


def test_unknown_route_and_method_are_problems_too(client):
    assert_problem(client.get("/v1/nothing-here"), 404)
    assert_problem(client.put("/v1/labels"), 405)
