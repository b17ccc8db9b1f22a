"""Upcasters: old payload versions are rewritten to the current shape when read, never on disk.

Worked example: BeaconCreated v1 is what the paper's prototype stored, a floor position as a list
and a heading in degrees. v2 stores the full pose (position object + unit quaternion), which is
what the headset and the robot daemon consume.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from .events import CURRENT_SCHEMA
from .geometry import yaw_quat

Payload = dict[str, Any]


def _beacon_created_v1_to_v2(p: Payload) -> Payload:
    x, y, z = (float(c) for c in p["position"])
    return {
        "position": {"x": x, "y": y, "z": z},
        "rotation": yaw_quat(math.radians(float(p.get("yaw_deg", 0.0)))).as_dict(),
        "label_id": p.get("label_id"),
    }


def _command_heard_v1_to_v2(p: Payload) -> Payload:
    """v2's timing says what a draft did ahead of the voice's end (ahead_s); v1 had no drafts."""
    timing = p.get("timing")
    return p if timing is None else {**p, "timing": {**timing, "ahead_s": 0.0}}


# (event type, from version) -> function giving the payload at from version + 1
UPCASTERS: dict[tuple[str, int], Callable[[Payload], Payload]] = {
    ("BeaconCreated", 1): _beacon_created_v1_to_v2,
    ("CommandHeard", 1): _command_heard_v1_to_v2,
}


def upcast(event_type: str, schema_version: int, payload: Payload) -> tuple[int, Payload]:
    """Bring ``payload`` up to the current schema of ``event_type``; returns (version, payload)."""
    target = CURRENT_SCHEMA[event_type]
    while schema_version < target:
        step = UPCASTERS.get((event_type, schema_version))
        if step is None:
            raise LookupError(f"no upcaster for {event_type} v{schema_version}")
        payload = step(payload)
        schema_version += 1
    return schema_version, payload
