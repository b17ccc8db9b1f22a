"""Occupancy grids as ROS keeps them: nav_msgs/OccupancyGrid's layout (row-major from the origin
cell, rows along +y, values 0 free, 100 occupied, -1 unknown), read from a map_server YAML + PGM
pair, and packed for the backend (zlib, base64) with a digest that says whether it changed."""

from __future__ import annotations

import base64
import hashlib
import math
import zlib
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from mrpos.backend.domain import robots as reported


@dataclass(frozen=True)
class Grid:
    resolution: float  # metres per cell
    width: int  # cells along the origin's x
    height: int  # cells along its y
    origin: tuple[float, float, float]  # x, y (metres) and yaw (radians) of cell (0, 0)'s corner, in the map
    cells: np.ndarray  # int8, shape (height, width): cells[row, col], row 0 at the origin
    frame_id: str = "map"

    def cell_of(self, x: float, y: float) -> tuple[int, int] | None:
        """(row, col) of the map point (x, y), or None off the grid."""
        return reported.cell_of(self.origin, self.resolution, self.width, self.height, x, y)

    def centre(self, row: int, col: int) -> tuple[float, float]:
        ox, oy, yaw = self.origin
        u, v = (col + 0.5) * self.resolution, (row + 0.5) * self.resolution
        return ox + math.cos(yaw) * u - math.sin(yaw) * v, oy + math.sin(yaw) * u + math.cos(yaw) * v

    def packed(self) -> dict[str, Any]:
        """The grid as the backend takes it (PUT /v1/robots/{id}/map)."""
        raw = self.cells.astype(np.int8).tobytes()
        ox, oy, yaw = self.origin
        return {
            "frame_id": self.frame_id,
            "resolution": self.resolution,
            "width": self.width,
            "height": self.height,
            "origin": {"x": ox, "y": oy, "yaw": yaw},
            "encoding": "int8+zlib+base64",
            "data": base64.b64encode(zlib.compress(raw, 6)).decode("ascii"),
        }

    @cached_property
    def digest(self) -> str:
        """Computed once per grid: the daemon asks twice a second, and a large map's cells are megabytes."""
        ox, oy, yaw = self.origin
        h = hashlib.sha256(f"{self.frame_id} {self.resolution} {self.width} {self.height} {ox} {oy} {yaw}".encode())
        h.update(self.cells.astype(np.int8).tobytes())
        return h.hexdigest()[:16]


def from_message(msg: Any) -> Grid:  # a nav_msgs/OccupancyGrid
    """A nav_msgs/OccupancyGrid as a Grid (yaw of the origin from its quaternion, about z)."""
    info, o = msg.info, msg.info.origin
    q = o.orientation
    yaw = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
    cells = np.asarray(msg.data, dtype=np.int8).reshape(info.height, info.width)
    return Grid(info.resolution, info.width, info.height, (o.position.x, o.position.y, yaw), cells, msg.header.frame_id)


def to_message(grid: Grid, stamp: Any, msg_type: Any) -> Any:
    """A Grid as a nav_msgs/OccupancyGrid (``msg_type``), stamped."""
    msg = msg_type()
    msg.header.frame_id, msg.header.stamp = grid.frame_id, stamp
    info = msg.info
    info.resolution, info.width, info.height = float(grid.resolution), grid.width, grid.height
    ox, oy, yaw = grid.origin
    info.origin.position.x, info.origin.position.y = float(ox), float(oy)
    info.origin.orientation.z, info.origin.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    msg.data = grid.cells.astype(np.int8).ravel().tolist()
    return msg


def _pgm(path: Path) -> np.ndarray:
    """A binary (P5) or plain (P2) 8-bit PGM, rows top to bottom."""
    data = path.read_bytes()
    tokens: list[bytes] = []
    at = 0
    while len(tokens) < 4:  # magic, width, height, maxval; comments start with '#'
        while data[at : at + 1].isspace():
            at += 1
        if data[at : at + 1] == b"#":
            at = data.index(b"\n", at) + 1
            continue
        end = at
        while not data[end : end + 1].isspace():
            end += 1
        tokens.append(data[at:end])
        at = end
    magic, width, height, maxval = tokens[0], int(tokens[1]), int(tokens[2]), int(tokens[3])
    if maxval > 255:
        raise ValueError(f"{path}: 16-bit PGM is not supported")
    if magic == b"P5":
        pixels = np.frombuffer(data[at + 1 : at + 1 + width * height], dtype=np.uint8)
    elif magic == b"P2":
        pixels = np.array(data[at:].split(), dtype=np.int64)[: width * height].astype(np.uint8)
    else:
        raise ValueError(f"{path}: not a PGM (magic {magic!r})")
    if pixels.size != width * height:
        raise ValueError(f"{path}: {pixels.size} pixels, expected {width} x {height}")
    return (pixels.astype(np.float64) * (255.0 / maxval)).reshape(height, width)


def load(yaml_file: Path | str) -> Grid:
    """A map_server map (YAML beside its image), trinary mode, as Nav2's map_server reads it."""
    yaml_file = Path(yaml_file)
    meta = yaml.safe_load(yaml_file.read_text())
    image = _pgm(yaml_file.parent / meta["image"])
    occ = image / 255.0 if meta.get("negate", 0) else (255.0 - image) / 255.0
    cells = np.full(occ.shape, -1, dtype=np.int8)
    cells[occ > float(meta["occupied_thresh"])] = 100
    cells[occ < float(meta["free_thresh"])] = 0
    x, y, yaw = (float(v) for v in meta["origin"])
    shape: tuple[int, ...] = cells.shape
    height, width = shape[0], shape[1]
    # the image's top row is the map's far edge: ROS rows start at the origin
    return Grid(float(meta["resolution"]), width, height, (x, y, yaw), np.flipud(cells).copy())
