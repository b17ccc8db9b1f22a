"""Schemathesis hooks (SCHEMATHESIS_HOOKS=tests.api.schemathesis_hooks): a refused request must
record nothing. The event head is read before each call and compared after a 4xx.

Each generated write gets a fresh Idempotency-Key, as a client gives each new change its own: a
key names one change, and one reused for another body is refused by design (422, as the IETF
idempotency-key draft says); generators repeat short strings across cases."""

import os
import uuid

import httpx
import schemathesis

_BASE = os.environ.get("MRPOS_FUZZ_URL", "http://127.0.0.1:8000")
_AUTH = {"Authorization": f"Bearer {os.environ.get('MRPOS_FUZZ_TOKEN', '')}"}
_before: dict[int, int] = {}


def _head() -> int:
    return httpx.get(f"{_BASE}/v1/events", params={"limit": 1}, headers=_AUTH, timeout=30).json()["head"]


@schemathesis.hook
def before_call(context, case, kwargs):
    if case.headers and "Idempotency-Key" in case.headers:
        case.headers["Idempotency-Key"] = str(uuid.uuid4())
    _before[id(case)] = _head()


@schemathesis.check
def refused_requests_record_nothing(ctx, response, case):
    before = _before.pop(id(case), None)
    if before is None or not 400 <= response.status_code < 500:
        return None
    after = _head()
    if after != before:
        raise AssertionError(f"a {response.status_code} answer recorded events {before + 1}..{after}")
    return None
