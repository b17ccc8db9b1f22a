"""Headers on every answer — the API's, its problems', the page's files' — and the page's caching:
hashed assets immutable, everything else revalidated."""

from fastapi.testclient import TestClient

from mrpos.backend.api import create_app
from mrpos.backend.settings import Settings
from tests.support.server import bearer

SECURITY = {
    "x-content-type-options": "nosniff",
    "content-security-policy": "frame-ancestors 'none'",
    "x-frame-options": "DENY",
    "referrer-policy": "no-referrer",
}


def test_every_kind_of_answer_carries_the_security_headers(client, tokens):
    answers = [
        client.get("/v1/labels"),
        client.get("/v1/labels", headers={"Authorization": "Bearer nope"}),  # 401 problem
        client.get("/v1/nothing-here"),  # 404 problem
        client.delete("/v1/state"),  # 405 problem
        client.post("/v1/labels", content=b"{" * 10, headers={"Content-Type": "application/json"}),  # 400
        client.get("/healthz"),
        client.head("/healthz"),
        client.get("/openapi.json"),
        client.get("/v1/robots", headers=bearer(tokens.viewer)),
    ]
    for r in answers:
        for name, value in SECURITY.items():
            assert r.headers.get(name) == value, (r.request.method, r.request.url.path, r.status_code, name)


def test_the_page_is_revalidated_and_its_hashed_assets_are_immutable(db_path, tmp_path):
    web = tmp_path / "dist"
    (web / "assets").mkdir(parents=True)
    (web / "index.html").write_text("<!doctype html><title>MRPoS</title>")
    (web / "assets" / "index-AbC123.js").write_text("console.log(1)")
    (web / "capture-worklet.js").write_text("// worklet")
    with TestClient(create_app(Settings(db=db_path, web_dir=web, preload_models=False))) as c:
        page = c.get("/")
        assert page.status_code == 200 and page.headers["cache-control"] == "no-cache"
        assert page.headers["x-content-type-options"] == "nosniff"
        assert c.get("/capture-worklet.js").headers["cache-control"] == "no-cache"
        asset = c.get("/assets/index-AbC123.js")
        assert asset.headers["cache-control"] == "public, max-age=31536000, immutable"
        again = c.get("/", headers={"If-None-Match": page.headers["etag"]})
        assert again.status_code == 304 and again.headers["cache-control"] == "no-cache"
        assert c.head("/").status_code == 200
