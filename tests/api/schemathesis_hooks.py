"""Schemathesis hooks (SCHEMATHESIS_HOOKS=tests.api.schemathesis_hooks): a refused request must
record nothing. The event head is read before each call and compared after a 4xx."""

import os

import httpx
import schemathesis

_BASE = os.environ.get("MRPOS_FUZZ_URL", "http://127.0.0.1:8000")
_AUTH = {"Authorization": f"Bearer {os.environ.get('MRPOS_FUZZ_TOKEN', '')}"}
_before: dict[int, int] = {}


def _head() -> int:
    return httpx.get(f"{_BASE}/v1/events", params={"limit": 1}, headers=_AUTH, timeout=30).json()["head"]


@schemathesis.hook
def before_call(context, case, kwargs):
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
