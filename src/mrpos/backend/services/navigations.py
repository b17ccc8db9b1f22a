"""Navigation use cases: Go, cancel, and the robot side's reports."""

from __future__ import annotations

import uuid
from dataclasses import dataclass, replace
from datetime import UTC, datetime

from ..domain import decisions, paths
from ..domain import robots as reported
from ..domain.errors import Conflict, InvalidInput, NotFound
from ..domain.geometry import Vec3
from ..domain.payloads import NavigationReport
from ..domain.state import BeaconState, NavigationState, NavigationStatus
from ..store import queries
from ..store.event_store import Tx
from . import beacons, robots
from .robots import RobotRegistry


def get(tx: Tx, navigation_id: str) -> NavigationState:
    state = queries.get_navigation(tx.conn, navigation_id)
    if state is None:
        raise NotFound(f"no navigation with id {navigation_id}")
    return state


def go(
    tx: Tx,
    beacon_id: str,
    robot_id: str | None = None,
    registry: RobotRegistry | None = None,
    stale_after_s: float = 0.0,
) -> NavigationState:
    """A Go that names no robot is given to one of the robots ``registry`` has heard from within
    ``stale_after_s`` (decisions.choose_robot), so that exactly one daemon takes it."""
    beacon = beacons.get(tx, beacon_id)
    robot_id, chosen = _robot_for(tx, beacon.position, robot_id, registry, stale_after_s)
    _reachable(registry, robot_id, [beacon])
    request = decisions.request_navigation(str(uuid.uuid4()), beacon, robot_id, chosen)
    [state] = tx.record_as(NavigationState, [request])
    return state


def _robot_for(
    tx: Tx, first_stop: Vec3, named: str | None, registry: RobotRegistry | None, stale_after_s: float
) -> tuple[str | None, str | None]:
    """The robot named, else the one the fleet's rule gives the first stop to, and how it was chosen:
    nearest by its path on its own map where the registry has that map, else in a straight line."""
    if named is not None or registry is None:
        return named, None

    def on_its_map(r: decisions.FleetRobot) -> float | None:
        robot_map = registry.map(r.robot_id)
        return None if robot_map is None else paths.path_length_m(robot_map, r.position, first_stop)

    chosen = decisions.choose_robot(first_stop, robots.fleet(tx, registry, stale_after_s), on_its_map)
    return chosen.robot_id, chosen.said()


def _reachable(registry: RobotRegistry | None, robot_id: str | None, stops: list[BeaconState]) -> None:
    """Refuse a goal the robot's own map rules out (reported.goal_refusal), before it is sent: a
    conflict with the robot's state (its map as last reported), which a moved beacon or a new map
    resolves, as a Go with no robot reporting is."""
    robot_map = registry.map(robot_id) if registry is not None and robot_id is not None else None
    if robot_map is None:
        return  # no map known: the robot's planner is the judge
    for stop in stops:
        refusal = reported.goal_refusal(robot_map, stop.position)
        if refusal is not None:
            raise Conflict(f"beacon {stop.id} cannot be reached: {refusal}", beacon_id=stop.id)


def route(
    tx: Tx,
    beacon_ids: list[str],
    robot_id: str | None = None,
    registry: RobotRegistry | None = None,
    stale_after_s: float = 0.0,
) -> NavigationState:
    """A drive through several beacons in order; a route naming no robot goes to the one a Go to
    its first beacon would."""
    stops = [beacons.get(tx, b) for b in beacon_ids]
    chosen = None
    if stops:
        robot_id, chosen = _robot_for(tx, stops[0].position, robot_id, registry, stale_after_s)
        _reachable(registry, robot_id, stops)
    [state] = tx.record_as(NavigationState, [decisions.request_route(str(uuid.uuid4()), stops, robot_id, chosen)])
    return state


def cancel(tx: Tx, navigation_id: str) -> NavigationState:
    state = get(tx, navigation_id)
    states = tx.record_as(NavigationState, decisions.cancel_navigation(state))
    return states[-1] if states else state


@dataclass(frozen=True)
class Reported:
    state: NavigationState
    recorded: bool  # False: a progress report superseded by the next (decisions.PROGRESS_EVERY_S)


def report(
    tx: Tx,
    navigation_id: str,
    status: NavigationStatus,
    details: NavigationReport,
    *,
    bound_robot: str | None = None,
    now: datetime | None = None,
) -> Reported:
    """``bound_robot``: the robot the reporting daemon's token is bound to, if it is."""
    state = get(tx, navigation_id)
    if status in (NavigationStatus.FAILED, NavigationStatus.REJECTED) and not details.error_msg:
        raise InvalidInput(f"a {status} report needs error_msg (and error_code when the robot gave one)")
    decisions.check_waypoint(state, details)  # before a superseded progress report is answered
    robot = decisions.reporting_robot(state, details.robot_id, bound_robot)
    if robot != details.robot_id:
        details = replace(details, robot_id=robot)
    since = (
        (now or datetime.now(UTC)) - datetime.fromisoformat(state.updated_at.replace("Z", "+00:00"))
    ).total_seconds()
    if decisions.progress_superseded(state, status, since, details.waypoint):
        return Reported(state, recorded=False)
    [new] = tx.record_as(NavigationState, [decisions.report_navigation(state, status, details)])
    return Reported(new, recorded=True)
