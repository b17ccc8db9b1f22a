import json
import threading
import time

import httpx
from httpx_sse import connect_sse

from tests.api.helpers import CHAIR, IDENTITY, TISSUE_BOX, assert_problem, at
from tests.support.server import bearer


def test_audit_log_filters_and_pages(client, tokens):
    chair = client.post("/v1/labels", json=CHAIR).json()
    client.post("/v1/labels", json=TISSUE_BOX, headers=bearer(tokens.admin))
    client.patch(f"/v1/labels/{chair['id']}", json={"position": at(2, 2)})
    b = client.post("/v1/beacons", json={"position": at(0, 0), "label_id": chair["id"]}).json()

    page = client.get("/v1/events").json()
    assert [e["type"] for e in page["events"]] == ["LabelCreated", "LabelCreated", "LabelMoved", "BeaconCreated"]
    assert page["head"] == 4 and page["next_after"] is None
    assert [e["seq"] for e in client.get("/v1/events", params={"stream_id": chair["id"]}).json()["events"]] == [1, 3]
    assert [e["seq"] for e in client.get("/v1/events", params={"actor": "ada"}).json()["events"]] == [2]
    by_type = client.get("/v1/events", params=[("type", "LabelMoved"), ("type", "BeaconCreated")]).json()
    assert [e["seq"] for e in by_type["events"]] == [3, 4]
    p1 = client.get("/v1/events", params={"limit": 3}).json()
    assert [e["seq"] for e in p1["events"]] == [1, 2, 3] and p1["next_after"] == 3
    p2 = client.get("/v1/events", params={"after": p1["next_after"], "limit": 3}).json()
    assert [e["seq"] for e in p2["events"]] == [4] and p2["next_after"] is None

    ev = client.get("/v1/events/4").json()
    assert ev["stream_id"] == b["id"] and ev["stream_type"] == "beacon" and ev["version"] == 1
    assert ev["payload"]["label_id"] == chair["id"] and ev["schema_version"] == 2
    meta = ev["metadata"]
    assert meta["actor"] == {"name": "hololens-1", "role": "headset"} and meta["recorded_at"].endswith("Z")
    assert meta["correlation_id"] and meta["undoes"] is None
    assert_problem(client.get("/v1/events/99"), 404)


def test_correlation_id_from_the_client_is_recorded(client):
    client.post("/v1/labels", json=CHAIR, headers={"X-Correlation-ID": "voice-cmd-42"})
    assert client.get("/v1/events").json()["events"][0]["metadata"]["correlation_id"] == "voice-cmd-42"


def read_sse(url: str, token: str, n: int, headers=None, params=None, timeout=10.0) -> list:
    """The first ``n`` messages of the stream, through a real HTTP connection."""
    out = []
    with httpx.Client(base_url=url, headers=bearer(token), timeout=timeout) as c:
        with connect_sse(c, "GET", "/v1/events/stream", headers=headers or {}, params=params) as source:
            assert source.response.headers["content-type"].startswith("text/event-stream")
            for sse in source.iter_sse():
                out.append(sse)
                if len(out) == n:
                    break
    return out


def test_event_stream_replays_then_follows_live_and_resumes_with_last_event_id(server, tokens):
    with httpx.Client(base_url=server.url, headers=bearer(tokens.headset)) as c:
        for i in range(3):
            c.post("/v1/beacons", json={"position": at(i, 0), "rotation": IDENTITY})

        def write_later():
            time.sleep(0.5)
            c.post("/v1/labels", json=CHAIR)

        threading.Thread(target=write_later).start()
        started = time.monotonic()
        msgs = read_sse(server.url, tokens.viewer, 4)
        assert [m.id for m in msgs] == ["1", "2", "3", "4"]
        assert [m.event for m in msgs] == ["BeaconCreated"] * 3 + ["LabelCreated"]
        live = json.loads(msgs[3].data)
        assert live["seq"] == 4 and live["payload"]["name"] == "chair"
        assert time.monotonic() - started < 5  # the live event was pushed, not found by a slow poll

        c.post("/v1/labels", json=TISSUE_BOX)
        resumed = read_sse(server.url, tokens.daemon, 2, headers={"Last-Event-ID": "3"})
        assert [m.id for m in resumed] == ["4", "5"]
        by_param = read_sse(server.url, tokens.daemon, 1, params={"after": 4})
        assert [m.id for m in by_param] == ["5"]


def test_event_stream_sees_writes_made_by_another_process(server, tokens):
    """The CLI writes straight to the file: the stream must still deliver it."""
    import subprocess
    import sys

    from tests.support.corpus import REPO, SRC

    def seed_later():
        time.sleep(0.5)
        subprocess.run(
            [
                sys.executable,
                "-c",
                f"from mrpos.backend.demo import seed_room; from pathlib import Path; "
                f"seed_room(Path({str(server.db)!r}), Path({str(SRC / 'backend' / 'data' / 'demo-room.json')!r}))",
            ],
            cwd=REPO,
            check=True,
        )

    threading.Thread(target=seed_later).start()
    msgs = read_sse(server.url, tokens.viewer, 6)
    assert {json.loads(m.data)["payload"]["name"] for m in msgs} == {
        "tissue box",
        "chair",
        "water bottle",
        "coffee machine",
        "flower pot",
        "television",
    }
    assert all(json.loads(m.data)["metadata"]["actor"]["name"] == "mrpos-demo" for m in msgs)


def test_a_revoked_tokens_open_stream_ends_within_a_second(server, tokens):
    """`mrpos token revoke` writes to the database from another process; the stream must notice."""
    from mrpos.backend.store.engine import make_engine
    from mrpos.backend.store.tokens import TokenRepository

    ended = threading.Event()

    def follow():
        with httpx.Client(base_url=server.url, headers=bearer(tokens.viewer), timeout=30) as c:
            with connect_sse(c, "GET", "/v1/events/stream") as source:
                for _ in source.iter_sse():
                    pass
        ended.set()

    threading.Thread(target=follow, daemon=True).start()
    time.sleep(1.0)  # the stream is open and idle
    assert not ended.is_set()
    repo = TokenRepository(make_engine(server.db))
    repo.revoke("wall-display")
    revoked = time.monotonic()
    assert ended.wait(5), "the revoked token's stream stayed open"
    assert time.monotonic() - revoked < 1.5
    repo.engine.dispose()
    with httpx.Client(base_url=server.url, headers=bearer(tokens.viewer)) as c:
        assert c.get("/v1/events/stream").status_code == 401


def test_an_unknown_event_type_filter_is_refused_not_answered_empty(client):
    # found by schemathesis: any string was taken and answered with no events
    assert_problem(client.get("/v1/events", params={"type": "NoSuchEvent"}), 422)
    assert client.get("/v1/events", params={"type": ["BeaconCreated", "NavigationReplaced"]}).status_code == 200
