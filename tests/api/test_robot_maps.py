"""The robot's map and planned path through the API: daemons report them (not events), readers
get them back — the map without its cells on GET /v1/robots, whole on GET /v1/robots/{id}/map —
and bad maps are refused with a problem that says why, storing nothing."""

import base64
import zlib

import numpy as np
import pytest

from tests.api.helpers import IDENTITY, assert_problem, head
from tests.support.server import bearer

POSE = {"position": {"x": 1.0, "y": 0.0, "z": 2.0}, "rotation": IDENTITY}


def grid_body(cells: np.ndarray | None = None, **overrides) -> dict:
    if cells is None:
        cells = np.zeros((40, 50), np.int8)
        cells[10:20, 10:30] = 100
        cells[0, :] = -1
    body = {
        "frame_id": "map",
        "resolution": 0.05,
        "width": int(cells.shape[1]),
        "height": int(cells.shape[0]),
        "origin": {"x": -1.0, "y": -2.0, "yaw": 0.0},
        "encoding": "int8+zlib+base64",
        "data": base64.b64encode(zlib.compress(cells.astype(np.int8).tobytes())).decode(),
        "map_from_target": {"translation": {"x": 0.5, "y": 0.0, "z": 0.0}, "rotation": IDENTITY},
    }
    return {**body, **overrides}


def test_a_daemon_reports_its_map_and_readers_get_it_back(client, tokens):
    daemon = bearer(tokens.daemon)
    before = head(client)
    client.post("/v1/robots/kachaka-1/pose", json=POSE, headers=daemon)
    r = client.put("/v1/robots/kachaka-1/map", json=grid_body(), headers=daemon)
    assert r.status_code == 200, r.text
    digest = r.json()["digest"]
    [robot] = client.get("/v1/robots", headers=bearer(tokens.viewer)).json()
    assert robot["map"]["digest"] == digest and robot["map"]["width"] == 50 and "data" not in robot["map"]
    assert robot["map"]["map_from_target"]["translation"] == {"x": 0.5, "y": 0.0, "z": 0.0}
    whole = client.get("/v1/robots/kachaka-1/map").json()
    cells = np.frombuffer(zlib.decompress(base64.b64decode(whole["data"])), np.int8).reshape(40, 50)
    assert cells[15, 20] == 100 and cells[0, 0] == -1 and cells[30, 30] == 0
    assert head(client) == before  # robot-side data: no event
    # the same map again keeps its digest; a changed one gets another
    assert client.put("/v1/robots/kachaka-1/map", json=grid_body(), headers=daemon).json()["digest"] == digest
    changed = np.zeros((40, 50), np.int8)
    assert client.put("/v1/robots/kachaka-1/map", json=grid_body(changed), headers=daemon).json()["digest"] != digest


def test_a_robot_without_a_map_says_so(client, tokens):
    client.post("/v1/robots/kachaka-1/pose", json=POSE, headers=bearer(tokens.daemon))
    assert client.get("/v1/robots").json()[0]["map"] is None
    assert "reported no map" in assert_problem(client.get("/v1/robots/kachaka-1/map"), 404)["detail"]


def _packed(raw: bytes) -> str:
    return base64.b64encode(zlib.compress(raw)).decode()


@pytest.mark.parametrize(
    ("change", "why"),
    [
        ({"data": "not base64!"}, "not int8+zlib+base64"),
        # not ASCII: base64 raises a plain ValueError for it (a 500, found by schemathesis)
        ({"data": "eJzt\u00b2\u00dd"}, "not int8+zlib+base64"),
        ({"data": base64.b64encode(b"not zlib").decode()}, "not int8+zlib+base64"),
        ({"data": _packed(bytes(40 * 50 - 1))}, "not width x height"),
        ({"data": _packed(bytes(40 * 50 * 1000))}, "not width x height"),  # a zip bomb stops early
        ({"data": _packed(bytes([101]) * (40 * 50))}, "-1 (unknown) or 0..100"),
        ({"encoding": "png"}, "Input should be 'int8+zlib+base64'"),  # stated in the schema: an enum of one
        ({"resolution": 0}, "greater than or equal to 0.001"),
        ({"resolution": 1e-300}, "greater than or equal to 0.001"),  # cells of 1e-300 m overflowed (a 500)
        ({"width": 0}, "greater than or equal to 1"),
        ({"frame_id": "map with spaces"}, "pattern"),
    ],
)
def test_a_bad_map_is_refused_and_nothing_is_kept(client, tokens, change, why):
    daemon = bearer(tokens.daemon)
    client.post("/v1/robots/kachaka-1/pose", json=POSE, headers=daemon)
    problem = assert_problem(client.put("/v1/robots/kachaka-1/map", json=grid_body(**change), headers=daemon), 422)
    assert why in str(problem), problem
    assert client.get("/v1/robots").json()[0]["map"] is None


def test_only_the_robot_side_reports_maps_and_paths(client, tokens):
    assert_problem(client.put("/v1/robots/kachaka-1/map", json=grid_body()), 403)  # a headset's token
    assert_problem(client.put("/v1/robots/kachaka-1/path", json={"poses": []}), 403)
    assert_problem(client.put("/v1/robots/kachaka-1/map", json=grid_body(), headers={"Authorization": ""}), 401)


def test_a_map_larger_than_the_limit_is_refused_before_it_is_read(client, tokens):
    huge = grid_body(data="A" * (16 * 1_048_576 + 10))
    assert_problem(client.put("/v1/robots/kachaka-1/map", json=huge, headers=bearer(tokens.daemon)), 413)


