import time

import pytest

from tests.api.helpers import IDENTITY, assert_problem, at, counts, head
from tests.support.server import bearer


def beacon(client, x=1.0, z=2.0):
    return client.post("/v1/beacons", json={"position": at(x, z), "rotation": IDENTITY}).json()


def test_go_records_a_request_with_the_beacons_pose_at_that_moment(client, robot):
    b = beacon(client)
    r = client.post(f"/v1/beacons/{b['id']}/go")
    assert r.status_code == 202
    nav = r.json()
    assert r.headers["Location"] == f"/v1/navigations/{nav['id']}"
    assert nav["status"] == "requested" and nav["beacon_id"] == b["id"] and nav["robot_id"] == robot
    assert nav["goal"] == {"position": b["position"], "rotation": b["rotation"]}
    client.patch(f"/v1/beacons/{b['id']}", json={"position": at(5, 5)})
    assert client.get(f"/v1/navigations/{nav['id']}").json()["goal"]["position"] == b["position"]
    [ev] = client.get("/v1/events", params={"type": "NavigationRequested"}).json()["events"]
    assert ev["stream_type"] == "navigation" and ev["stream_id"] == nav["id"]


def test_robot_side_reports_walk_the_status_and_terminal_is_final(client, tokens):
    daemon = bearer(tokens.daemon)
    nav = client.post(f"/v1/beacons/{beacon(client)['id']}/go", json={"robot_id": "kachaka-1"}).json()
    url = f"/v1/navigations/{nav['id']}/report"
    assert (
        client.post(url, json={"status": "accepted", "robot_id": "kachaka-1"}, headers=daemon).json()["robot_id"]
        == "kachaka-1"
    )
    active = client.post(
        url, json={"status": "active", "distance_remaining_m": 1.5, "eta_s": 3.0}, headers=daemon
    ).json()
    assert active["status"] == "active" and active["feedback"] == {"distance_remaining_m": 1.5, "eta_s": 3.0}
    done = client.post(url, json={"status": "succeeded"}, headers=daemon).json()
    assert done["status"] == "succeeded"
    before = counts(client)
    assert_problem(client.post(url, json={"status": "active"}, headers=daemon), 409)
    assert_problem(client.post(f"/v1/navigations/{nav['id']}/cancel"), 409)
    assert counts(client) == before
    types = [e["type"] for e in client.get("/v1/events", params={"stream_id": nav["id"]}).json()["events"]]
    assert types == ["NavigationRequested", "NavigationAccepted", "NavigationProgressed", "NavigationSucceeded"]


def test_failure_carries_navs_error_and_needs_a_message(client, tokens, robot):
    daemon = bearer(tokens.daemon)
    nav = client.post(f"/v1/beacons/{beacon(client)['id']}/go").json()
    url = f"/v1/navigations/{nav['id']}/report"
    assert_problem(client.post(url, json={"status": "failed", "error_code": 9002}, headers=daemon), 422)
    failed = client.post(
        url, json={"status": "failed", "error_code": 9002, "error_msg": "TF error"}, headers=daemon
    ).json()
    assert (failed["status"], failed["error_code"], failed["error_msg"]) == ("failed", 9002, "TF error")


def test_cancel_is_requested_once_and_only_headsets_and_admins_may(client, tokens, robot):
    nav = client.post(f"/v1/beacons/{beacon(client)['id']}/go").json()
    url = f"/v1/navigations/{nav['id']}/cancel"
    assert_problem(client.post(url, headers=bearer(tokens.viewer)), 403)
    first = client.post(url)
    assert first.status_code == 202 and first.json()["cancel_requested"] is True
    before = counts(client)
    assert client.post(url).json()["version"] == first.json()["version"]  # asked already: nothing new
    assert counts(client) == before


