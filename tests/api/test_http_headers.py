"""Headers on every answer — the API's, its problems', the page's files' — and the page's caching:
hashed assets immutable, everything else revalidated."""

import base64
import hashlib
import re

import httpx
from fastapi.testclient import TestClient

from mrpos.backend.api import create_app
from mrpos.backend.api.middleware.headers import API_POLICY, PAGE_POLICY
from mrpos.backend.settings import Settings
from tests.support.server import bearer, start_server, stop_server

SECURITY = {
    "x-content-type-options": "nosniff",
    "content-security-policy": API_POLICY,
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
        assert page.headers["content-security-policy"] == PAGE_POLICY
        assert "script-src 'self';" in PAGE_POLICY and "unsafe" not in PAGE_POLICY
        assert page.headers["x-content-type-options"] == "nosniff"
        assert c.get("/capture-worklet.js").headers["cache-control"] == "no-cache"
        asset = c.get("/assets/index-AbC123.js")
        assert asset.headers["cache-control"] == "public, max-age=31536000, immutable"
        again = c.get("/", headers={"If-None-Match": page.headers["etag"]})
        assert again.status_code == 304 and again.headers["cache-control"] == "no-cache"
        assert c.head("/").status_code == 200


def test_the_api_docs_come_from_this_server_and_name_their_one_inline_script(client):
    """/docs and /redoc load nothing from another origin (they work offline) and their policy
    allows exactly the inline script each page has."""
    for page in ("/docs", "/redoc"):
        r = client.get(page)
        assert r.status_code == 200 and r.headers["content-type"].startswith("text/html")
        urls = re.findall(r'(?:src|href)="([^"]+)"', r.text)
        assert urls and all(u.startswith("/") and not u.startswith("//") for u in urls), urls
        for url in urls:
            asset = client.get(url)
            assert asset.status_code == 200 and len(asset.content) > 1000, url
        policy = r.headers["content-security-policy"]
        for script in re.findall(r"<script>(.*?)</script>", r.text, re.S):
            digest = base64.b64encode(hashlib.sha256(script.encode()).digest()).decode()
            assert f"'sha256-{digest}'" in policy
        assert "frame-ancestors 'none'" in policy and "http" not in policy


def test_a_token_in_a_url_is_refused_and_never_logged(db_path, tokens, tmp_path):
    log = tmp_path / "serve.log"
    srv = start_server(db_path, extra_env={"MRPOS_PRELOAD_MODELS": "false"}, log_file=log, log_level="info")
    try:
        for method, url in (
            ("GET", f"/v1/labels?token={tokens.headset}"),
            ("GET", f"/v1/events/stream?access_token={tokens.viewer}"),
            ("POST", f"/v1/beacons?x=1&key={tokens.admin}"),  # a token under any name
            ("GET", f"/?token={tokens.headset}"),
        ):
            r = httpx.request(method, srv.url + url, json={})
            assert r.status_code == 400 and r.json()["type"] == "urn:mrpos:problem:token-in-url", (url, r.text)
            assert "revoke it" in r.json()["detail"]
        assert httpx.get(f"{srv.url}/v1/labels?limit=5", headers=bearer(tokens.viewer)).status_code in (200, 422)
    finally:
        stop_server(srv)
    text = log.read_text()
    assert "GET /v1/labels?token=[redacted]" in text, text[-2000:]
    for token in (tokens.headset, tokens.viewer, tokens.admin):
        assert token not in text