def test_the_planned_path_shows_with_the_robot_and_an_empty_one_clears_it(client, tokens):
    daemon = bearer(tokens.daemon)
    client.post("/v1/robots/kachaka-1/pose", json=POSE, headers=daemon)
    plan = {"frame_id": "map", "poses": [{"x": 0.0, "y": 0.0}, {"x": 1.0, "y": 0.5}, {"x": 2.0, "y": 0.5}]}
    assert client.put("/v1/robots/kachaka-1/path", json=plan, headers=daemon).status_code == 204
    [robot] = client.get("/v1/robots").json()
    assert robot["path"]["poses"] == plan["poses"] and robot["path"]["frame_id"] == "map"
    assert robot["path"]["age_s"] < 5
    client.put("/v1/robots/kachaka-1/path", json={"poses": []}, headers=daemon)
    assert client.get("/v1/robots").json()[0]["path"]["poses"] == []
    too_long = {"poses": [{"x": 0.0, "y": 0.0}] * 10_001}
    assert_problem(client.put("/v1/robots/kachaka-1/path", json=too_long, headers=daemon), 422)
    assert_problem(client.put("/v1/robots/kachaka-1/path", json={"poses": [{"x": "1", "y": 0}]}, headers=daemon), 422)


def test_a_go_to_a_beacon_the_robots_map_rules_out_is_refused_before_the_robot_is_sent(client, tokens):
    from tests.api.helpers import counts

    daemon = bearer(tokens.daemon)
    body = grid_body(footprint_radius_m=0.2)
    assert client.put("/v1/robots/kachaka-1/map", json=body, headers=daemon).status_code == 200
    assert client.get("/v1/robots/kachaka-1/map").json()["footprint_radius_m"] == 0.2

    def beacon(x, z):
        return client.post("/v1/beacons", json={"position": {"x": x, "y": 0, "z": z}, "rotation": IDENTITY}).json()

    # map (0, -1.25) is in the obstacle: ROS target (-0.5, -1.25), Unity x 1.25, z -0.5
    blocked, free = beacon(1.25, -0.5), beacon(0.5, 0.7)
    client.post("/v1/robots/kachaka-1/pose", json=POSE, headers=daemon)
    # the page marks what the robot's map rules out before anyone says Go
    [robot] = [r for r in client.get("/v1/robots").json() if r["robot_id"] == "kachaka-1"]
    assert [u["beacon_id"] for u in robot["unreachable"]] == [blocked["id"]]
    assert "obstacle" in robot["unreachable"][0]["why"]
    before = counts(client)
    refused = assert_problem(client.post(f"/v1/beacons/{blocked['id']}/go", json={"robot_id": "kachaka-1"}), 409)
    assert "cannot be reached" in refused["detail"] and "obstacle" in refused["detail"]
    assert refused["beacon_id"] == blocked["id"] and counts(client) == before
    route = client.post("/v1/routes", json={"beacon_ids": [free["id"], blocked["id"]], "robot_id": "kachaka-1"})
    assert_problem(route, 409)
    sent = client.post(f"/v1/beacons/{free['id']}/go", json={"robot_id": "kachaka-1"})
    assert sent.status_code == 202
    # a robot whose map is not known is the judge itself
    assert client.post(f"/v1/beacons/{blocked['id']}/go", json={"robot_id": "other"}).status_code == 202


def test_a_go_naming_no_robot_goes_to_the_nearest_by_its_path_on_its_map_and_says_so(client, tokens):
    """Two robots, one 2 m from the goal behind a wall (15 m round it), one 5 m off on the goal's
    side: the second is sent, and the navigation says how it was chosen."""
    daemon = bearer(tokens.daemon)
    cells = np.zeros((100, 100), np.int8)  # 10 m x 10 m at 10 cm from the map's origin
    cells[0:80, 50] = 100  # a wall along map x = 5 m, from y = 0 to 8 m
    walled = grid_body(
        cells,
        resolution=0.1,
        origin={"x": 0.0, "y": 0.0, "yaw": 0.0},
        map_from_target={"translation": {"x": 0.0, "y": 0.0, "z": 0.0}, "rotation": IDENTITY},
    )

    def unity(mx, my):  # map point (mx, my) in the target frame, Unity axes (map <- target: identity)
        return {"x": -my, "y": 0.0, "z": mx}

    for robot, spot in (("behind-the-wall", unity(4.05, 1.05)), ("same-side", unity(9.05, 5.05))):
        assert client.post(f"/v1/robots/{robot}/pose", json={"position": spot, "rotation": IDENTITY}, headers=daemon)
        assert client.put(f"/v1/robots/{robot}/map", json=walled, headers=daemon).status_code == 200
    goal = client.post("/v1/beacons", json={"position": unity(6.05, 1.05), "rotation": IDENTITY}).json()
    sent = client.post(f"/v1/beacons/{goal['id']}/go", json={})
    assert sent.status_code == 202, sent.text
    nav = sent.json()
    assert nav["robot_id"] == "same-side"
    assert nav["chosen"] == "nearest free robot, 5.2 m by path on its map"
    assert client.get(f"/v1/navigations/{nav['id']}").json()["chosen"] == nav["chosen"]
    # named, nothing is chosen
    assert client.post(f"/v1/beacons/{goal['id']}/go", json={"robot_id": "behind-the-wall"}).json()["chosen"] is None
