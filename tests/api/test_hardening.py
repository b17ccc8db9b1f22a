"""Inputs an attacker or a fuzzer sends (each once made a 500 or bad data): all are problem+json
4xx that record nothing, or are taken correctly."""

import io
import math
import threading
import wave

import httpx
import jsonschema_rs
import numpy as np
import pytest

from tests.api.helpers import TISSUE_BOX, assert_problem, at, counts
from tests.support.server import bearer

JSON = {"content-type": "application/json"}
BIG = 2**63  # one past SQLite's largest integer


def test_a_huge_quaternion_component_is_normalised_not_zeroed(client, robot):
    r = client.post("/v1/beacons", json={"position": at(0, 1), "rotation": {"x": 0, "y": 2e154, "z": 0, "w": 1}})
    assert r.status_code == 201, r.text
    q = r.json()["rotation"]
    assert math.isclose(math.hypot(q["x"], q["y"], q["z"], q["w"]), 1.0) and math.isclose(q["y"], 1.0)
    patched = client.patch(
        f"/v1/beacons/{r.json()['id']}", json={"rotation": {"x": 1e308, "y": 1e308, "z": 0, "w": 0}}
    ).json()
    q = patched["rotation"]
    assert math.isclose(q["x"], math.sqrt(0.5)) and math.isclose(q["y"], math.sqrt(0.5))
    nav = client.post(f"/v1/beacons/{r.json()['id']}/go").json()
    g = nav["goal"]["rotation"]
    assert math.isclose(math.hypot(g["x"], g["y"], g["z"], g["w"]), 1.0)


def test_a_huge_robot_pose_quaternion_is_normalised(client, tokens):
    r = client.post(
        "/v1/robots/r1/pose",
        json={"position": at(0, 0), "rotation": {"x": 0, "y": 0, "z": 3e200, "w": 3e200}},
        headers=bearer(tokens.daemon),
    )
    assert r.status_code in (200, 204), r.text
    [robot] = client.get("/v1/robots").json()
    q = robot["pose"]["rotation"]
    assert math.isclose(q["z"], math.sqrt(0.5)) and math.isclose(q["w"], math.sqrt(0.5))


@pytest.mark.parametrize(
    "method, path, headers",
    [
        ("get", f"/v1/events?after={BIG}", {}),
        ("get", f"/v1/events/{BIG * 10**4}", {}),
        ("post", f"/v1/events/{BIG * 10**4}/undo", {}),
        ("get", f"/v1/state?at={BIG}", {}),
        ("get", "/v1/events/stream", {"Last-Event-ID": str(BIG)}),
        ("get", "/v1/events/stream", {"Last-Event-ID": "²".encode()}),  # a digit to str.isdigit(), not to int()
        ("get", "/v1/events/stream", {"Last-Event-ID": "-1"}),
    ],
)
def test_integers_beyond_the_store_and_odd_digits_are_4xx(client, method, path, headers):
    before = counts(client)
    r = getattr(client, method)(path, headers=headers)
    assert 400 <= r.status_code < 500 and r.headers["content-type"].startswith("application/problem+json"), r.text
    assert counts(client) == before


@pytest.mark.parametrize(
    "path", ["/v1/undo", "/v1/beacons", "/v1/labels", "/v1/navigations/00000000-0000-4000-8000-000000000000/cancel"]
)
@pytest.mark.parametrize("content_type", ["text/plain", "application/json"])
def test_a_body_nested_too_deep_is_a_problem(client, path, content_type):
    before = counts(client)
    r = client.post(path, content=b"[" * 100_000, headers={"content-type": content_type})
    assert 400 <= r.status_code < 500 and r.headers["content-type"].startswith("application/problem+json"), r.text[:300]
    assert counts(client) == before


def wav_bytes(samples: bytes, rate=16000, frames_claimed=None) -> bytes:
    buf = io.BytesIO()
    with wave.open(buf, "wb") as w:
        w.setnchannels(1), w.setsampwidth(2), w.setframerate(rate)
        w.writeframes(samples)
    data = bytearray(buf.getvalue())
    if frames_claimed is not None:  # a header that promises more than the file holds
        data[40:44] = (frames_claimed * 2).to_bytes(4, "little")
        data[4:8] = (36 + frames_claimed * 2).to_bytes(4, "little")
    return bytes(data)


def test_odd_and_empty_wav_data(client):
    tone = (np.sin(np.arange(16000) / 5) * 8000).astype("<i2").tobytes()
    odd = wav_bytes(tone + b"\x01")
    r = client.post("/v1/stt", files={"audio": ("odd.wav", odd, "audio/wav")})
    assert r.status_code == 200 and r.json()["audio_s"] == pytest.approx(1.0, abs=0.01), r.text
    hollow = wav_bytes(b"", frames_claimed=16000)
    assert_problem(client.post("/v1/stt", files={"audio": ("hollow.wav", hollow, "audio/wav")}), 422)
    before = counts(client)
    r = client.post(
        "/v1/interactions",
        files={"audio": ("hollow.wav", hollow, "audio/wav")},
        data={"request": '{"mode": "add", "pointer": []}'},
    )
    assert_problem(r, 422)
    assert counts(client) == before