def test_roles_and_bad_reports(client, tokens, robot):
    b = beacon(client)
    assert_problem(client.post(f"/v1/beacons/{b['id']}/go", headers=bearer(tokens.daemon)), 403)
    nav = client.post(f"/v1/beacons/{b['id']}/go").json()
    url = f"/v1/navigations/{nav['id']}/report"
    assert_problem(client.post(url, json={"status": "accepted"}), 403)  # headsets do not report for robots
    assert_problem(client.post(url, json={"status": "teleported"}, headers=bearer(tokens.daemon)), 422)
    assert_problem(
        client.post(
            "/v1/navigations/00000000-0000-4000-8000-000000000000/report",
            json={"status": "accepted"},
            headers=bearer(tokens.daemon),
        ),
        404,
    )
    client.delete(f"/v1/beacons/{b['id']}")
    assert_problem(client.post(f"/v1/beacons/{b['id']}/go"), 404)


def test_navigation_events_are_not_undone_and_undo_skips_them(client, robot):
    b = beacon(client)  # 1
    nav = client.post(f"/v1/beacons/{b['id']}/go").json()  # 2
    body = assert_problem(client.post("/v1/events/2/undo"), 409)
    assert "cancel" in body["detail"]
    assert client.post("/v1/undo").json()["undone"] == [1]  # the beacon, not the Go
    assert client.get(f"/v1/navigations/{nav['id']}").json()["status"] == "requested"


def test_robots_report_poses_and_list_their_navigation(client, tokens):
    daemon = bearer(tokens.daemon)
    assert client.get("/v1/robots").json() == []
    nav = client.post(f"/v1/beacons/{beacon(client)['id']}/go", json={"robot_id": "kachaka-1"}).json()
    client.post(
        f"/v1/navigations/{nav['id']}/report", json={"status": "accepted", "robot_id": "kachaka-1"}, headers=daemon
    )
    pose = {"position": at(0.5, 0.25), "rotation": {"x": 0, "y": 0, "z": 0, "w": 2}}
    assert client.post("/v1/robots/kachaka-1/pose", json=pose, headers=daemon).status_code == 204
    assert_problem(client.post("/v1/robots/kachaka-1/pose", json=pose), 403)
    assert_problem(client.post("/v1/robots/bad id!/pose", json=pose, headers=daemon), 422)
    [robot] = client.get("/v1/robots", headers=bearer(tokens.viewer)).json()
    assert robot["robot_id"] == "kachaka-1" and robot["pose"]["rotation"]["w"] == 1.0
    assert 0 <= robot["age_s"] < 5 and robot["navigation"]["id"] == nav["id"]
    before = counts(client)
    client.post("/v1/robots/kachaka-1/pose", json=pose, headers=daemon)
    assert counts(client) == before  # poses are not events


def assert_rebuild_keeps_navigations(db_path, store) -> None:
    """Replaying the log gives the navigations table row for row."""
    import sqlite3

    from mrpos.backend.domain.events import Actor
    from mrpos.backend.store import projector

    with sqlite3.connect(db_path) as c:
        before = c.execute("SELECT * FROM navigations").fetchall()
    with store.write(Actor("ops", "admin")) as tx:
        projector.rebuild(tx.conn)
    with sqlite3.connect(db_path) as c:
        assert c.execute("SELECT * FROM navigations").fetchall() == before


def test_rebuild_reproduces_navigations(client, tokens, db_path, store, robot):
    daemon = bearer(tokens.daemon)
    nav = client.post(f"/v1/beacons/{beacon(client)['id']}/go").json()
    client.post(
        f"/v1/navigations/{nav['id']}/report", json={"status": "active", "distance_remaining_m": 2.0}, headers=daemon
    )
    assert_rebuild_keeps_navigations(db_path, store)


def _bound_daemon(db_path, robot: str) -> dict:
    from mrpos.backend.store.engine import make_engine
    from mrpos.backend.store.tokens import TokenRepository

    return bearer(TokenRepository(make_engine(db_path)).create(f"daemon-{robot}", "daemon", robot_id=robot))


