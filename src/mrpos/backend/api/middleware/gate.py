"""Decides on a request that carries a body before a byte of the body is read: refused when its
bearer token is missing or unknown (an 8 MB upload without a token costs a header parse, not 8 MB
of memory held for as long as its sender likes), and for a spoken command, when its token already
has as many in progress as it may."""

from __future__ import annotations

import logging
import re
from urllib.parse import parse_qsl, unquote_to_bytes

from fastapi.security.utils import get_authorization_scheme_param
from starlette.datastructures import Headers
from starlette.types import ASGIApp, Receive, Scope, Send

from ...store.tokens import TokenRepository
from ..deps import identify
from ..problems import Problem, refuse
from ..turns import SpeechTurns

BODY_METHODS = frozenset({"POST", "PUT", "PATCH", "DELETE"})
# Query parameters people put tokens in. A token in a URL lands in access logs, proxies' logs and
# browser histories: the API takes it only in the Authorization header, and refuses it here.
TOKEN_PARAMETERS = frozenset({"token", "access_token", "bearer", "auth", "authorization", "api_key", "apikey"})
SECRET = re.compile(rb"mrpos_[A-Za-z0-9_-]+")
TOKEN_IN_URL = Problem(
    400,
    "token-in-url",
    "send the token as Authorization: Bearer <token>, never in the URL, where logs and histories "
    "keep it; this one has been seen in a URL, so revoke it (mrpos token revoke NAME) and make another",
)


def bearer_token(headers: Headers) -> str | None:
    scheme, token = get_authorization_scheme_param(headers.get("authorization"))
    return token if scheme.lower() == "bearer" and token else None


def _token_in_url(scope: Scope) -> bool:
    query: bytes = scope.get("query_string", b"")
    if not query:
        return False
    if SECRET.search(unquote_to_bytes(query)):
        return True
    return any(key.lower() in TOKEN_PARAMETERS for key, _ in parse_qsl(query.decode("latin-1"), keep_blank_values=True))


class TokenGate:
    """Every API route that takes a body also takes a token, so an unknown token there is a 401
    whatever the route; which role may do what is still the routes' own check."""

    def __init__(
        self,
        app: ASGIApp,
        tokens: TokenRepository,
        turns: SpeechTurns,
        speech_paths: frozenset[str],
        prefix: str = "/v1/",
    ):
        self.app, self.tokens, self.prefix = app, tokens, prefix
        self.turns, self.speech_paths = turns, speech_paths

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http" and _token_in_url(scope):
            await refuse(scope, receive, send, TOKEN_IN_URL)
            return
        if scope["type"] != "http" or scope["method"] not in BODY_METHODS or not scope["path"].startswith(self.prefix):
            await self.app(scope, receive, send)
            return
        give_back = None
        try:
            actor = identify(self.tokens, bearer_token(Headers(scope=scope)))
            if scope["path"] in self.speech_paths:
                give_back = self.turns.admit(actor.name)
        except Problem as refused:
            await refuse(scope, receive, send, refused)
            return
        try:
            await self.app(scope, receive, send)
        finally:
            if give_back is not None:
                give_back()


def redact(text: str) -> str:
    """``text`` (a logged URL) with every token, and every token-like parameter's value, blanked."""
    text = SECRET.sub(b"[redacted]", text.encode("utf-8", "surrogateescape")).decode("utf-8", "surrogateescape")
    return _PARAMETER_VALUE.sub(lambda m: f"{m.group(1)}=[redacted]", text)


_PARAMETER_VALUE = re.compile(r"(?i)\b(" + "|".join(sorted(TOKEN_PARAMETERS)) + r")=[^&\s\"]*")


class RedactTokens(logging.Filter):
    """On uvicorn's access log: a URL somebody put a token in is logged without it."""

    def filter(self, record: logging.LogRecord) -> bool:
        if isinstance(record.args, tuple):
            record.args = tuple(redact(a) if isinstance(a, str) else a for a in record.args)
        return True
