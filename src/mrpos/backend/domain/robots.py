"""What a robot's side reports besides navigation status: its pose, its map and its planned path.
Not history (the latest of each per robot is kept, services/robots.py), so no events: plain values,
and the checks a reported map's cells must pass.
"""

from __future__ import annotations

import base64
import functools
import hashlib
import math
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


@dataclass(frozen=True)
class RobotCondition:
    """What a person needs to know of a robot besides where it is, as its daemon last said; None:
    its stack does not say. A robot that is not localised has no pose in the target frame, so this
    is reported on its own and may be all that is known of it."""

    robot_id: str
    reported_at: float  # Unix time
    localised: bool | None = None  # the stack knows where it is on its map (Nav2: map -> base from AMCL)
    navigation_ready: bool | None = None  # Nav2's bt_navigator lifecycle is active (a goal would be taken)
    battery_pct: float | None = None
    charging: bool | None = None
    docked: bool | None = None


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
    footprint_radius_m: float = 0.0  # how far the robot's centre keeps from obstacles (its daemon's setting)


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


OCCUPIED = 65  # map_server's trinary reading: a cell at 65 % or more is an obstacle (Nav2's default)


def cell_of(
    origin: tuple[float, float, float], resolution: float, width: int, height: int, x: float, y: float
) -> tuple[int, int] | None:
    """(row, col) of the map point (x, y) in an OccupancyGrid laid out from ``origin``, or None off it."""
    ox, oy, yaw = origin
    c, s = math.cos(-yaw), math.sin(-yaw)
    u = (c * (x - ox) - s * (y - oy)) / resolution
    v = (s * (x - ox) + c * (y - oy)) / resolution
    if not (0 <= u < width and 0 <= v < height):  # also where far-off points overflowed to inf or NaN
        return None
    return math.floor(v), math.floor(u)


def map_point(robot_map: RobotMap, position: Vec3) -> tuple[float, float]:
    """Where a point of the image-target frame (Unity axes) lies in the robot's map (ROS axes)."""
    ros = np.array([position.z, -position.x, position.y])  # Unity -> ROS: (x, y, z) -> (z, -x, y)
    t, q = robot_map.map_from_target
    u = np.array([q.x, q.y, q.z])
    turned = ros + 2.0 * np.cross(u, np.cross(u, ros) + q.w * ros)  # q * v * q^-1
    return float(turned[0] + t.x), float(turned[1] + t.y)


@functools.lru_cache(maxsize=8)
def map_cells(data: str, height: int, width: int) -> np.ndarray:
    """A map's cells, decoded once per map: every Go to a robot reads the same map until it changes
    (a 4000 x 4000 map is 16 MB to inflate)."""
    cells = np.frombuffer(zlib.decompress(base64.b64decode(data)), np.int8).reshape(height, width)
    cells.flags.writeable = False
    return cells


def goal_refusal(robot_map: RobotMap, position: Vec3) -> str | None:
    """Why the robot cannot be sent to ``position`` by its own map — off the map, in a cell it does
    not know, in an obstacle, or closer to one than its footprint allows — or None. Nav2's planner
    would refuse such a goal too (GOAL_OUTSIDE_MAP, GOAL_OCCUPIED), after the robot was sent."""
    x, y = map_point(robot_map, position)
    where = f"({x:.2f}, {y:.2f}) in robot {robot_map.robot_id}'s map"
    cell = cell_of(robot_map.origin, robot_map.resolution, robot_map.width, robot_map.height, x, y)
    if cell is None:
        return f"{where} is outside it"
    row, col = cell
    cells = map_cells(robot_map.data, robot_map.height, robot_map.width)
    if cells[row, col] < 0:
        return f"{where} is a cell the robot has not mapped"
    if cells[row, col] >= OCCUPIED:
        return f"{where} is in an obstacle"
    r = math.ceil(robot_map.footprint_radius_m / robot_map.resolution)
    top, left = max(0, row - r), max(0, col - r)
    near = cells[top : row + r + 1, left : col + r + 1]
    dr, dc = np.ogrid[top - row : top - row + near.shape[0], left - col : left - col + near.shape[1]]
    radius = robot_map.footprint_radius_m
    if ((dr * dr + dc * dc) * robot_map.resolution**2 <= radius**2)[near >= OCCUPIED].any():
        return f"{where} is closer to an obstacle than the robot's footprint ({radius:g} m) allows"
    return None
