"""The simulated robot's global planner: A* over an occupancy grid whose obstacles are grown by the
robot's radius, 8-connected, then shortened to the waypoints that see each other. Unknown cells
are obstacles, as Nav2's planners treat them by default."""

from __future__ import annotations

import heapq
import math
from itertools import pairwise

import numpy as np

from mrpos.backend.domain import robots as reported

from . import nav2_codes
from .occupancy import Grid

OCCUPIED = reported.OCCUPIED  # Nav2's costmap "lethal" reading of map_server's trinary values


class NoPath(Exception):
    """The goal cannot be reached: off the map, inside an obstacle, or walled off. ``code``: the
    ComputePathToPose error code Nav2 Jazzy's planner server gives for it (nav2_codes)."""

    def __init__(self, message: str, code: int):
        super().__init__(message)
        self.code = code


def inflate(grid: Grid, radius_m: float) -> np.ndarray:
    """True where the robot's centre may not go: within ``radius_m`` of an occupied or unknown cell."""
    blocked = (grid.cells >= OCCUPIED) | (grid.cells < 0)
    r = int(math.ceil(radius_m / grid.resolution))
    grown = blocked.copy()
    for dr in range(-r, r + 1):
        for dc in range(-r, r + 1):
            if dr * dr + dc * dc > r * r or (dr == 0 and dc == 0):
                continue
            shifted = np.zeros_like(blocked)
            rs, re = max(0, dr), blocked.shape[0] + min(0, dr)
            cs, ce = max(0, dc), blocked.shape[1] + min(0, dc)
            shifted[rs:re, cs:ce] = blocked[rs - dr : re - dr, cs - dc : ce - dc]
            grown |= shifted
    return grown


def _line_free(blocked: np.ndarray, a: tuple[int, int], b: tuple[int, int]) -> bool:
    """Whether the straight drive between two cell centres crosses no blocked cell: every cell the
    segment touches is visited (a grid traversal), so a diagonal cannot clip a corner unseen."""
    r, c = a
    dr, dc = b[0] - a[0], b[1] - a[1]
    step_r, step_c = (1 if dr > 0 else -1), (1 if dc > 0 else -1)
    # distance along the segment (0..1) to the next row and column boundary, and between them
    t_r = 0.5 / abs(dr) if dr else math.inf
    t_c = 0.5 / abs(dc) if dc else math.inf
    d_r = 1 / abs(dr) if dr else math.inf
    d_c = 1 / abs(dc) if dc else math.inf
    while True:
        if blocked[r, c]:
            return False
        if (r, c) == b:
            return True
        if abs(t_r - t_c) < 1e-12:  # through a corner: both neighbours are touched
            if blocked[r + step_r, c] or blocked[r, c + step_c]:
                return False
            r, c, t_r, t_c = r + step_r, c + step_c, t_r + d_r, t_c + d_c
        elif t_r < t_c:
            r, t_r = r + step_r, t_r + d_r
        else:
            c, t_c = c + step_c, t_c + d_c


def plan(
    grid: Grid, blocked: np.ndarray, start: tuple[float, float], goal: tuple[float, float]
) -> list[tuple[float, float]]:
    """Waypoints (map metres) from ``start`` to ``goal``, both included; raises NoPath."""
    s, g = grid.cell_of(*start), grid.cell_of(*goal)
    if g is None:
        raise NoPath(f"the goal ({goal[0]:.2f}, {goal[1]:.2f}) is off the map", nav2_codes.GOAL_OUTSIDE_MAP)
    if blocked[g]:
        raise NoPath(
            f"the goal ({goal[0]:.2f}, {goal[1]:.2f}) is in an obstacle or too close to one", nav2_codes.GOAL_OCCUPIED
        )
    if s is None:
        raise NoPath(f"the robot ({start[0]:.2f}, {start[1]:.2f}) is off the map", nav2_codes.START_OUTSIDE_MAP)
    free = ~blocked
    free[s] = True  # a robot that starts grazing an obstacle may still drive away from it
    steps = [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)]
    cost = {s: 0.0}
    came: dict[tuple[int, int], tuple[int, int]] = {}
    frontier = [(0.0, s)]
    while frontier:
        _, cell = heapq.heappop(frontier)
        if cell == g:
            break
        for dr, dc in steps:
            nxt = (cell[0] + dr, cell[1] + dc)
            if not (0 <= nxt[0] < grid.height and 0 <= nxt[1] < grid.width) or not free[nxt]:
                continue
            c = cost[cell] + math.hypot(dr, dc)
            if c < cost.get(nxt, math.inf):
                cost[nxt], came[nxt] = c, cell
                heapq.heappush(frontier, (c + math.hypot(g[0] - nxt[0], g[1] - nxt[1]), nxt))
    if g not in cost:
        raise NoPath(f"no way to ({goal[0]:.2f}, {goal[1]:.2f}): obstacles close it off", nav2_codes.NO_VALID_PATH)
    cells = [g]
    while cells[-1] != s:
        cells.append(came[cells[-1]])
    cells.reverse()
    # keep only the cells a straight drive cannot skip
    kept = [cells[0]]
    for k in range(1, len(cells) - 1):
        if not _line_free(~free, kept[-1], cells[k + 1]):
            kept.append(cells[k])
    kept.append(cells[-1])
    return [start, *(grid.centre(*c) for c in kept[1:-1]), goal]


def length(points: list[tuple[float, float]]) -> float:
    return sum(math.dist(a, b) for a, b in pairwise(points))
