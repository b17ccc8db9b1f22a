"""HEAD wherever GET: FastAPI's routes take only the methods they declare, so a HEAD health probe
would fall through to the web page's static files and read 404. A HEAD that an API route takes as
GET is answered as that GET would be — status and headers — without the body (RFC 9110 §9.3.2)."""

from __future__ import annotations

from fastapi import FastAPI
from starlette.routing import Match, Mount
from starlette.types import ASGIApp, Message, Receive, Scope, Send

METHODS = ("GET", "POST", "PUT", "PATCH", "DELETE")


def api_methods(app: FastAPI, path: str) -> set[str]:
    """The methods some API route (not the web page's static files) takes on ``path``, asked of
    the routes through Starlette's public ``matches``: how a FastAPI version wraps included routers
    is its own business. A fresh scope: one at hand may have been rewritten by the static mount.

    A path the API names as it is (``/v1/labels/extract``) takes only its own methods, not those of
    a template it also fits (``/v1/labels/{label_id}``, whose id it is not): the OpenAPI document,
    made from the same routes, says which paths are named so."""
    scope = {"type": "http", "path": path, "root_path": "", "headers": [], "query_string": b""}
    methods = {
        method
        for route in app.routes
        if not isinstance(route, Mount)
        for method in METHODS
        if route.matches({**scope, "method": method})[0] is Match.FULL
    }
    named = app.openapi().get("paths", {}).get(path)
    if named is not None:
        methods &= {m.upper() for m in named}
    return methods


class HeadAsGet:
    def __init__(self, app: ASGIApp, routes: FastAPI):
        self.app, self.routes = app, routes  # routes: the FastAPI app, asked for its routes per request

    def _api_get(self, scope: Scope) -> bool:
        return "GET" in api_methods(self.routes, scope["path"])

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http" or scope["method"] != "HEAD" or not self._api_get(scope):
            await self.app(scope, receive, send)
            return

        async def headers_only(message: Message) -> None:
            if message["type"] == "http.response.body":
                if not message.get("more_body", False):
                    await send({"type": "http.response.body", "body": b"", "more_body": False})
                return
            await send(message)

        await self.app({**scope, "method": "GET"}, receive, headers_only)
