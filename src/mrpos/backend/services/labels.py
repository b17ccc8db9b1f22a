"""Label use cases."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from ..domain import decisions
from ..domain.decisions import UNSET
from ..domain.geometry import Vec3
from ..domain.state import LabelState
from ..store import queries
from ..store.event_store import Tx
from .common import for_write, require_free_id, require_live


def get(tx: Tx, label_id: str) -> LabelState:
    return require_live(queries.get_label(tx.conn, label_id), "label", label_id)


def create(tx: Tx, label_id: str, name: str, aliases: Iterable[str], position: Vec3) -> LabelState:
    require_free_id(tx, label_id, "label")
    event = decisions.create_label(label_id, name, aliases, position, queries.list_labels(tx.conn))
    [state] = tx.record_as(LabelState, [event])
    return state


def change(tx: Tx, label_id: str, expected_version: int | None, **changes: Any) -> LabelState:
    """``changes``: any of name, aliases, position; absent ones stay as they are."""
    state = for_write(queries.get_label(tx.conn, label_id), "label", label_id, expected_version)
    events = decisions.change_label(
        state,
        queries.list_labels(tx.conn),
        name=changes.get("name", UNSET),
        aliases=changes.get("aliases", UNSET),
        position=changes.get("position", UNSET),
    )
    states = tx.record_as(LabelState, events)
    return states[-1] if states else state


def delete(tx: Tx, label_id: str, expected_version: int | None) -> LabelState:
    state = for_write(queries.get_label(tx.conn, label_id), "label", label_id, expected_version)
    [deleted] = tx.record_as(LabelState, [decisions.delete_label(state)])
    return deleted
