"""What a robot's side reports besides navigation status: its pose, its map and its planned path.
Not history (the latest of each per robot is kept, services/robots.py), so no events: plain values,
and the checks a reported map's cells must pass.
"""

from __future__ import annotations

import base64
import hashlib
import zlib
from dataclasses import dataclass

import numpy as np

from .errors import InvalidInput
from .geometry import Quat, Vec3


@dataclass(frozen=True)
class RobotPose:
    robot_id: str
    position: Vec3  # image-target frame, Unity axes
    rotation: Quat
    reported_at: float  # Unix time: replicas on several machines compare it


ENCODING = "int8+zlib+base64"  # the cells as nav_msgs/OccupancyGrid's int8 data, zlib-compressed, base64
MAX_CELLS = 16_000_000  # 4000 x 4000: a 200 m square building at 5 cm


@dataclass(frozen=True)
class RobotMap:
    """The robot's map as its stack publishes it (nav_msgs/OccupancyGrid, map frame, ROS axes), with
    the robot's map <- target transform, so that a client can lay the grid on the target's floor."""

    robot_id: str
    frame_id: str
    resolution: float  # metres per cell
    width: int
    height: int
    origin: tuple[float, float, float]  # x, y, yaw of cell (0, 0)'s corner in the map
    data: str  # ENCODING; kept as sent: clients decode it, the server only checks it
    map_from_target: tuple[Vec3, Quat]  # translation and rotation, ROS axes
    digest: str
    reported_at: float


@dataclass(frozen=True)
class RobotPath:
    """The robot's planned path (Nav2's /plan), map frame: where it means to drive."""

    robot_id: str
    frame_id: str
    points: tuple[tuple[float, float], ...]
    reported_at: float


def checked_cells(encoding: str, data: str, width: int, height: int) -> bytes:
    """The cells of a reported map, refused with a reason when they are not width x height int8
    values in -1..100 (a zip bomb stops at width x height + 1 bytes)."""
    if encoding != ENCODING:
        raise InvalidInput(f"encoding must be '{ENCODING}'")
    if width * height > MAX_CELLS:
        raise InvalidInput(f"a map of {width} x {height} cells is more than {MAX_CELLS:,} cells")
    try:
        packed = base64.b64decode(data, validate=True)
        raw = zlib.decompressobj().decompress(packed, width * height + 1)
    except (ValueError, zlib.error) as exc:  # binascii.Error, and a str that is not ASCII at all
        raise InvalidInput(f"data is not {ENCODING}: {exc}") from exc
    if len(raw) != width * height:
        raise InvalidInput(f"data holds {len(raw)} cells, not width x height = {width * height}")
    cells = np.frombuffer(raw, np.uint8)
    if ((cells > 100) & (cells != 255)).any():  # int8 -1 is byte 255
        raise InvalidInput("cells must be -1 (unknown) or 0..100 (occupancy, percent)")
    return raw


def map_digest(
    frame_id: str, resolution: float, width: int, height: int, origin: tuple[float, float, float], raw: bytes
) -> str:
    h = hashlib.sha256(f"{frame_id} {resolution!r} {width} {height} {tuple(origin)!r}".encode())
    h.update(raw)
    return h.hexdigest()[:16]
