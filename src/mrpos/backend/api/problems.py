"""RFC 9457 problem details for every error the API returns."""

from __future__ import annotations

import logging
from http import HTTPStatus
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.types import Receive, Scope, Send

from ..domain import errors
from .middleware.head import api_methods

PROBLEM_JSON = "application/problem+json"
log = logging.getLogger("mrpos.api")


class Problem(Exception):
    """Raise to answer with a problem document (status, a slug for ``type``, a human ``detail``)."""

    def __init__(self, status: int, slug: str, detail: str, headers: dict[str, str] | None = None, **extra: Any):
        super().__init__(detail)
        self.status, self.slug, self.detail, self.headers, self.extra = status, slug, detail, headers, extra


def problem_body(status: int, slug: str, detail: str, *, instance: str | None = None, **extra: Any) -> dict[str, Any]:
    body: dict[str, Any] = {
        "type": f"urn:mrpos:problem:{slug}",
        "title": HTTPStatus(status).phrase,
        "status": status,
        "detail": detail,
    }
    if instance:
        body["instance"] = instance
    body.update(extra)
    return body


def problem_response(
    status: int,
    slug: str,
    detail: str,
    *,
    instance: str | None = None,
    headers: dict[str, str] | None = None,
    **extra: Any,
) -> JSONResponse:
    body = problem_body(status, slug, detail, instance=instance, **extra)
    return JSONResponse(body, status_code=status, media_type=PROBLEM_JSON, headers=headers)


async def refuse(scope: Scope, receive: Receive, send: Send, problem: Problem) -> None:
    """Answers ``problem`` from a middleware, before any route has run, and closes the connection:
    the request's body is left unread and must not be parsed as the next request."""
    headers = {**(problem.headers or {}), "Connection": "close"}
    answer = problem_response(problem.status, problem.slug, problem.detail, instance=scope["path"], headers=headers)
    await answer(scope, receive, send)


_DOMAIN_STATUS: list[tuple[type[errors.DomainError], int, str]] = [
    (errors.VersionMismatch, 412, "version-mismatch"),
    (errors.ConcurrencyError, 409, "concurrent-change"),
    (errors.Conflict, 409, "conflict"),
    (errors.NotFound, 404, "not-found"),
    (errors.Forbidden, 403, "forbidden"),
    (errors.InvalidInput, 422, "invalid-input"),
]


def _allowed_methods(request: Request) -> list[str]:
    """Every method some API route takes on this path, HEAD wherever GET; a path only the web
    page's static files answer takes GET and HEAD."""
    from starlette.routing import Match, Mount

    path = request.url.path
    methods = api_methods(request.app, path)
    if not methods and not path.startswith("/v1"):
        scope = {"type": "http", "path": path, "root_path": "", "method": "GET", "headers": [], "query_string": b""}
        if any(isinstance(r, Mount) and r.matches(scope)[0] is Match.FULL for r in request.app.routes):
            methods = {"GET"}
    if "GET" in methods:
        methods.add("HEAD")
    return sorted(methods)


def _where(loc: tuple[int | str, ...]) -> str:
    parts = [str(p) for p in loc if p not in ("body",)]
    return ".".join(parts) or "body"


def _whole_body(loc: tuple[int | str, ...]) -> bool:
    """The body itself is not JSON (FastAPI places that at ("body", offset)); a form field holding bad
    JSON is a field with an invalid value instead."""
    return loc[:1] == ("body",) and (len(loc) == 1 or isinstance(loc[1], int))


def install(app: FastAPI) -> None:
    @app.exception_handler(Problem)
    async def _problem(request: Request, exc: Problem) -> JSONResponse:
        return problem_response(
            exc.status, exc.slug, exc.detail, instance=request.url.path, headers=exc.headers, **exc.extra
        )

    @app.exception_handler(errors.DomainError)
    async def _domain(request: Request, exc: errors.DomainError) -> JSONResponse:
        for kind, status, slug in _DOMAIN_STATUS:
            if isinstance(exc, kind):
                # a domain error's extra members never include "headers"
                return problem_response(status, slug, exc.detail, instance=request.url.path, **exc.extra)  # type: ignore[arg-type]
        return problem_response(400, "bad-request", exc.detail, instance=request.url.path)

    @app.exception_handler(RecursionError)
    async def _too_deep(request: Request, exc: RecursionError) -> JSONResponse:
        # json.loads gives up on a body nested thousands deep ('[' * 100000) this way
        return problem_response(
            400, "malformed-json", "the request body is nested too deeply to be read", instance=request.url.path
        )

    @app.exception_handler(RequestValidationError)
    async def _invalid(request: Request, exc: RequestValidationError) -> JSONResponse:
        errs = [{"where": _where(tuple(e.get("loc", ()))), "message": e.get("msg", "")} for e in exc.errors()]
        if any(e.get("type") == "json_invalid" and _whole_body(tuple(e.get("loc", ()))) for e in exc.errors()):
            return problem_response(
                400, "malformed-json", "the request body is not valid JSON", instance=request.url.path, errors=errs
            )
        summary = "; ".join(f"{e['where']}: {e['message']}" for e in errs[:5])
        return problem_response(422, "invalid-request", summary, instance=request.url.path, errors=errs)

    @app.exception_handler(StarletteHTTPException)
    async def _http(request: Request, exc: StarletteHTTPException) -> JSONResponse:
        status, detail = exc.status_code, str(exc.detail)
        headers = getattr(exc, "headers", None)
        generic = detail == HTTPStatus(status).phrase  # Starlette's own 404 or 405, not one of ours
        if status == 405 or (status == 404 and generic and request.url.path.startswith("/v1")):
            # the static files answer what no route matched: a GET on a POST-only API path reads 404
            # there, any POST 405; what the routes themselves take decides which it is
            allowed = _allowed_methods(request)
            status = 405 if allowed and request.method not in allowed else 404 if not allowed else status
        if status == 404 and generic:
            detail = f"there is no {request.url.path} here; the API is listed at /docs"
        if status == 405:
            detail = f"{request.method} is not allowed on {request.url.path}; it takes {', '.join(allowed)}"
            headers = {**(headers or {}), "Allow": ", ".join(allowed)}
        phrase = HTTPStatus(status).phrase
        return problem_response(
            status,
            phrase.lower().replace(" ", "-"),
            detail,
            instance=request.url.path,
            headers=headers,
        )

    @app.exception_handler(Exception)
    async def _crash(request: Request, exc: Exception) -> JSONResponse:
        log.exception("unhandled error on %s %s", request.method, request.url.path)
        return problem_response(500, "internal-error", "the server failed; the change, if any, was not recorded")
