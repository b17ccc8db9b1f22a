"""Small request builders shared by the API tests."""

TISSUE_BOX = {"name": "tissue box", "position": {"x": -1.2, "y": 0.4, "z": 2.5}}
CHAIR = {"name": "chair", "position": {"x": 1.5, "y": 0.0, "z": 3.0}}
IDENTITY = {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}


def at(x: float, z: float, y: float = 0.0) -> dict:
    return {"x": x, "y": y, "z": z}


def head(client) -> int:
    return client.get("/v1/events", params={"limit": 1}).json()["head"]


def counts(client) -> tuple[int, int, int]:
    """(events, labels incl. deleted, beacons incl. deleted): what a refused request must not change."""
    labels = client.get("/v1/labels", params={"include_deleted": True}).json()
    beacons = client.get("/v1/beacons", params={"include_deleted": True}).json()
    return head(client), len(labels), len(beacons)


def assert_problem(r, status: int) -> dict:
    assert r.status_code == status, r.text
    assert r.headers["content-type"].startswith("application/problem+json")
    body = r.json()
    assert body["status"] == status and body["type"].startswith("urn:mrpos:problem:")
    assert body["title"] and len(body["detail"]) > 10  # a sentence a person can act on
    return body


def enrol(client, study_id: str, code: str, admin: dict, **participant) -> dict:
    """Registers a participant and records their consent to the study's first consent text (what
    the experimenter does before a participant's first trial)."""
    r = client.post(f"/v1/studies/{study_id}/participants", json={"code": code, **participant}, **admin)
    assert r.status_code == 201, r.text
    version = client.get(f"/v1/studies/{study_id}", **admin).json()["consent"][0]["version"]
    agreed = client.post(f"/v1/studies/{study_id}/participants/{code}/consent", json={"version": version}, **admin)
    assert agreed.status_code == 201, agreed.text
    return r.json()
