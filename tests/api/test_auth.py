import pytest

from mrpos.backend.store.engine import make_engine
from mrpos.backend.store.tokens import TokenRepository
from tests.api.helpers import CHAIR, assert_problem
from tests.support.server import bearer


def test_healthz_needs_no_token(client):
    r = client.get("/healthz", headers={"Authorization": ""})
    assert r.status_code == 200 and r.json()["status"] == "ok"


@pytest.mark.parametrize("header", [None, "Bearer", "Bearer wrong", "Basic dXNlcjpwYXNz"])
def test_missing_or_wrong_token_is_401_with_a_bearer_challenge(client, header):
    # The client sends the headset token by default; replace it (an empty value sends none).
    r = client.get("/v1/labels", headers={"Authorization": header or ""})
    body = assert_problem(r, 401)
    assert r.headers["WWW-Authenticate"] == "Bearer"
    assert "token" in body["detail"] or "Bearer" in body["detail"]


@pytest.mark.parametrize(
    "role, can_read, can_edit",
    [("viewer", True, False), ("headset", True, True), ("daemon", True, False), ("admin", True, True)],
)
def test_roles(client, tokens, role, can_read, can_edit):
    token = {"viewer": tokens.viewer, "headset": tokens.headset, "daemon": tokens.daemon, "admin": tokens.admin}[role]
    h = bearer(token)
    assert client.get("/v1/labels", headers=h).status_code == (200 if can_read else 403)
    assert client.get("/v1/events", headers=h).status_code == 200
    r = client.post("/v1/labels", json=CHAIR, headers=h)
    if can_edit:
        assert r.status_code == 201
        assert client.post("/v1/undo", headers=h).status_code == 200
    else:
        body = assert_problem(r, 403)
        assert role in body["detail"]
        assert_problem(client.post("/v1/undo", headers=h), 403)


def test_revoked_token_is_refused_at_once(client, tokens, db_path):
    assert client.get("/v1/labels").status_code == 200
    TokenRepository(make_engine(db_path)).revoke("hololens-1")
    assert_problem(client.get("/v1/labels"), 401)


def test_actor_of_each_event_is_the_tokens_name_and_role(client, tokens):
    client.post("/v1/labels", json=CHAIR, headers=bearer(tokens.admin))
    [ev] = client.get("/v1/events").json()["events"]
    assert ev["metadata"]["actor"] == {"name": "ada", "role": "admin"}


def test_only_hashes_of_tokens_are_stored(db_path, tokens):
    import sqlite3

    with sqlite3.connect(db_path) as c:
        stored = [r[0] for r in c.execute("SELECT token_hash FROM tokens")]
        dump = "\n".join(c.iterdump())
    assert len(stored) == 5 and all(len(h) == 64 for h in stored)
    assert tokens.headset not in dump and tokens.admin not in dump
