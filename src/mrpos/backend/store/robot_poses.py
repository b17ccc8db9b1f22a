"""The robot registry that replicas share: one row per robot in ``robot_poses``, ``robot_maps``
and ``robot_paths``."""

from __future__ import annotations

import json
import time
from dataclasses import asdict

from sqlalchemy import Engine, select

from ..domain.geometry import Quat, Vec3
from ..domain.robots import RobotCondition, RobotMap, RobotPath, RobotPose
from .schema import replace_row, robot_conditions, robot_maps, robot_paths, robot_poses


def _map_of(meta: str, data: str) -> RobotMap:
    d = json.loads(meta)
    (t, r) = d["map_from_target"]
    x, y, yaw = d["origin"]
    return RobotMap(
        d["robot_id"],
        d["frame_id"],
        d["resolution"],
        d["width"],
        d["height"],
        (x, y, yaw),
        data,
        (Vec3(**t), Quat(**r)),
        d["digest"],
        d["reported_at"],
        d.get("footprint_radius_m", 0.0),  # rows written before the footprint was reported
    )


class TableRobotRegistry:
    def __init__(self, engine: Engine):
        self.engine = engine
        dialect = engine.dialect.name
        self._upsert = replace_row(robot_poses, dialect)
        self._upsert_map = replace_row(robot_maps, dialect)
        self._upsert_path = replace_row(robot_paths, dialect)
        self._upsert_condition = replace_row(robot_conditions, dialect)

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

    def report_map(self, robot_map: RobotMap) -> None:
        meta = {k: v for k, v in asdict(robot_map).items() if k != "data"}
        row = {
            "robot_id": robot_map.robot_id,
            "digest": robot_map.digest,
            "meta": json.dumps(meta),
            "data": robot_map.data,
            "reported_at": robot_map.reported_at,
        }
        with self.engine.begin() as conn:
            conn.execute(self._upsert_map, row)

    def map(self, robot_id: str) -> RobotMap | None:
        with self.engine.connect() as conn:
            row = conn.execute(
                select(robot_maps.c.meta, robot_maps.c.data).where(robot_maps.c.robot_id == robot_id)
            ).first()
        return _map_of(row.meta, row.data) if row is not None else None

    def map_digests(self) -> dict[str, RobotMap]:
        with self.engine.connect() as conn:
            metas = conn.execute(select(robot_maps.c.meta)).scalars().all()
        return {m.robot_id: m for m in (_map_of(meta, "") for meta in metas)}

    def report_path(self, path: RobotPath) -> None:
        row = {"robot_id": path.robot_id, "body": json.dumps(asdict(path)), "reported_at": path.reported_at}
        with self.engine.begin() as conn:
            conn.execute(self._upsert_path, row)

    def paths(self) -> dict[str, RobotPath]:
        with self.engine.connect() as conn:
            bodies = conn.execute(select(robot_paths.c.body)).scalars().all()
        out = {}
        for b in bodies:
            d = json.loads(b)
            out[d["robot_id"]] = RobotPath(
                d["robot_id"], d["frame_id"], tuple(map(tuple, d["points"])), d["reported_at"]
            )
        return out

    def report_condition(self, condition: RobotCondition) -> None:
        row = {
            "robot_id": condition.robot_id,
            "body": json.dumps(asdict(condition)),
            "reported_at": condition.reported_at,
        }
        with self.engine.begin() as conn:
            conn.execute(self._upsert_condition, row)

    def conditions(self) -> dict[str, RobotCondition]:
        with self.engine.connect() as conn:
            bodies = conn.execute(select(robot_conditions.c.body)).scalars().all()
        return {c.robot_id: c for c in (RobotCondition(**json.loads(b)) for b in bodies)}