def test_a_daemon_token_bound_to_a_robot_reports_on_that_robot_only(client, tokens, db_path):
    one, two, fleet = _bound_daemon(db_path, "r1"), _bound_daemon(db_path, "r2"), bearer(tokens.daemon)
    pose = {"position": {"x": 0, "y": 0, "z": 1}, "rotation": {"x": 0, "y": 0, "z": 0, "w": 1}}
    assert client.post("/v1/robots/r1/pose", json=pose, headers=one).status_code == 204
    refused = assert_problem(client.post("/v1/robots/r2/pose", json=pose, headers=one), 403)
    assert "speaks for robot r1, not r2" in refused["detail"]
    path = {"frame_id": "map", "poses": []}
    assert_problem(client.put("/v1/robots/r2/path", json=path, headers=one), 403)
    assert client.put("/v1/robots/r1/path", json=path, headers=one).status_code == 204
    nav = client.post(f"/v1/beacons/{beacon(client)['id']}/go").json()
    url = f"/v1/navigations/{nav['id']}/report"
    before = head(client)
    assert_problem(client.post(url, json={"status": "accepted", "robot_id": "r2"}, headers=one), 403)
    assert head(client) == before
    taken = client.post(url, json={"status": "accepted"}, headers=one).json()
    assert taken["robot_id"] == "r1"  # named by its token
    before = head(client)
    assert_problem(client.post(url, json={"status": "active"}, headers=two), 403)
    # an unbound (fleet) daemon cannot give the navigation to another robot either
    moved = assert_problem(client.post(url, json={"status": "active", "robot_id": "r2"}, headers=fleet), 403)
    assert "robot r1's" in moved["detail"]
    assert head(client) == before
    assert client.get(f"/v1/navigations/{nav['id']}").json()["robot_id"] == "r1"


def test_progress_is_recorded_at_most_once_a_second_and_the_end_always(client, tokens, robot):
    daemon = bearer(tokens.daemon)
    nav = client.post(f"/v1/beacons/{beacon(client)['id']}/go").json()
    url = f"/v1/navigations/{nav['id']}/report"
    client.post(url, json={"status": "accepted", "robot_id": "kachaka-1"}, headers=daemon)
    before, started = head(client), time.monotonic()
    answers = [
        client.post(url, json={"status": "active", "distance_remaining_m": 3 - i / 100}, headers=daemon)
        for i in range(200)
    ]
    took = time.monotonic() - started
    recorded = head(client) - before
    assert {r.status_code for r in answers} <= {200, 202} and answers[0].status_code == 200
    assert 1 <= recorded <= int(took) + 2, f"{recorded} progress events in {took:.1f} s"
    skipped = next(r for r in answers if r.status_code == 202)
    assert skipped.json()["status"] == "active"  # the navigation as recorded
    done = client.post(url, json={"status": "succeeded"}, headers=daemon)
    assert done.status_code == 200 and done.json()["status"] == "succeeded"
    assert head(client) == before + recorded + 1


def test_only_a_daemon_token_is_bound_to_a_robot_and_its_id_is_checked(db_path):
    from mrpos.backend.domain.errors import InvalidInput
    from mrpos.backend.store.engine import make_engine
    from mrpos.backend.store.tokens import TokenRepository

    repo = TokenRepository(make_engine(db_path))
    for role, robot in (("headset", "r1"), ("daemon", "bad id!"), ("daemon", "")):
        with pytest.raises(InvalidInput):
            repo.create(f"t-{role}-{len(robot)}", role, robot_id=robot)
    repo.create("fine", "daemon", robot_id="kachaka-1.lab_2")
    assert [t.robot_id for t in repo.list()] == ["kachaka-1.lab_2"]


