"""The browser client (clients/web, built by ops/setup.sh) served at /, beside /v1 and /docs."""

from __future__ import annotations

from pathlib import Path

from fastapi import FastAPI
from fastapi.responses import HTMLResponse
from fastapi.staticfiles import StaticFiles
from starlette.responses import Response
from starlette.types import Scope

from .middleware.headers import PAGE_POLICY


class PageFiles(StaticFiles):
    """The page's files with caching a browser can trust: Vite names each asset by its content's
    hash, so an asset never changes (immutable); everything else — index.html, the worklet, the
    marker — is revalidated on every load, so a new build is seen at once."""

    async def get_response(self, path: str, scope: Scope) -> Response:
        response = await super().get_response(path, scope)
        if response.status_code == 200 or response.status_code == 304:
            hashed = path.startswith("assets/")
            response.headers["Cache-Control"] = "public, max-age=31536000, immutable" if hashed else "no-cache"
        response.headers["Content-Security-Policy"] = PAGE_POLICY
        return response


NOT_BUILT = """<!doctype html><title>MRPoS</title><h1>MRPoS</h1>
<p>The browser client is not built here. In a clone of the repository run <code>bash ops/setup.sh</code>
(it runs <code>npm ci &amp;&amp; npm run build</code> in <code>clients/web</code>); with mrpos installed from
a wheel, point <code>MRPOS_WEB_DIR</code> at a built <code>clients/web/dist</code>. Then reload.
The API is at <a href="/docs">/docs</a>.</p>"""


def install(app: FastAPI, folder: Path) -> None:
    if (folder / "index.html").is_file():
        app.mount("/", PageFiles(directory=folder, html=True), name="web")
        return

    @app.get("/", include_in_schema=False, response_class=HTMLResponse)
    def not_built() -> str:
        return NOT_BUILT
