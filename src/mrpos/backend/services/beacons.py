"""Beacon use cases."""

from __future__ import annotations

from typing import Any

from ..domain import decisions
from ..domain.decisions import UNSET
from ..domain.errors import InvalidInput, NotFound
from ..domain.geometry import Quat, Vec3
from ..domain.state import BeaconState, LabelState
from ..store import queries
from ..store.event_store import Tx
from . import labels
from .common import for_write, require_free_id, require_live


def get(tx: Tx, beacon_id: str) -> BeaconState:
    return require_live(queries.get_beacon(tx.conn, beacon_id), "beacon", beacon_id)


def _label_to_face(tx: Tx, label_id: str | None) -> LabelState | None:
    """A label named in a request body must exist: an unknown one is the caller's mistake (422)."""
    if label_id is None:
        return None
    try:
        return labels.get(tx, label_id)
    except NotFound as exc:
        raise InvalidInput(f"label_id: {exc.detail}") from None


def create(
    tx: Tx,
    beacon_id: str,
    position: Vec3,
    rotation: Quat | None,
    label_id: str | None,
    placed_in_s: float | None = None,
) -> BeaconState:
    require_free_id(tx, beacon_id, "beacon")
    event = decisions.create_beacon(beacon_id, position, rotation, _label_to_face(tx, label_id), placed_in_s)
    [state] = tx.record_as(BeaconState, [event])
    return state


def move(tx: Tx, beacon_id: str, expected_version: int | None, **changes: Any) -> BeaconState:
    """``changes``: any of position, rotation, label_id (None: stop facing a label), and
    placed_in_s (moved by hand: its gesture's time)."""
    state = for_write(queries.get_beacon(tx.conn, beacon_id), "beacon", beacon_id, expected_version)
    current = queries.get_label(tx.conn, state.label_id) if state.label_id else None
    events = decisions.move_beacon(
        state,
        position=changes.get("position", UNSET),
        rotation=changes.get("rotation", UNSET),
        label=_label_to_face(tx, changes["label_id"]) if "label_id" in changes else UNSET,
        current_label=current if current is not None and not current.deleted else None,
        placed_in_s=changes.get("placed_in_s"),
    )
    states = tx.record_as(BeaconState, events)
    return states[-1] if states else state


def delete(tx: Tx, beacon_id: str, expected_version: int | None) -> BeaconState:
    state = for_write(queries.get_beacon(tx.conn, beacon_id), "beacon", beacon_id, expected_version)
    [deleted] = tx.record_as(BeaconState, [decisions.delete_beacon(state)])
    return deleted
