"""Schemathesis hooks (SCHEMATHESIS_HOOKS=tests.api.schemathesis_hooks): a refused request must
record nothing. The event head is read before each call and compared after a 4xx.

Each generated write gets a fresh Idempotency-Key, as a client gives each new change its own: a
key names one change, and one reused for another body is refused by design (422, as the IETF
idempotency-key draft says); generators repeat short strings across cases."""

import base64
import copy
import json
import os
import uuid
import zlib
from collections.abc import Callable
from typing import Any

import httpx
import numpy as np
import schemathesis

from mrpos.backend.domain.decisions import clean_name
from mrpos.backend.domain.errors import InvalidInput
from mrpos.backend.domain.questionnaires import (
    EXPERIENCE,
    PER_PARTICIPANT,
    SUS_ITEMS,
    TLX_PAIRS,
    TLX_SUBSCALES,
    Instrument,
)
from mrpos.backend.domain.robots import MAX_CELLS
from mrpos.backend.domain.study import AFTER_A_CONDITION, Step
from tests.support.speechgen import RATE, to_wav

_BASE = os.environ.get("MRPOS_FUZZ_URL", "http://127.0.0.1:8000")
_AUTH = {"Authorization": f"Bearer {os.environ.get('MRPOS_FUZZ_TOKEN', '')}"}
HEADSET = os.environ.get("MRPOS_FUZZ_HEADSET", "headset")  # a live headset token's name, for trials
_before: dict[int, int] = {}


def _head() -> int:
    return httpx.get(f"{_BASE}/v1/events", params={"limit": 1}, headers=_AUTH, timeout=30).json()["head"]


@schemathesis.hook
def before_call(context, case, kwargs):
    if case.headers and "Idempotency-Key" in case.headers:
        case.headers["Idempotency-Key"] = str(uuid.uuid4())
    _repair(case, as_drawn=False)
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


# Requests drawn blind are given what only the state or the content decides. The document states
# every rule a schema can; what is left is state (a label to face must exist; a study's own
# conditions, stages and consent texts; a live headset token; a route's stops) or content (a WAV
# body, the JSON inside a multipart part, a map's cells matching its size, names free of look-alike
# letters). Each request is repaired before it is sent to what a real client would send, and
# positive_data_acceptance then checks that the server takes it.


def _get(path: str) -> Any:
    r = httpx.get(f"{_BASE}{path}", headers=_AUTH, timeout=30)
    return r.json() if r.status_code == 200 else None


def _hash(drawn: Any) -> int:
    return zlib.crc32(repr(drawn).encode())  # str's hash() differs per process: runs would not repeat


def _pick(options: list[Any], drawn: Any) -> Any:
    return options[_hash(drawn) % len(options)] if options else None


def _label_id(case: Any) -> None:
    body = case.body
    if body.get("label_id") is None:
        return
    label = _pick(_get("/v1/labels") or [], body["label_id"])
    body["label_id"] = label["id"] if label else None
    if label is None:
        if body.get("rotation") is None:
            body["rotation"] = {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}  # no label to face: upright
        return
    # a beacon cannot face a label from the label's own floor spot (there is no direction)
    standing = body.get("position") or (_get(f"/v1/beacons/{case.path_parameters.get('beacon_id')}") or {}).get(
        "position"
    )
    at = label["position"]
    if standing and abs(standing["x"] - at["x"]) < 1e-3 and abs(standing["z"] - at["z"]) < 1e-3:
        body["position"] = {**standing, "x": at["x"] + 1.0}


def _plain(name: Any) -> Any:
    """A drawn name as it stands if the name rules take it, else a plain one (the rules on invisible,
    control and look-alike characters are Unicode data no pattern in the document could carry)."""
    if not isinstance(name, str):
        return name
    try:
        clean_name(name)
    except InvalidInput:
        return f"place {_hash(name) % 10**6}"
    return name


