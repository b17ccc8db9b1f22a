"""/v1/robots: each robot's latest pose (image-target frame) and navigation, for headsets to draw."""

from __future__ import annotations

import time
from typing import Annotated

from fastapi import APIRouter, Depends, Path, Request

from ...store import projector
from ...store.tokens import Role
from ..deps import Reader, StoreDep, require
from ..schemas import Navigation, Robot, RobotPoseIn

router = APIRouter(prefix="/v1/robots", tags=["robots"])
RobotSide = Annotated[object, Depends(require(Role.DAEMON, Role.ADMIN))]
RobotId = Annotated[str, Path(min_length=1, max_length=64, pattern=r"^[A-Za-z0-9_.-]+$")]


@router.post("/{robot_id}/pose", status_code=204)
async def report_pose(robot_id: RobotId, body: RobotPoseIn, request: Request, _: RobotSide):
    """Not an event: poses arrive at up to 5 Hz and only the latest matters."""
    from ...domain.geometry import normalised

    request.app.state.robots.report(robot_id, body.position.to_domain(), normalised(body.rotation.to_domain()))


@router.get("", response_model=list[Robot])
def list_robots(request: Request, store: StoreDep, _: Reader):
    now = time.monotonic()
    out = []
    with store.read() as tx:
        for pose in request.app.state.robots.all():
            [nav] = projector.list_navigations(tx.conn, robot_id=pose.robot_id, limit=1) or [None]
            out.append(
                Robot(
                    robot_id=pose.robot_id,
                    pose={"position": pose.position.as_dict(), "rotation": pose.rotation.as_dict()},
                    age_s=now - pose.received_at,
                    navigation=Navigation.of(nav) if nav else None,
                )
            )
    return out
