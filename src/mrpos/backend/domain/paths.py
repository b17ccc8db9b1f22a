"""How far a robot would drive to a goal across its own map: the shortest 8-connected path over
the cells it knows to be free — what "nearest" means for a Go that names no robot, where walls
stand between straight-line neighbours."""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np

from .geometry import Vec3
from .robots import OCCUPIED, RobotMap, cell_of, map_cells, map_point

# The search runs on cells of at least this many (a 50 m x 50 m map at 5 cm is 1,000,000 cells;
# coarsened 2 x 2 it is 250,000): enough to find doors, small enough to answer a Go in milliseconds.
MAX_SEARCH_CELLS = 250_000


@functools.lru_cache(maxsize=4)
def _graph(data: str, height: int, width: int) -> tuple[Any, int, np.ndarray]:
    """The map's passable cells as a sparse graph (edge weights in cells), coarsened by a factor
    ``k`` so that it has at most MAX_SEARCH_CELLS cells: a coarse cell is passable when none of its
    cells is an obstacle and one of them is known free. Returns (graph, k, passable mask)."""
    from scipy import sparse

    cells = map_cells(data, height, width)
    k = max(1, math.ceil(math.sqrt(height * width / MAX_SEARCH_CELLS)))
    h, w = math.ceil(height / k), math.ceil(width / k)
    padded = np.full((h * k, w * k), -1, np.int8)
    padded[:height, :width] = cells
    blocks = padded.reshape(h, k, w, k).swapaxes(1, 2).reshape(h, w, k * k)
    blocked, free = (blocks >= OCCUPIED).any(axis=2), ((blocks >= 0) & (blocks < OCCUPIED)).any(axis=2)
    passable: np.ndarray = np.asarray(~blocked & free)
    index = np.arange(h * w).reshape(h, w)
    rows, cols, weights = [], [], []
    for dr, dc, cost in ((0, 1, 1.0), (1, 0, 1.0), (1, 1, math.sqrt(2)), (1, -1, math.sqrt(2))):
        src = (slice(0, h - dr), slice(max(0, -dc), w - max(0, dc)))  # each cell, and its neighbour
        dst = (slice(dr, h), slice(max(0, dc), w - max(0, -dc)))  # (dr, dc) away, both on the map
        both = passable[src] & passable[dst]
        rows.append(index[src][both])
        cols.append(index[dst][both])
        weights.append(np.full(int(both.sum()), cost))
    graph = sparse.coo_matrix(  # scipy's sparse types are untyped: the graph is Any
        (np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))), shape=(h * w, h * w)
    ).tocsr()
    return graph, k, passable


def path_length_m(robot_map: RobotMap, start: Vec3, goal: Vec3) -> float | None:
    """The length (m) of the shortest path from ``start`` to ``goal`` (image-target frame) across
    the robot's map, or None where either end is off the map or in no passable cell, or no path
    joins them."""
    from scipy.sparse import csgraph

    ends = []
    graph, k, passable = _graph(robot_map.data, robot_map.height, robot_map.width)
    for p in (start, goal):
        x, y = map_point(robot_map, p)
        cell = cell_of(robot_map.origin, robot_map.resolution, robot_map.width, robot_map.height, x, y)
        if cell is None or not passable[cell[0] // k, cell[1] // k]:
            return None
        ends.append((cell[0] // k) * passable.shape[1] + cell[1] // k)
    far = csgraph.dijkstra(graph, directed=False, indices=ends[1])[ends[0]]
    return None if math.isinf(far) else float(far) * k * robot_map.resolution
