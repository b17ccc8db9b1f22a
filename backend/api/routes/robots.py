"""/v1/robots: each robot's latest pose (image-target frame) and navigation, for headsets to draw."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Path, Request

from ...domain.geometry import normalised
from ...services import robots as svc
from ..deps import Reader, RobotSide, StoreDep
from ..schemas import Navigation, Pose, Robot, RobotPoseIn

router = APIRouter(prefix="/v1/robots", tags=["robots"])
RobotId = Annotated[str, Path(min_length=1, max_length=64, pattern=r"^[A-Za-z0-9_.-]+$")]


@router.post("/{robot_id}/pose", status_code=204)
def report_pose(robot_id: RobotId, body: RobotPoseIn, request: Request, _: RobotSide):
    """Not an event: poses arrive at up to 5 Hz and only the latest matters."""
    request.app.state.robots.report(robot_id, body.position.to_domain(), normalised(body.rotation.to_domain()))


@router.get("", response_model=list[Robot])
def list_robots(request: Request, store: StoreDep, _: Reader):
    with store.read() as tx:
        found = svc.robots(tx, request.app.state.robots, request.app.state.settings.robot_stale_s)
    return [
        Robot(
            robot_id=r.pose.robot_id,
            pose=Pose.of(r.pose.position, r.pose.rotation),
            age_s=r.age_s,
            stale=r.stale,
            navigation=Navigation.of(r.navigation) if r.navigation else None,
        )
        for r in found
    ]
