"""Navigation use cases: Go, cancel, and the robot side's reports."""

from __future__ import annotations

import uuid

from ..domain import decisions
from ..domain.errors import InvalidInput, NotFound
from ..domain.payloads import NavigationReport
from ..domain.state import NavigationState, NavigationStatus
from ..store import projector
from ..store.event_store import Tx
from . import beacons


def get(tx: Tx, navigation_id: str) -> NavigationState:
    state = projector.get_navigation(tx.conn, navigation_id)
    if state is None:
        raise NotFound(f"no navigation with id {navigation_id}")
    return state


def go(tx: Tx, beacon_id: str, robot_id: str | None = None) -> NavigationState:
    beacon = beacons.get(tx, beacon_id)
    [state] = tx.record_as(NavigationState, [decisions.request_navigation(str(uuid.uuid4()), beacon, robot_id)])
    return state


def cancel(tx: Tx, navigation_id: str) -> NavigationState:
    state = get(tx, navigation_id)
    states = tx.record_as(NavigationState, decisions.cancel_navigation(state))
    return states[-1] if states else state


def report(tx: Tx, navigation_id: str, status: NavigationStatus, details: NavigationReport) -> NavigationState:
    state = get(tx, navigation_id)
    if status in (NavigationStatus.FAILED, NavigationStatus.REJECTED) and not details.error_msg:
        raise InvalidInput(f"a {status} report needs error_msg (and error_code when the robot gave one)")
    [new] = tx.record_as(NavigationState, [decisions.report_navigation(state, status, details)])
    return new
