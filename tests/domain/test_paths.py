"""How far a robot drives to a goal across its own map (domain/paths.path_length_m), and the
fleet's nearest robot by that length where walls stand between straight-line neighbours."""

import base64
import math
import zlib

import numpy as np
import pytest

from mrpos.backend.domain import paths
from mrpos.backend.domain.decisions import FleetRobot, choose_robot
from mrpos.backend.domain.geometry import Quat, Vec3
from mrpos.backend.domain.robots import RobotMap

IDENTITY = (Vec3(0, 0, 0), Quat(0, 0, 0, 1))


def room(cells: np.ndarray, resolution=0.1) -> RobotMap:
    h, w = cells.shape
    data = base64.b64encode(zlib.compress(cells.astype(np.int8).tobytes())).decode()
    return RobotMap("r1", "map", resolution, w, h, (0.0, 0.0, 0.0), data, IDENTITY, f"d{hash(data)}", 0.0)


def at(mx: float, my: float) -> Vec3:
    """The target-frame (Unity) point of map point (mx, my) under the identity map <- target."""
    return Vec3(-my, 0.0, mx)


def walled() -> RobotMap:
    """10 m x 10 m at 10 cm, a wall along x = 5 m from y = 0 to 8 m: the way round is by y > 8 m."""
    cells = np.zeros((100, 100), np.int8)
    cells[0:80, 50] = 100
    return room(cells)


def test_an_open_floor_measures_the_straight_line_within_the_grid_s_rounding():
    m = room(np.zeros((100, 100), np.int8))
    assert paths.path_length_m(m, at(1.05, 1.05), at(8.05, 1.05)) == pytest.approx(7.0)
    # a diagonal: 8-connected steps of sqrt(2) cells
    assert paths.path_length_m(m, at(1.05, 1.05), at(6.05, 6.05)) == pytest.approx(5 * math.sqrt(2))


def test_a_wall_makes_the_way_round_the_length_and_no_way_none():
    m = walled()
    straight = 2.0  # (4, 1) to (6, 1) through the wall
    around = paths.path_length_m(m, at(4.05, 1.05), at(6.05, 1.05))
    assert around is not None and around > 14.0  # up to y = 8, across, and down again
    assert around > 5 * straight
    closed = np.zeros((100, 100), np.int8)
    closed[:, 50] = 100
    assert paths.path_length_m(room(closed), at(4.05, 1.05), at(6.05, 1.05)) is None
    unknown = np.zeros((100, 100), np.int8)
    unknown[:, 40:60] = -1  # never mapped: not a way the robot knows
    assert paths.path_length_m(room(unknown), at(3.05, 1.05), at(7.05, 1.05)) is None
    assert paths.path_length_m(m, at(-1.0, 1.0), at(6.05, 1.05)) is None  # off the map
    assert paths.path_length_m(m, at(5.05, 1.05), at(6.05, 1.05)) is None  # in the wall


def test_a_large_map_is_searched_coarsened_and_still_finds_a_one_metre_door():
    cells = np.zeros((1000, 1000), np.int8)  # 50 m x 50 m at 5 cm: a million cells
    cells[:, 500] = 100
    cells[600:620, 500] = 0  # a 1 m door at y = 30 m
    m = room(cells, 0.05)
    length = paths.path_length_m(m, at(20.0, 30.5), at(30.0, 30.5))
    assert length == pytest.approx(10.0, abs=0.3)
    # 10 m apart across the wall, 20 m below the door: up to it and down again, in 8-connected
    # steps (twice 20.5 + (sqrt 2 - 1) * 5 m), against twice 21.1 m as the crow flies
    assert 42.0 < paths.path_length_m(m, at(20.0, 10.0), at(30.0, 10.0)) < 46.0


def test_the_fleet_s_nearest_is_by_path_where_a_map_says_and_by_straight_line_elsewhere():
    m = walled()
    goal = at(6.05, 1.05)
    behind_the_wall = FleetRobot("near", at(4.05, 1.05), True)  # 2 m in a straight line, 15+ m by path
    same_side = FleetRobot("far", at(9.05, 5.05), True)  # 5 m away, on the goal's side
    by_line = choose_robot(goal, [behind_the_wall, same_side])
    assert (by_line.robot_id, by_line.measured) == ("near", "straight line")
    chosen = choose_robot(goal, [behind_the_wall, same_side], lambda r: paths.path_length_m(m, r.position, goal))
    assert (chosen.robot_id, chosen.measured) == ("far", "path on its map")
    assert chosen.distance_m == pytest.approx(4 + 3 * (math.sqrt(2) - 1))  # 3 m by 4 m in 8-connected steps
    assert chosen.said() == "nearest free robot, 5.2 m by path on its map"
    # a robot whose map gives no length (no map, or off it) is measured in a straight line, and said
    mixed = choose_robot(goal, [behind_the_wall, same_side], lambda r: None if r.robot_id == "far" else 15.0)
    assert (mixed.robot_id, mixed.measured) == ("far", "straight line")