def test_a_route_is_a_navigation_through_its_beacons_in_order(client, tokens, db_path, store):
    a, b, c = beacon(client, 1, 1), beacon(client, 2, 1), beacon(client, 2, 3)
    r = client.post("/v1/routes", json={"beacon_ids": [a["id"], b["id"], c["id"], a["id"]], "robot_id": "r1"})
    assert r.status_code == 202, r.text
    nav = r.json()
    assert r.headers["Location"] == f"/v1/navigations/{nav['id']}"
    assert [w["beacon_id"] for w in nav["waypoints"]] == [a["id"], b["id"], c["id"], a["id"]]
    assert nav["waypoints"][1]["pose"] == {"position": b["position"], "rotation": b["rotation"]}
    assert nav["beacon_id"] == a["id"] and nav["goal"]["position"] == a["position"]  # it ends at the last stop
    assert (nav["status"], nav["robot_id"]) == ("requested", "r1")
    client.patch(f"/v1/beacons/{b['id']}", json={"position": at(5, 5)})  # the route keeps the poses it was given
    assert client.get(f"/v1/navigations/{nav['id']}").json()["waypoints"][1]["pose"]["position"] == b["position"]
    [ev] = client.get("/v1/events", params={"type": "NavigationRequested"}).json()["events"]
    assert len(ev["payload"]["waypoints"]) == 4

    # progress names the stop being driven to; cancel and the end are a Go's
    daemon = bearer(tokens.daemon)
    url = f"/v1/navigations/{nav['id']}/report"
    client.post(url, json={"status": "accepted", "robot_id": "r1"}, headers=daemon)
    active = client.post(url, json={"status": "active", "waypoint": 2, "distance_remaining_m": 3.5}, headers=daemon)
    assert active.json()["feedback"] == {"waypoint": 2, "distance_remaining_m": 3.5}
    for wrong in (-1, 4):  # four stops: 0 to 3
        before = counts(client)
        assert_problem(client.post(url, json={"status": "active", "waypoint": wrong}, headers=daemon), 422)
        assert counts(client) == before
    assert client.post(f"/v1/navigations/{nav['id']}/cancel").json()["cancel_requested"] is True

    assert_rebuild_keeps_navigations(db_path, store)


@pytest.mark.parametrize(
    "body, status",
    [
        ({"beacon_ids": ["ONE"]}, 422),  # one beacon is a Go
        ({"beacon_ids": []}, 422),
        ({"beacon_ids": ["ONE", "ONE"]}, 422),  # a stop that follows itself
        ({"beacon_ids": ["ONE", "00000000-0000-4000-8000-000000000000"]}, 404),
        ({"beacon_ids": ["ONE", "DELETED"]}, 404),
        ({"beacon_ids": ["ONE", "TWO"], "robot_id": "x" * 65}, 422),
        ({"beacon_ids": ["ONE", "not-a-uuid"]}, 422),
        ({"beacon_ids": ["ONE", "TWO"], "speed": 2}, 422),
        ({"beacon_ids": ["ONE", "TWO"] * 26}, 422),  # more than 50 stops
    ],
)
def test_a_bad_route_is_refused_and_changes_nothing(client, body, status, robot):
    one, two, gone = beacon(client, 1, 1), beacon(client, 2, 2), beacon(client, 3, 3)
    client.delete(f"/v1/beacons/{gone['id']}")
    names = {"ONE": one["id"], "TWO": two["id"], "DELETED": gone["id"]}
    body = {**body, "beacon_ids": [names.get(b, b) for b in body["beacon_ids"]]}
    before = counts(client)
    assert_problem(client.post("/v1/routes", json=body), status)
    assert counts(client) == before


def test_a_route_naming_no_robot_goes_where_a_go_to_its_first_stop_would(client, tokens):
    daemon = bearer(tokens.daemon)
    for robot, x in (("near", 0.0), ("far", 6.0)):
        pose = {"position": at(x, 0), "rotation": IDENTITY}
        assert client.post(f"/v1/robots/{robot}/pose", json=pose, headers=daemon).status_code == 204
    first, last = beacon(client, 0.5, 0.5), beacon(client, 6, 1)
    nav = client.post("/v1/routes", json={"beacon_ids": [first["id"], last["id"]]}).json()
    assert nav["robot_id"] == "near"


def test_a_route_answer_is_what_the_openapi_document_says(client, robot):
    """The API's stop and the event payload's stop are two schemas: one name for both had the
    document describe the payload's shape where the API answers another."""
    import jsonschema_rs  # schemathesis' validator, already here

    a, b = beacon(client, 1, 1), beacon(client, 2, 2)
    nav = client.post("/v1/routes", json={"beacon_ids": [a["id"], b["id"]]}).json()
    document = client.get("/openapi.json").json()
    schema = {"$ref": "#/components/schemas/Navigation", "components": document["components"]}
    errors = [e.message for e in jsonschema_rs.validator_for(schema).iter_errors(nav)]
    assert errors == []


