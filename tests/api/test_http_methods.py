"""HTTP details across every path of the OpenAPI document: a method a path does not take is a 405
whose Allow lists exactly the methods it does take; HEAD is answered wherever GET is, with GET's
status and headers and no body; a path nothing answers is a 404, whatever the method."""

import pytest

from tests.api.helpers import assert_problem
from tests.support.server import bearer

METHODS = {"get", "post", "put", "patch", "delete"}


def concrete(path: str) -> str:
    """A path template with each parameter filled in: ids are UUIDs (a route takes only those, so
    that an action such as /v1/labels/extract is never read as a label's id), seq a number."""
    import re

    filled = {"{seq}": "1", "{robot_id}": "a1", "{code}": "a1"}
    return re.sub(r"\{[^}]+\}", lambda m: filled.get(m.group(0), "3f2b9d0e-5c1a-4e8b-9f00-0123456789ab"), path)


def paths(client) -> dict[str, set[str]]:
    doc = client.get("/openapi.json").json()
    return {p: {m for m in ops if m in METHODS} for p, ops in doc["paths"].items()}


def test_every_path_answers_405_with_its_real_allow(client, tokens):

    found = paths(client)
    assert len(found) > 20
    for path, own in found.items():
        allow = {m.upper() for m in own} | ({"HEAD"} if "get" in own else set())
        for method in METHODS - own:  # PATCH /v1/labels/extract too: no label's id, so 405
            r = client.request(method.upper(), concrete(path), headers=bearer(tokens.admin))
            problem = assert_problem(r, 405)
            assert set(r.headers["allow"].split(", ")) == allow, (method, path)
            assert problem["detail"].endswith(", ".join(sorted(allow))), problem


def test_head_is_answered_wherever_get_is(client, tokens):
    assert client.head("/healthz").status_code == 200  # a HEAD probe sees the server up, token or not
    for path, declared in paths(client).items():
        if "get" not in declared or "{" in path or path.endswith("/stream"):
            continue
        get = client.get(path, headers=bearer(tokens.admin))
        head = client.head(path, headers=bearer(tokens.admin))
        assert head.status_code == get.status_code, path
        assert head.content == b"" and head.headers.get("content-type") == get.headers.get("content-type"), path


@pytest.mark.parametrize("method", ["GET", "POST", "PUT", "DELETE"])
def test_a_path_nothing_answers_is_404_whatever_the_method(client, method):
    assert "no /v1/nothing-here" in assert_problem(client.request(method, "/v1/nothing-here"), 404)["detail"]
