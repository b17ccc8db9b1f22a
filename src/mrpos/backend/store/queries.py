"""The projection tables read: one stream's state by id, lists, and each robot's newest navigation.
The API reads through these directly (a read is not a use case); writes go through services."""

from __future__ import annotations

from collections.abc import Iterable

from sqlalchemy import Connection, bindparam, func, select

from ..domain.events import StreamType
from ..domain.state import BeaconState, LabelState, NavigationState, State
from . import study_rows
from .rows import beacon_from_row, label_from_row, navigation_from_row
from .schema import beacons, labels, navigations

_LABEL_BY_ID = select(labels).where(labels.c.id == bindparam("id"))
_BEACON_BY_ID = select(beacons).where(beacons.c.id == bindparam("id"))
_NAVIGATION_BY_ID = select(navigations).where(navigations.c.id == bindparam("id"))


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
