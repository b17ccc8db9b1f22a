import threading

import httpx

from tests.api.helpers import CHAIR, IDENTITY, assert_problem, at, counts
from tests.support.server import bearer


def test_stale_if_match_is_412_and_changes_nothing(client):
    b = client.post("/v1/beacons", json={"position": at(0, 0), "rotation": IDENTITY})
    etag = b.headers["ETag"]
    bid = b.json()["id"]
    assert (
        client.patch(f"/v1/beacons/{bid}", json={"position": at(1, 0)}, headers={"If-Match": etag}).status_code == 200
    )
    before = counts(client)
    body = assert_problem(
        client.patch(f"/v1/beacons/{bid}", json={"position": at(2, 0)}, headers={"If-Match": etag}), 412
    )
    assert body["expected"] == 1 and body["actual"] == 2
    assert_problem(client.delete(f"/v1/beacons/{bid}", headers={"If-Match": etag}), 412)
    assert counts(client) == before
    assert client.get(f"/v1/beacons/{bid}").json()["position"] == at(1, 0)
    assert client.patch(f"/v1/beacons/{bid}", json={"position": at(3, 0)}, headers={"If-Match": "*"}).status_code == 200


def test_two_headsets_racing_on_one_beacon_exactly_one_wins(server, tokens):
    """Through a real uvicorn server: both read version 1, both write with If-Match: "1"."""
    with httpx.Client(base_url=server.url, headers=bearer(tokens.headset)) as c:
        ids = [c.post("/v1/beacons", json={"position": at(0, i), "rotation": IDENTITY}).json()["id"] for i in range(10)]
    for bid in ids:
        barrier = threading.Barrier(2)
        results: list[int] = []

        def move(token: str, x: float, barrier=barrier, bid=bid, results=results):
            with httpx.Client(base_url=server.url, headers=bearer(token)) as c:
                barrier.wait()
                r = c.patch(f"/v1/beacons/{bid}", json={"position": at(x, 9)}, headers={"If-Match": '"1"'})
                results.append(r.status_code)

        threads = [
            threading.Thread(target=move, args=(t, x)) for t, x in ((tokens.headset, 1), (tokens.other_headset, 2))
        ]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert sorted(results) == [200, 412]
        with httpx.Client(base_url=server.url, headers=bearer(tokens.viewer)) as c:
            assert c.get(f"/v1/beacons/{bid}").json()["version"] == 2
            assert len(c.get("/v1/events", params={"stream_id": bid}).json()["events"]) == 2


def test_retry_with_idempotency_key_returns_the_first_answer_without_a_second_event(client):
    key = {"Idempotency-Key": "add-beacon-7f3a"}
    first = client.post("/v1/beacons", json={"position": at(1, 2), "rotation": IDENTITY}, headers=key)
    before = counts(client)
    again = client.post("/v1/beacons", json={"position": at(1, 2), "rotation": IDENTITY}, headers=key)
    assert again.status_code == first.status_code == 201
    assert again.json() == first.json() and again.headers["ETag"] == first.headers["ETag"]
    assert again.headers["Idempotent-Replayed"] == "true"
    assert counts(client) == before
    [ev] = client.get("/v1/events").json()["events"]
    assert ev["metadata"]["idempotency_key"] == "add-beacon-7f3a"

    # the first answer stands even after later changes: a retried DELETE does not turn into a 404
    bid = first.json()["id"]
    d1 = client.delete(f"/v1/beacons/{bid}", headers={"Idempotency-Key": "del-1"})
    d2 = client.delete(f"/v1/beacons/{bid}", headers={"Idempotency-Key": "del-1"})
    assert d1.status_code == d2.status_code == 200 and d1.json() == d2.json()


def test_idempotency_key_reused_for_another_request_is_refused(client):
    key = {"Idempotency-Key": "k"}
    client.post("/v1/labels", json=CHAIR, headers=key)
    before = counts(client)
    body = assert_problem(client.post("/v1/labels", json={**CHAIR, "name": "sofa"}, headers=key), 422)
    assert "Idempotency-Key" in body["detail"]
    assert counts(client) == before


def test_idempotency_keys_are_per_token(client, tokens):
    key = {"Idempotency-Key": "same"}
    a = client.post("/v1/labels", json=CHAIR, headers=key)
    b = client.post("/v1/labels", json={**CHAIR, "name": "sofa"}, headers={**key, **bearer(tokens.other_headset)})
    assert a.status_code == b.status_code == 201 and a.json()["id"] != b.json()["id"]


def test_a_failed_write_stores_no_answer_so_a_fixed_retry_goes_through(client):
    key = {"Idempotency-Key": "retry-me"}
    client.post("/v1/labels", json=CHAIR)
    assert_problem(client.post("/v1/labels", json=CHAIR, headers=key), 409)
    client.patch(f"/v1/labels/{client.get('/v1/labels').json()[0]['id']}", json={"name": "old chair"})
    assert client.post("/v1/labels", json=CHAIR, headers=key).status_code == 201


def test_a_write_that_finds_the_lock_taken_waits_off_the_event_loop(server, tokens, db_path):
    """Writes run on the event loop only when SQLite's lock is free; when another program holds
    it, the write waits in a worker thread and reads are answered meanwhile."""
    import sqlite3
    import time

    with httpx.Client(base_url=server.url, headers=bearer(tokens.headset), timeout=30) as c:
        bid = c.post("/v1/beacons", json={"position": at(0, 0), "rotation": IDENTITY}).json()["id"]
        other = sqlite3.connect(db_path, isolation_level=None)
        other.execute("BEGIN IMMEDIATE")  # e.g. `mrpos db` tools on the same file
        answers: list[httpx.Response] = []
        try:
            writer = threading.Thread(
                target=lambda: answers.append(c.patch(f"/v1/beacons/{bid}", json={"position": at(1, 0)}))
            )
            writer.start()
            time.sleep(0.3)
            assert not answers, "the write went through while another program held the lock"
            t0 = time.monotonic()
            assert c.get("/v1/state").status_code == 200
            assert time.monotonic() - t0 < 0.5, "a read waited for the blocked write"
        finally:
            other.execute("COMMIT")
            other.close()
        writer.join(10)
        assert [r.status_code for r in answers] == [200]
        assert c.get(f"/v1/beacons/{bid}").json()["position"] == at(1, 0)
