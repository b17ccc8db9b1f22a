"""Each projection row as written from a stream's state, and each state as read back from its row."""

from __future__ import annotations

import json
from typing import Any

from pydantic import TypeAdapter
from sqlalchemy import Row

from ..domain.geometry import Quat, Vec3
from ..domain.payloads import Waypoint
from ..domain.state import AUDIT_FIELDS, BeaconState, LabelState, NavigationState, NavigationStatus, audit_of, name_key

_WAYPOINTS: TypeAdapter[tuple[Waypoint, ...]] = TypeAdapter(tuple[Waypoint, ...])

# a row as SQLAlchemy reads it: its columns by name, typed by the table, not here
DbRow = Row[*tuple[Any, ...]]


def audit_from_row(r: DbRow) -> dict[str, Any]:
    return {f: bool(r.deleted) if f == "deleted" else getattr(r, f) for f in AUDIT_FIELDS}


def label_row(s: LabelState) -> dict[str, Any]:
    return {
        **audit_of(s),
        "name": s.name,
        "name_key": name_key(s.name),
        "aliases": json.dumps(list(s.aliases)),
        "x": s.position.x,
        "y": s.position.y,
        "z": s.position.z,
    }


def beacon_row(s: BeaconState) -> dict[str, Any]:
    return {
        **audit_of(s),
        "x": s.position.x,
        "y": s.position.y,
        "z": s.position.z,
        "qx": s.rotation.x,
        "qy": s.rotation.y,
        "qz": s.rotation.z,
        "qw": s.rotation.w,
        "label_id": s.label_id,
    }


def navigation_row(s: NavigationState) -> dict[str, Any]:
    return {
        **audit_of(s),
        "beacon_id": s.beacon_id,
        "robot_id": s.robot_id,
        "x": s.goal_position.x,
        "y": s.goal_position.y,
        "z": s.goal_position.z,
        "qx": s.goal_rotation.x,
        "qy": s.goal_rotation.y,
        "qz": s.goal_rotation.z,
        "qw": s.goal_rotation.w,
        "status": s.status,
        "cancel_requested": s.cancel_requested,
        "feedback": json.dumps(s.feedback) if s.feedback is not None else None,
        "error_code": s.error_code,
        "error_msg": s.error_msg,
        "waypoints": _WAYPOINTS.dump_json(s.waypoints).decode() if s.waypoints else None,
        "chosen": s.chosen,
    }


def navigation_from_row(r: DbRow) -> NavigationState:
    return NavigationState(
        beacon_id=r.beacon_id,
        robot_id=r.robot_id,
        goal_position=Vec3(r.x, r.y, r.z),
        goal_rotation=Quat(r.qx, r.qy, r.qz, r.qw),
        status=NavigationStatus(r.status),
        cancel_requested=bool(r.cancel_requested),
        feedback=json.loads(r.feedback) if r.feedback is not None else None,
        error_code=r.error_code,
        error_msg=r.error_msg,
        waypoints=_WAYPOINTS.validate_json(r.waypoints) if r.waypoints else (),
        chosen=r.chosen,
        **audit_from_row(r),
    )


def label_from_row(r: DbRow) -> LabelState:
    return LabelState(
        name=r.name, aliases=tuple(json.loads(r.aliases)), position=Vec3(r.x, r.y, r.z), **audit_from_row(r)
    )


def beacon_from_row(r: DbRow) -> BeaconState:
    return BeaconState(
        position=Vec3(r.x, r.y, r.z),
        rotation=Quat(r.qx, r.qy, r.qz, r.qw),
        label_id=r.label_id,
        **audit_from_row(r),
    )
