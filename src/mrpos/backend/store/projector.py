"""Keeps the projection tables (labels, beacons, navigations, studies, trials) equal to the fold of
the log, in the append's transaction; rebuilds them from the whole log; replays it for time travel."""

from __future__ import annotations

from collections.abc import Iterable

from sqlalchemy import Connection

from ..domain.events import RecordedEvent
from ..domain.state import BeaconState, LabelState, NavigationState, State, StudyState, TrialState, World, apply
from . import recorder, study_rows
from .queries import get_stream
from .rows import beacon_row, label_row, navigation_row
from .schema import beacons, labels, navigations, replace_row, studies, trials

# One row per stream, replaced by each event's new state.
_UPSERT = {
    d: {t.name: replace_row(t, d) for t in (labels, beacons, navigations, studies, trials)}
    for d in ("sqlite", "postgresql")
}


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
