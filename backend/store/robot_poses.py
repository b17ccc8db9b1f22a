"""The robot registry that replicas share: one row per robot in ``robot_poses``."""

from __future__ import annotations

import time

from sqlalchemy import Engine, select

from ..domain.geometry import Quat, Vec3
from ..services.robots import RobotPose
from .schema import replace_row, robot_poses


class TableRobotRegistry:
    def __init__(self, engine: Engine):
        self.engine = engine
        self._upsert = replace_row(robot_poses, engine.dialect.name)

    def report(self, robot_id: str, position: Vec3, rotation: Quat) -> None:
        row = {
            "robot_id": robot_id,
            "x": position.x,
            "y": position.y,
            "z": position.z,
            "qx": rotation.x,
            "qy": rotation.y,
            "qz": rotation.z,
            "qw": rotation.w,
            "reported_at": time.time(),
        }
        with self.engine.begin() as conn:  # its own short transaction: not an event, no write lock
            conn.execute(self._upsert, row)

    def all(self) -> list[RobotPose]:
        with self.engine.connect() as conn:
            rows = conn.execute(select(robot_poses).order_by(robot_poses.c.robot_id)).all()
        return [RobotPose(r.robot_id, Vec3(r.x, r.y, r.z), Quat(r.qx, r.qy, r.qz, r.qw), r.reported_at) for r in rows]