@pytest.mark.parametrize("first, second", [("Café", "Cafe\u0301"), ("sofa", "ｓｏｆａ"), ("Straße", "STRASSE")])
def test_names_that_read_the_same_are_the_same_name(client, first, second):
    assert client.post("/v1/labels", json={"name": first, "position": at(0, 0)}).status_code == 201
    before = counts(client)
    assert_problem(client.post("/v1/labels", json={"name": second, "position": at(1, 1)}), 409)
    assert counts(client) == before


@pytest.mark.parametrize(
    "name", ["\u200b", "\u200b\u200b \u200d", "desk\x00", "bell\x07", "pay\u202eevil", "\u2066desk\u2069"]
)
def test_invisible_control_and_bidi_names_are_refused(client, name):
    before = counts(client)
    assert_problem(client.post("/v1/labels", json={"name": name, "position": at(0, 0)}), 422)
    assert_problem(client.post("/v1/labels", json={"name": "ok", "aliases": [name], "position": at(0, 0)}), 422)
    assert counts(client) == before


@pytest.mark.parametrize(
    "body",
    [
        {"name": "a", "position": {"x": True, "y": 0, "z": 0}},
        {"name": "a", "position": {"x": "1.5", "y": 0, "z": 0}},
        {"name": "a", "position": {"x": 0, "y": None, "z": 0}},
    ],
)
def test_numbers_are_numbers(client, body):
    before = counts(client)
    assert_problem(client.post("/v1/labels", json=body), 422)
    assert counts(client) == before
    assert client.post("/v1/labels", json={"name": "ints ok", "position": {"x": 1, "y": 0, "z": 2}}).status_code == 201


def test_enums_are_enums_and_a_parameter_is_given_once(client):
    assert_problem(client.get("/v1/navigations", params={"status": "teleported"}), 422)
    assert client.get("/v1/navigations", params=[("status", "active"), ("status", "succeeded")]).status_code == 200
    assert_problem(client.get("/v1/events", params=[("actor", "a"), ("actor", "b")]), 422)
    assert_problem(client.get("/v1/events", params=[("after", "1"), ("after", "2")]), 422)


def test_an_id_another_stream_has_is_taken(client):
    label = client.post("/v1/labels", json=TISSUE_BOX).json()
    before = counts(client)
    body = assert_problem(client.post("/v1/beacons", json={"id": label["id"], "position": at(0, 0)}), 409)
    assert "taken by a label" in body["detail"]
    beacon = client.post(
        "/v1/beacons", json={"position": at(1, 0), "rotation": {"x": 0, "y": 0, "z": 0, "w": 1}}
    ).json()
    assert (
        "taken by a beacon"
        in assert_problem(client.post("/v1/labels", json={"id": beacon["id"], "name": "x", "position": at(0, 0)}), 409)[
            "detail"
        ]
    )
    assert counts(client)[0] == before[0] + 1


def test_the_openapi_documents_problems_for_every_operation(client):
    doc = client.get("/openapi.json").json()
    assert "HTTPValidationError" not in doc["components"]["schemas"]
    problem = doc["components"]["schemas"]["Problem"]
    assert set(problem["required"]) == {"type", "title", "status", "detail"}
    for path, ops in doc["paths"].items():
        if not path.startswith("/v1"):
            continue
        for method, op in ops.items():
            for status in ("400", "401", "403", "404", "422") + (("409", "412", "413") if method != "get" else ()):
                assert op["responses"][status]["content"] == {
                    "application/problem+json": {"schema": {"$ref": "#/components/schemas/Problem"}}
                }, (method, path, status)


def test_the_openapi_states_its_bounds_in_json_schema_and_offers_no_null_parameter(client):
    """What the server enforces, as clients and schemathesis read it: pydantic writes a bound it
    could not fold into the type as its own "ge"/"lt" (JSON Schema ignores them, and a waypoint of
    -1 looked valid); an optional header or query parameter is absent, never the text 'null'."""
    doc = client.get("/openapi.json").json()
    raw = []

    def walk(node, where):
        if isinstance(node, dict):
            raw.extend(f"{where}/{k}" for k in ("ge", "gt", "le", "lt") if isinstance(node.get(k), int | float))
            for k, v in node.items():
                walk(v, f"{where}/{k}")
        elif isinstance(node, list):
            for k, v in enumerate(node):
                walk(v, f"{where}[{k}]")

    walk(doc, "")
    assert raw == []
    waypoint = doc["components"]["schemas"]["NavigationReport"]["properties"]["waypoint"]["anyOf"][0]
    assert waypoint["minimum"] == 0 and waypoint["exclusiveMaximum"] == 50
    for path, ops in doc["paths"].items():
        for method, op in ops.items():
            for p in op.get("parameters", []):
                if p["in"] in ("header", "query") and not p.get("required"):
                    assert {"type": "null"} not in p["schema"].get("anyOf", []), (method, path, p["name"])
    quaternion = doc["components"]["schemas"]["Quaternion"]
    assert quaternion["not"]["properties"]["w"] == {"exclusiveMinimum": -1e-06, "exclusiveMaximum": 1e-06}


