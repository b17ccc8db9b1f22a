"""HEAD wherever GET: FastAPI's routes take only the methods they declare, so a HEAD health probe
would fall through to the web page's static files and read 404. A HEAD that an API route takes as
GET is answered as that GET would be — status and headers — without the body (RFC 9110 §9.3.2)."""

from __future__ import annotations

from starlette.routing import Match, Mount
from starlette.types import ASGIApp, Message, Receive, Scope, Send


class HeadAsGet:
    def __init__(self, app: ASGIApp, routes: object):
        self.app, self.routes = app, routes  # routes: the FastAPI app, asked for its routes per request

    def _api_get(self, scope: Scope) -> bool:
        as_get = {**scope, "method": "GET"}
        return any(
            not isinstance(r, Mount) and r.matches(as_get)[0] is Match.FULL
            for r in self.routes.routes  # type: ignore[attr-defined]
        )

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