def test_a_go_naming_no_robot_before_any_robot_is_localised_sends_nobody(client, tokens):
    """Before any robot reports a pose (Nav2 waits for an initial pose), a Go that every daemon
    took would send every robot: it is refused with the reason, and nothing is recorded."""
    b = beacon(client)
    before = counts(client)
    refused = assert_problem(client.post(f"/v1/beacons/{b['id']}/go"), 409)
    assert "no robot has reported a pose" in refused["detail"] and "robot_id" in refused["detail"]
    assert counts(client) == before
    named = client.post(f"/v1/beacons/{b['id']}/go", json={"robot_id": "robot-7"})
    assert named.status_code == 202 and named.json()["robot_id"] == "robot-7"


def test_a_robot_says_whether_it_is_localised_nav2_ready_and_its_battery(client, tokens, db_path):
    """A robot that is not localised has no pose, so its condition comes on its own: it is listed
    without a pose, a Go naming no robot still sends nobody, and once it reports a pose it carries both."""
    r1, r2 = _bound_daemon(db_path, "r1"), _bound_daemon(db_path, "r2")
    lost = {"localised": False, "navigation_ready": True, "battery_pct": 41.5, "charging": False}
    assert client.put("/v1/robots/r1/condition", json=lost, headers=r1).status_code == 204
    [listed] = client.get("/v1/robots").json()
    assert (listed["robot_id"], listed["pose"], listed["age_s"], listed["stale"]) == ("r1", None, None, True)
    condition = listed["condition"]
    assert {k: condition[k] for k in lost} == lost and condition["docked"] is None and condition["age_s"] < 5
    b = beacon(client)
    assert "no robot has reported a pose" in assert_problem(client.post(f"/v1/beacons/{b['id']}/go"), 409)["detail"]
    pose = {"position": at(0, 0), "rotation": IDENTITY}
    assert client.post("/v1/robots/r1/pose", json=pose, headers=r1).status_code == 204
    found = {"localised": True, "navigation_ready": True, "battery_pct": 41.0, "charging": True, "docked": True}
    assert client.put("/v1/robots/r1/condition", json=found, headers=r1).status_code == 204
    [listed] = client.get("/v1/robots").json()
    assert listed["pose"] is not None and listed["condition"]["docked"] is True and not listed["stale"]
    # a daemon speaks for its own robot only, and what it says is checked; neither changes anything
    assert_problem(client.put("/v1/robots/r1/condition", json=lost, headers=r2), 403)
    assert_problem(client.put("/v1/robots/r1/condition", json={"battery_pct": 140}, headers=r1), 422)
    for flag in (0.0, 1, "yes"):  # the schema says boolean (pydantic's lax mode took these: schemathesis)
        assert_problem(client.put("/v1/robots/r1/condition", json={"localised": flag}, headers=r1), 422)
    assert_problem(client.put("/v1/robots/r1/condition", json={"battery_pct": False}, headers=r1), 422)
    assert_problem(client.put("/v1/robots/r1/condition", json={"battery_pct": 40}, headers=bearer(tokens.headset)), 403)
    assert client.get("/v1/robots").json()[0]["condition"]["docked"] is True


def test_a_whole_number_written_with_a_point_is_an_integer_and_a_string_is_not(client, tokens, robot):
    nav = client.post(f"/v1/beacons/{beacon(client)['id']}/go").json()
    daemon = bearer(tokens.daemon)
    report = {"status": "active", "robot_id": robot, "recoveries": 2.0}
    assert client.post(f"/v1/navigations/{nav['id']}/report", json=report, headers=daemon).status_code == 200
    assert client.get(f"/v1/navigations/{nav['id']}").json()["feedback"]["recoveries"] == 2
    for bad in ("2", True, 2.5):
        r = client.post(f"/v1/navigations/{nav['id']}/report", json={**report, "recoveries": bad}, headers=daemon)
        assert_problem(r, 422)
