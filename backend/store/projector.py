"""Keeps the projection tables (labels, beacons, navigations, studies, trials) equal to the fold of
the log, in the append's transaction."""

from __future__ import annotations

import json
from collections.abc import Iterable

from pydantic import TypeAdapter
from sqlalchemy import Connection, bindparam, func, select

from ..domain.events import RecordedEvent, StreamType
from ..domain.geometry import Quat, Vec3
from ..domain.payloads import Waypoint
from ..domain.state import (
    BeaconState,
    LabelState,
    NavigationState,
    NavigationStatus,
    State,
    StudyState,
    TrialState,
    World,
    apply,
    name_key,
)
from . import recorder, study_rows
from .audit import audit, audit_from_row
from .schema import beacons, labels, navigations, replace_row, studies, trials

_WAYPOINTS: TypeAdapter[tuple[Waypoint, ...]] = TypeAdapter(tuple[Waypoint, ...])


def label_row(s: LabelState) -> dict:
    return {
        **audit(s),
        "name": s.name,
        "name_key": name_key(s.name),
        "aliases": json.dumps(list(s.aliases)),
        "x": s.position.x,
        "y": s.position.y,
        "z": s.position.z,
    }


def beacon_row(s: BeaconState) -> dict:
    return {
        **audit(s),
        "x": s.position.x,
        "y": s.position.y,
        "z": s.position.z,
        "qx": s.rotation.x,
        "qy": s.rotation.y,
        "qz": s.rotation.z,
        "qw": s.rotation.w,
        "label_id": s.label_id,
    }


def navigation_row(s: NavigationState) -> dict:
    return {
        **audit(s),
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
    }


def navigation_from_row(r) -> NavigationState:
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
        **audit_from_row(r),
    )


def label_from_row(r) -> LabelState:
    return LabelState(
        name=r.name, aliases=tuple(json.loads(r.aliases)), position=Vec3(r.x, r.y, r.z), **audit_from_row(r)
    )


def beacon_from_row(r) -> BeaconState:
    return BeaconState(
        position=Vec3(r.x, r.y, r.z),
        rotation=Quat(r.qx, r.qy, r.qz, r.qw),
        label_id=r.label_id,
        **audit_from_row(r),
    )


_LABEL_BY_ID = select(labels).where(labels.c.id == bindparam("id"))
_BEACON_BY_ID = select(beacons).where(beacons.c.id == bindparam("id"))
_NAVIGATION_BY_ID = select(navigations).where(navigations.c.id == bindparam("id"))


# One row per stream, replaced by each event's new state.
_UPSERT = {
    d: {t.name: replace_row(t, d) for t in (labels, beacons, navigations, studies, trials)}
    for d in ("sqlite", "postgresql")
}


def get_label(conn: Connection, label_id: str) -> LabelState | None:
    r = conn.execute(_LABEL_BY_ID, {"id": label_id}).first()
    return label_from_row(r) if r else None


def get_beacon(conn: Connection, beacon_id: str) -> BeaconState | None:
    r = conn.execute(_BEACON_BY_ID, {"id": beacon_id}).first()
    return beacon_from_row(r) if r else None


def get_navigation(conn: Connection, navigation_id: str) -> NavigationState | None:
    r = conn.execute(_NAVIGATION_BY_ID, {"id": navigation_id}).first()
    return navigation_from_row(r) if r else None


def get_stream(conn: Connection, stream_type: StreamType, stream_id: str) -> State | None:
    getter = {
        StreamType.LABEL: get_label,
        StreamType.BEACON: get_beacon,
        StreamType.NAVIGATION: get_navigation,
        StreamType.STUDY: study_rows.get_study,
        StreamType.TRIAL: study_rows.get_trial,
    }
    state: State | None = getter[stream_type](conn, stream_id)
    return state


_ALL_LABELS = select(labels).order_by(labels.c.created_seq)
_LIVE_LABELS = _ALL_LABELS.where(labels.c.deleted.is_(False))
_ALL_BEACONS = select(beacons).order_by(beacons.c.created_seq)
_LIVE_BEACONS = _ALL_BEACONS.where(beacons.c.deleted.is_(False))


def list_labels(conn: Connection, *, include_deleted: bool = False) -> list[LabelState]:
    return [label_from_row(r) for r in conn.execute(_ALL_LABELS if include_deleted else _LIVE_LABELS)]


def list_beacons(conn: Connection, *, include_deleted: bool = False) -> list[BeaconState]:
    return [beacon_from_row(r) for r in conn.execute(_ALL_BEACONS if include_deleted else _LIVE_BEACONS)]


def list_navigations(
    conn: Connection, *, statuses: list[str] | None = None, robot_id: str | None = None, limit: int = 50
) -> list[NavigationState]:
    """Newest first."""
    q = select(navigations).order_by(navigations.c.created_seq.desc()).limit(limit)
    if statuses:
        q = q.where(navigations.c.status.in_(statuses))
    if robot_id is not None:
        q = q.where(navigations.c.robot_id == robot_id)
    return [navigation_from_row(r) for r in conn.execute(q)]


def latest_navigations(conn: Connection, robot_ids: Iterable[str]) -> dict[str, NavigationState]:
    """Each robot's newest navigation, in one query."""
    ids = list(robot_ids)
    if not ids:
        return {}
    newest = (
        select(func.max(navigations.c.created_seq))
        .where(navigations.c.robot_id.in_(ids))
        .group_by(navigations.c.robot_id)
    )
    rows = conn.execute(select(navigations).where(navigations.c.created_seq.in_(newest)))
    return {r.robot_id: navigation_from_row(r) for r in rows}


def _store(conn: Connection, state: State) -> None:
    upsert = _UPSERT[conn.dialect.name]
    if isinstance(state, LabelState):
        conn.execute(upsert["labels"], label_row(state))
    elif isinstance(state, BeaconState):
        conn.execute(upsert["beacons"], beacon_row(state))
    elif isinstance(state, NavigationState):
        conn.execute(upsert["navigations"], navigation_row(state))
    elif isinstance(state, StudyState):
        conn.execute(upsert["studies"], study_rows.study_row(state))
    elif isinstance(state, TrialState):
        conn.execute(upsert["trials"], study_rows.trial_row(state))


def project(conn: Connection, recorded: Iterable[RecordedEvent]) -> list[State]:
    """Apply freshly recorded events to the projection tables; returns each stream's new state."""
    latest: dict[str, State] = {}
    for ev in recorded:
        before = latest.get(ev.stream_id) or get_stream(conn, ev.stream_type, ev.stream_id)
        latest[ev.stream_id] = apply(before, ev)
    for state in latest.values():
        _store(conn, state)
    return list(latest.values())


def rebuild(conn: Connection) -> World:
    """Replace the projection tables with the fold of the whole log (inside the caller's transaction)."""
    world = World.empty()
    for ev in recorder.iter_all(conn):
        world.apply(ev)
    for table, rows in (
        (labels, [label_row(s) for s in world.labels.values()]),
        (beacons, [beacon_row(s) for s in world.beacons.values()]),
        (navigations, [navigation_row(s) for s in world.navigations.values()]),
        (studies, [study_rows.study_row(s) for s in world.studies.values()]),
        (trials, [study_rows.trial_row(s) for s in world.trials.values()]),
    ):
        conn.execute(table.delete())
        if rows:
            conn.execute(table.insert(), rows)
    return world


def replay(conn: Connection, until: int) -> World:
    """State as it was right after event ``until`` (time travel), folded from the log."""
    world = World.empty()
    for ev in recorder.iter_all(conn, until=until):
        world.apply(ev)
    world.seq = until
    return world
