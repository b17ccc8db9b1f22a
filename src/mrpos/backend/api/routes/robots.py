"""/v1/robots: each robot's latest pose (image-target frame), navigation, map and planned path —
what its daemon reports, for headsets and pages to draw."""

from __future__ import annotations

import time
from typing import Annotated

from fastapi import APIRouter, Path

from ...domain import robots as reported
from ...domain.errors import NotFound
from ...domain.geometry import normalised
from ...services import robots as svc
from ...store import queries
from ...wire import (
    MapOrigin,
    Navigation,
    PathPoint,
    Pose,
    Quaternion,
    Robot,
    RobotCondition,
    RobotConditionIn,
    RobotMap,
    RobotMapIn,
    RobotMapInfo,
    RobotPath,
    RobotPathIn,
    RobotPoseIn,
    RosTransform,
    Unreachable,
    Vector3,
)
from ..deps import Reader, RobotsDep, RobotSide, SettingsDep, StoreDep, speaks_for

router = APIRouter(prefix="/v1/robots", tags=["robots"])
RobotId = Annotated[str, Path(min_length=1, max_length=64, pattern=r"^[A-Za-z0-9_.-]+$")]


@router.post("/{robot_id}/pose", status_code=204)
def report_pose(robot_id: RobotId, body: RobotPoseIn, robots: RobotsDep, actor: RobotSide) -> None:
    """Not an event: poses arrive at up to 5 Hz and only the latest matters."""
    speaks_for(actor, robot_id)
    robots.report(robot_id, body.position.to_domain(), normalised(body.rotation.to_domain()))


@router.put("/{robot_id}/condition", status_code=204)
def report_condition(robot_id: RobotId, body: RobotConditionIn, robots: RobotsDep, actor: RobotSide) -> None:
    """Localised or not, Nav2 ready, battery: what the robot's stack says, when it changes or every
    few seconds; not an event. A robot that is not localised reports this and no pose."""
    speaks_for(actor, robot_id)
    condition = reported.RobotCondition(robot_id, time.time(), **body.model_dump())
    robots.report_condition(condition)


@router.put("/{robot_id}/map", response_model=RobotMapInfo)
def report_map(robot_id: RobotId, body: RobotMapIn, robots: RobotsDep, actor: RobotSide) -> RobotMapInfo:
    """The robot's map, when it changes (not an event: only the latest matters). The answer's
    digest is what GET /v1/robots shows while the server holds this map."""
    speaks_for(actor, robot_id)
    raw = reported.checked_cells(body.encoding, body.data, body.width, body.height)
    origin = (body.origin.x, body.origin.y, body.origin.yaw)
    t, r = body.map_from_target.translation.to_domain(), normalised(body.map_from_target.rotation.to_domain())
    robot_map = reported.RobotMap(
        robot_id,
        body.frame_id,
        body.resolution,
        body.width,
        body.height,
        origin,
        body.data,
        (t, r),
        reported.map_digest(body.frame_id, body.resolution, body.width, body.height, origin, raw),
        time.time(),
        body.footprint_radius_m,
    )
    robots.report_map(robot_map)
    return _map_info(robot_map)


@router.get("/{robot_id}/map", response_model=RobotMap)
def get_map(robot_id: RobotId, robots: RobotsDep, _: Reader) -> RobotMap:
    robot_map = robots.map(robot_id)
    if robot_map is None:
        raise NotFound(f"robot {robot_id} has reported no map")
    return RobotMap(
        **_map_info(robot_map).model_dump(), robot_id=robot_id, encoding=reported.ENCODING, data=robot_map.data
    )


@router.put("/{robot_id}/path", status_code=204)
def report_path(robot_id: RobotId, body: RobotPathIn, robots: RobotsDep, actor: RobotSide) -> None:
    """The robot's planned path (Nav2's /plan), at most a few times a second; not an event."""
    speaks_for(actor, robot_id)
    points = tuple((p.x, p.y) for p in body.poses)
    robots.report_path(reported.RobotPath(robot_id, body.frame_id, points, time.time()))


@router.get("", response_model=list[Robot])
def list_robots(robots: RobotsDep, settings: SettingsDep, store: StoreDep, _: Reader) -> list[Robot]:
    with store.read() as tx:
        found = svc.robots(tx, robots, settings.robot_stale_s)
        beacons = queries.list_beacons(tx.conn) if any(r.map for r in found) else []
    now = time.time()
    registry = robots

    def ruled_out(robot_id: str) -> list[Unreachable]:
        robot_map = registry.map(robot_id)  # with its cells: the view's map has none
        if robot_map is None:
            return []
        refusals = ((b.id, reported.goal_refusal(robot_map, b.position)) for b in beacons)
        return [Unreachable(beacon_id=b, why=why) for b, why in refusals if why is not None]

    return [
        Robot(
            robot_id=r.robot_id,
            pose=Pose.of(r.pose.position, r.pose.rotation) if r.pose else None,
            age_s=r.age_s,
            stale=r.stale,
            condition=RobotCondition.of(r.condition, now) if r.condition else None,
            navigation=Navigation.of(r.navigation) if r.navigation else None,
            map=_map_info(r.map) if r.map else None,
            path=RobotPath(
                frame_id=r.path.frame_id,
                poses=[PathPoint.model_construct(x=x, y=y) for x, y in r.path.points],
                age_s=max(0.0, now - r.path.reported_at),
            )
            if r.path
            else None,
            unreachable=ruled_out(r.robot_id) if r.map else [],
        )
        for r in found
    ]


def _map_info(m: reported.RobotMap) -> RobotMapInfo:
    x, y, yaw = m.origin
    t, r = m.map_from_target
    return RobotMapInfo(
        digest=m.digest,
        frame_id=m.frame_id,
        resolution=m.resolution,
        width=m.width,
        height=m.height,
        origin=MapOrigin.model_construct(x=x, y=y, yaw=yaw),
        map_from_target=RosTransform.model_construct(translation=Vector3.of(t), rotation=Quaternion.of(r)),
        footprint_radius_m=m.footprint_radius_m,
        age_s=max(0.0, time.time() - m.reported_at),
    )
