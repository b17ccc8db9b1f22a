"""/v1/beacons/{id}/go, /v1/routes, /v1/navigations: sending robots to beacons, and what they report back."""

from __future__ import annotations

from uuid import UUID

from fastapi import APIRouter, Query
from fastapi.responses import JSONResponse

from ...domain import payloads as P
from ...domain.state import NavigationState, NavigationStatus
from ...services import navigations as svc
from ...store import queries
from ...store.event_store import Tx
from ...wire import Navigation, NavigationReport
from ..deps import EditorWrite, Reader, RobotsDep, RobotSideWrite, SettingsDep, StoreDep
from ..schemas import GoRequest, RouteRequest
from ..writes import Answer

router = APIRouter(prefix="/v1", tags=["navigation"])


def _answer(state: NavigationState, status: int = 200) -> Answer:
    location = f"/v1/navigations/{state.id}" if status == 202 else None
    return Answer(status, Navigation.of(state).model_dump(mode="json"), None, location)


@router.post("/beacons/{beacon_id:uuid}/go", status_code=202, response_model=Navigation)
async def go(
    robots: RobotsDep, settings: SettingsDep, beacon_id: UUID, write: EditorWrite, body: GoRequest | None = None
) -> JSONResponse:
    """Send a robot to the beacon's pose. 202: the robot daemon picks the request up from the event stream.

    Without ``robot_id`` the Go is for the nearest free robot (none free: the nearest), among those
    whose daemons reported a pose lately, so exactly one daemon takes it; with no robot reporting,
    409 and nobody is sent (name the robot)."""
    robot_id = body.robot_id if body else None
    registry, stale_s = robots, settings.robot_stale_s
    return await write.submit(lambda tx: _answer(svc.go(tx, str(beacon_id), robot_id, registry, stale_s), 202))


@router.post("/routes", status_code=202, response_model=Navigation)
async def route(robots: RobotsDep, settings: SettingsDep, body: RouteRequest, write: EditorWrite) -> JSONResponse:
    """Send a robot through several beacons in order (each beacon's pose now; it ends at the last).

    The route is a navigation: its events, status, cancel and report are a Go's, and its progress
    names the stop being driven to (``feedback.waypoint``). Without ``robot_id`` it is for the robot
    a Go to its first beacon would get. Daemons send it as Nav2's NavigateThroughPoses, or one goal
    after another where the robot has no such action (Kachaka)."""
    registry, stale_s = robots, settings.robot_stale_s
    ids = [str(b) for b in body.beacon_ids]
    return await write.submit(lambda tx: _answer(svc.route(tx, ids, body.robot_id, registry, stale_s), 202))


@router.get("/navigations", response_model=list[Navigation])
def list_navigations(
    store: StoreDep,
    _: Reader,
    status: list[NavigationStatus] | None = Query(None, description="only these statuses"),
    limit: int = Query(50, ge=1, le=500),
) -> list[Navigation]:
    with store.read() as tx:
        found = queries.list_navigations(tx.conn, statuses=[s.value for s in status] if status else None, limit=limit)
    return [Navigation.of(s) for s in found]


@router.get("/navigations/{navigation_id:uuid}", response_model=Navigation)
def get_navigation(navigation_id: UUID, store: StoreDep, _: Reader) -> Navigation:
    with store.read() as tx:
        return Navigation.of(svc.get(tx, str(navigation_id)))


@router.post("/navigations/{navigation_id:uuid}/cancel", status_code=202, response_model=Navigation)
async def cancel(navigation_id: UUID, write: EditorWrite) -> JSONResponse:
    return await write.submit(lambda tx: _answer(svc.cancel(tx, str(navigation_id)), 202))


@router.post(
    "/navigations/{navigation_id:uuid}/report",
    response_model=Navigation,
    responses={
        202: {"model": Navigation, "description": "progress superseded by the next report (at most 1 Hz is recorded)"}
    },
)
async def report(navigation_id: UUID, body: NavigationReport, write: RobotSideWrite) -> JSONResponse:
    """The robot side's word on a navigation: accepted, progress (active), and how it ended.

    Progress is recorded at most once a second per navigation; a report in between is answered
    202 with the navigation as recorded. A daemon token bound to a robot reports on that robot's
    navigations only (403 otherwise), and a navigation a robot has reported on stays its own."""
    details = P.NavigationReport(**body.model_dump(mode="json", exclude={"status"}))
    bound = write.actor.robot

    def work(tx: Tx) -> Answer:
        done = svc.report(tx, str(navigation_id), body.status, details, bound_robot=bound)
        return _answer(done.state, 200 if done.recorded else 202)

    return await write.submit(work)