def test_the_openapi_states_that_a_new_beacon_needs_a_rotation_or_a_label_to_face(client):
    """The service refuses a beacon with neither; the document says so, for generators and clients."""
    doc = client.get("/openapi.json").json()
    schema = {**doc["components"]["schemas"]["BeaconCreate"], "components": doc["components"]}
    valid = jsonschema_rs.validator_for(schema).is_valid
    at = {"x": 1.0, "y": 0.0, "z": 1.0}
    assert not valid({"position": at})
    assert not valid({"position": at, "rotation": None, "label_id": None})
    assert valid({"position": at, "rotation": {"x": 0, "y": 0, "z": 0, "w": 1}})
    assert valid({"position": at, "label_id": "4b0c2b8e-8f0a-4b9e-9d3a-2f1c0e5d7a61"})
    problem = assert_problem(client.post("/v1/beacons", json={"position": at}), 422)
    assert "rotation, or a label_id" in problem["detail"]


def test_concurrent_deletes_with_one_etag_one_wins_the_rest_are_412(server, tokens):
    c = httpx.Client(base_url=server.url, headers=bearer(tokens.headset), timeout=30)
    b = c.post("/v1/beacons", json={"position": at(0, 0), "rotation": {"x": 0, "y": 0, "z": 0, "w": 1}})
    tag = b.headers["ETag"]
    codes, start = [], threading.Barrier(10)

    def delete():
        with httpx.Client(base_url=server.url, headers=bearer(tokens.headset), timeout=30) as cc:
            start.wait()
            codes.append(cc.delete(f"/v1/beacons/{b.json()['id']}", headers={"If-Match": tag}).status_code)

    threads = [threading.Thread(target=delete) for _ in range(10)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert sorted(codes) == [200] + [412] * 9
    c.close()


def test_reads_answer_an_etag_and_304_until_the_next_change(client):
    r = client.get("/v1/state")
    tag = r.headers["ETag"]
    assert tag == f'"{r.json()["log"][:12]}.{r.json()["seq"]}"'
    again = client.get("/v1/state", headers={"If-None-Match": tag})
    assert again.status_code == 304 and again.content == b""
    beacons = client.get("/v1/beacons")
    assert client.get("/v1/beacons", headers={"If-None-Match": beacons.headers["ETag"]}).status_code == 304
    client.post("/v1/beacons", json={"position": at(0, 0), "rotation": {"x": 0, "y": 0, "z": 0, "w": 1}})
    fresh = client.get("/v1/state", headers={"If-None-Match": tag})
    assert fresh.status_code == 200 and len(fresh.json()["beacons"]) == 1 and fresh.headers["ETag"] != tag
    assert len(client.get("/v1/beacons", headers={"If-None-Match": beacons.headers["ETag"]}).json()) == 1


def test_a_database_made_anew_is_another_log_and_no_tag_of_the_old_one_matches(tmp_path):
    """A follower's cursor and a client's ETag are of one log: the same seq in a new database is
    another state, so it answers 200 (not 304) with another log id; a copy is the same log."""
    from fastapi.testclient import TestClient

    from mrpos.backend.api.app import create_app
    from mrpos.backend.settings import Settings
    from mrpos.backend.store import migrate
    from mrpos.backend.store.copy import copy_database
    from mrpos.backend.store.engine import make_engine
    from mrpos.backend.store.tokens import TokenRepository

    tokens: dict[str, str] = {}

    def room(db, token=None):
        migrate.upgrade(db)
        if token is None:
            repo = TokenRepository(make_engine(db))
            token = tokens.setdefault(str(db), repo.create("ada", "admin"))
            repo.engine.dispose()
        return TestClient(create_app(Settings(db=db)), headers=bearer(token))

    with room(tmp_path / "a.db") as a:
        first = a.get("/v1/state")
        log = first.json()["log"]
        assert len(log) == 32 and a.get("/v1/events").json()["log"] == log
    copy_database(tmp_path / "a.db", tmp_path / "copy.db")
    with room(tmp_path / "copy.db", tokens[str(tmp_path / "a.db")]) as copied:
        assert copied.get("/v1/state", headers={"If-None-Match": first.headers["ETag"]}).status_code == 304
        assert copied.get("/v1/events").json()["log"] == log
    with room(tmp_path / "b.db") as b:
        again = b.get("/v1/state", headers={"If-None-Match": first.headers["ETag"]})
        assert again.status_code == 200 and again.json()["seq"] == first.json()["seq"]
        assert again.json()["log"] != log and b.get("/v1/events").json()["log"] == again.json()["log"]
