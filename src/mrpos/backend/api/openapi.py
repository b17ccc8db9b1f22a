"""The OpenAPI document says what errors look like: every status an operation can answer with,
as an RFC 9457 problem (application/problem+json), so that generated clients and schemathesis's
conformance checks agree with the server."""

from __future__ import annotations

from http import HTTPStatus
from typing import Any

from fastapi import FastAPI
from fastapi.openapi.utils import get_openapi

from ..domain import payloads

PROBLEM_SCHEMA = {
    "title": "Problem",
    "type": "object",
    "description": "RFC 9457 problem details; nothing was recorded.",
    "required": ["type", "title", "status", "detail"],
    "properties": {
        "type": {"type": "string", "description": "urn:mrpos:problem:<slug>"},
        "title": {"type": "string"},
        "status": {"type": "integer"},
        "detail": {"type": "string", "description": "what went wrong and what to do, for a person"},
        "instance": {"type": "string"},
        "errors": {
            "type": "array",
            "description": "validation problems: where and what",
            "items": {"type": "object", "properties": {"where": {"type": "string"}, "message": {"type": "string"}}},
        },
    },
    "additionalProperties": True,
}

READ_ERRORS = (400, 401, 403, 404, 422)
WRITE_ERRORS = (400, 401, 403, 404, 408, 409, 412, 413, 415, 422)


def _problem(status: int) -> dict[str, Any]:
    return {
        "description": HTTPStatus(status).phrase,
        "content": {"application/problem+json": {"schema": {"$ref": "#/components/schemas/Problem"}}},
    }


def install(app: FastAPI) -> None:
    def openapi() -> dict[str, Any]:
        if app.openapi_schema:
            return app.openapi_schema
        doc = get_openapi(title=app.title, version=app.version, summary=app.summary, routes=app.routes)
        components = doc.setdefault("components", {}).setdefault("schemas", {})
        components["Problem"] = PROBLEM_SCHEMA
        for name in ("HTTPValidationError", "ValidationError"):  # FastAPI's own 422 shape is never sent
            components.pop(name, None)
        _event_payloads(components)
        for path, operations in doc.get("paths", {}).items():
            for method, op in operations.items():
                for parameter in op.get("parameters", []):
                    _absent_not_null(parameter)
                responses = op.setdefault("responses", {})
                responses.pop("422", None)
                if not path.startswith("/v1"):
                    continue
                for status in READ_ERRORS if method == "get" else WRITE_ERRORS:
                    responses.setdefault(str(status), _problem(status))
                for status, answer in responses.items():  # a route's own 429 or 503: a problem too
                    if status.isdigit() and int(status) >= 400 and "content" not in answer:
                        answer.update({**_problem(int(status)), "description": answer["description"]})
        app.openapi_schema = doc
        return doc

    app.openapi = openapi  # type: ignore[method-assign]


def _absent_not_null(parameter: dict[str, Any]) -> None:
    """An optional header or query parameter is left out, never sent as null: FastAPI writes
    ``Optional[str]`` as "a string or null", and a client (or schemathesis) that sends the text
    'null' gets it read as a value ("If-Match: null" refused as a malformed ETag)."""
    schema = parameter.get("schema", {})
    kinds = schema.get("anyOf")
    if parameter.get("in") not in ("header", "query") or parameter.get("required") or not kinds:
        return
    rest = [k for k in kinds if k != {"type": "null"}]
    if len(rest) == 1 and len(rest) < len(kinds):
        del schema["anyOf"]
        schema.update(rest[0])


def _event_payloads(components: dict[str, Any]) -> None:
    """Each event type's payload, from the classes the server writes and reads them with."""
    schemas, shared = payloads.json_schemas(ref_template="#/components/schemas/{model}")
    clashes = sorted(n for n in shared if n in components and components[n] != shared[n])
    if clashes:  # one name for two shapes: the document would describe one where the API sends the other
        raise RuntimeError(f"event payload schemas reuse API schema names: {', '.join(clashes)}")
    components.update(shared)
    for name, schema in schemas.items():
        components[f"{name}Payload"] = schema
    by_type = ", ".join(f"{t.value}: {cls.__name__}Payload" for t, cls in payloads.PAYLOAD_TYPES.items())
    components["Event"]["properties"]["payload"] = {
        "anyOf": [{"$ref": f"#/components/schemas/{name}Payload"} for name in schemas],
        "description": f"what happened, by the event's type: {by_type}",
    }