def _names(case: Any) -> None:
    if "name" in case.body:
        case.body["name"] = _plain(case.body["name"])
    if isinstance(case.body.get("aliases"), list):
        case.body["aliases"] = [_plain(a) for a in case.body["aliases"]]


def _map(case: Any) -> None:
    width, height = int(case.body.get("width", 1)), int(case.body.get("height", 1))  # 2.0 is an integer too
    height = max(1, min(height, MAX_CELLS // width))
    case.body["height"] = height
    case.body["data"] = base64.b64encode(zlib.compress(bytes(width * height))).decode()


def _audio(case: Any) -> None:
    case.body["audio"] = to_wav(np.zeros(RATE, np.float32))  # a second of silence


def _interaction(case: Any) -> None:
    _audio(case)
    # add (or its dry run) needs nothing else standing: the keyword modes need a beacon to act on
    dry_run = bool(_hash(case.body.get("request")) % 2)
    case.body["request"] = json.dumps({"mode": "add", "pointer": [], "dry_run": dry_run})


def _draft(case: Any) -> None:
    _audio(case)
    case.body["request"] = json.dumps({"mode": "add", "pointer": []})


def _study(case: Any) -> dict[str, Any] | None:
    return _get(f"/v1/studies/{case.path_parameters['study_id']}")


def _order(case: Any) -> None:
    study = _study(case)
    if study is not None and case.body.get("order") is not None:
        case.body["order"] = list(study["conditions"])


def _consent(case: Any) -> None:
    study = _study(case)
    if study is not None:
        case.body["version"] = _pick([c["version"] for c in study["consent"]], case.body["version"])


def _prompt(case: Any) -> None:
    study = _study(case)
    if study is None:
        return
    body = case.body
    body["token_name"] = HEADSET
    for_condition = Step(body["step"]) in AFTER_A_CONDITION | {Step.INSTRUCTIONS}
    body["condition"] = _pick(study["conditions"], body.get("condition")) if for_condition else None
    if body.get("stage") is not None:
        body["stage"] = _pick([s["name"] for s in study["stages"]], body["stage"])


def _trial(case: Any) -> None:
    study = _study(case)
    if study is not None:
        case.body["condition"] = _pick(study["conditions"], case.body["condition"])
        case.body["stage"] = _pick([s["name"] for s in study["stages"]], case.body["stage"])
        case.body["token_name"] = HEADSET


def _sheet(case: Any) -> None:
    # the sheet's answers are checked before the study is looked up: repaired even for a study that
    # is not there (the server answers 404 once the answers hold)
    study = _study(case) or {}
    body = case.body
    conditions = study.get("conditions") or [body.get("condition") or "mrpos"]
    drawn = [a or 0 for a in body.get("answers") or []] + [0] * len(TLX_PAIRS)
    instrument = Instrument(body["instrument"])
    body["condition"] = None if instrument in PER_PARTICIPANT else _pick(conditions, body.get("condition"))
    body["pairs"] = None
    if instrument is not Instrument.OVERALL:
        body["text"] = ""
    if instrument is Instrument.SUS:
        body["answers"] = [1 + abs(a) % 5 for a in drawn[:SUS_ITEMS]]
    elif instrument is Instrument.NASA_TLX:
        body["answers"] = [5 * (abs(a) % 21) for a in drawn[: len(TLX_SUBSCALES)]]
        if study.get("tlx") == "weighted":
            body["pairs"] = [pair[abs(a) % 2] for pair, a in zip(TLX_PAIRS, drawn, strict=False)]
    elif instrument is Instrument.DEMOGRAPHICS:
        age, ros, xr = drawn[:3]
        body["answers"] = [18 + abs(age) % 103, *(EXPERIENCE[abs(e) % len(EXPERIENCE)] for e in (ros, xr))]
    else:
        body["answers"] = [abs(drawn[0]) % len(conditions)]


def _new_study(case: Any) -> None:
    """Names that refer within the body refer to something in it: each stage named once, each consent
    version once, an instruction's condition and stage the study's own; a target's label a live one."""
    body = case.body
    if isinstance(body.get("name"), str) and not body["name"].strip():
        body["name"] = "study"
    stages = body.get("stages") or []
    live = [label["id"] for label in _get("/v1/labels") or []]
    for k, stage in enumerate(stages):
        stage["name"] = f"{stage['name']} {k}"
        for target in stage.get("targets") or []:
            if target.get("label_id") is not None:
                target["label_id"] = _pick(live, target["label_id"])
    for k, text in enumerate(body.get("consent") or []):
        text["version"] = f"{text['version']} {k}"
        if not text["text"].strip():
            text["text"] = "I agree"
    for instruction in body.get("instructions") or []:
        instruction["condition"] = _pick(body.get("conditions") or [], instruction["condition"])
        if instruction.get("stage") is not None:
            instruction["stage"] = _pick([stage["name"] for stage in stages], instruction["stage"])


def _report(case: Any) -> None:
    """A waypoint is a stop of the navigation's own route."""
    if case.body.get("waypoint") is not None:
        navigation = _get(f"/v1/navigations/{case.path_parameters['navigation_id']}")
        if navigation is not None:
            case.body["waypoint"] %= max(1, len(navigation["waypoints"]))


_REPAIRS: dict[tuple[str, str], Callable[[Any], None]] = {
    ("POST", "/v1/beacons"): _label_id,
    ("PATCH", "/v1/beacons/{beacon_id}"): _label_id,
    ("PUT", "/v1/robots/{robot_id}/map"): _map,
    ("POST", "/v1/navigations/{navigation_id}/report"): _report,
    ("POST", "/v1/stt"): _audio,
    ("POST", "/v1/interactions"): _interaction,
    ("POST", "/v1/interactions/drafts"): _draft,
    ("POST", "/v1/labels"): _names,
    ("PATCH", "/v1/labels/{label_id}"): _names,
    ("POST", "/v1/studies"): _new_study,
    ("POST", "/v1/studies/{study_id}/participants"): _order,
    ("POST", "/v1/studies/{study_id}/participants/{code}/consent"): _consent,
    ("POST", "/v1/studies/{study_id}/prompts"): _prompt,
    ("POST", "/v1/studies/{study_id}/trials"): _trial,
    ("POST", "/v1/studies/{study_id}/questionnaires"): _sheet,
}


# Bodies with a file part are repaired as they are drawn: schemathesis revalidates a case that a
# before_call hook changed, and takes any body holding binary data for schema-violating, so a repaired
# WAV would be judged as negative data. These operations are not reached by the stateful phase.
_AS_DRAWN = {("POST", "/v1/stt"), ("POST", "/v1/interactions"), ("POST", "/v1/interactions/drafts")}


def _repair(case: Any, as_drawn: bool) -> None:
    """Before each call, whatever the case was drawn as: the stateful phase calls before_call alone,
    its links change drawn cases, and schemathesis validates a case again after before_call, so a
    repaired case is judged by what is sent (a repair that leaves the schema keeps it negative). As
    drawn (_AS_DRAWN, not validated again there): positive cases only."""
    key = (case.method.upper(), case.operation.path)
    repair = _REPAIRS.get(key)
    if repair is None or (key in _AS_DRAWN) != as_drawn or not isinstance(case.body, dict):
        return
    if as_drawn:
        if case.meta is not None and case.meta.generation.mode.is_positive:
            repair(case)
        return
    try:
        repair(attempt := _Copy(case))
    except (KeyError, TypeError, AttributeError, ValueError, ZeroDivisionError):
        return  # a body the repair cannot read is schema-violating anyway
    case.body = attempt.body


class _Copy:
    """A case's body to repair apart, kept only if the whole repair succeeds."""

    def __init__(self, case: Any):
        self.body = copy.deepcopy(case.body)
        self.path_parameters = case.path_parameters
        self.method, self.operation = case.method, case.operation


@schemathesis.hook
def map_case(context, case):
    _repair(case, as_drawn=True)
    return case
