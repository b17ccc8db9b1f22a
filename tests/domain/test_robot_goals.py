"""Goals checked against the robot's own map before it is sent (domain/robots.goal_refusal)."""

import base64
import math
import zlib

import numpy as np
import pytest

from mrpos.backend.domain.geometry import Quat, Vec3
from mrpos.backend.domain.robots import RobotMap, goal_refusal, map_point

SHIFTED = (Vec3(0.5, 0, 0), Quat(0, 0, 0, 1))


def grid_map(radius=0.2, map_from_target=SHIFTED) -> RobotMap:
    # 2.5 m x 2 m at 5 cm from (-1, -2): an obstacle over x -0.5..0.5, y -1.5..-1.0; row 0 unknown
    cells = np.zeros((40, 50), np.int8)
    cells[10:20, 10:30] = 100
    cells[0, :] = -1
    data = base64.b64encode(zlib.compress(cells.tobytes())).decode()
    return RobotMap("r1", "map", 0.05, 50, 40, (-1.0, -2.0, 0.0), data, map_from_target, "d", 0.0, radius)


def unity_at(mx, my):
    """The target-frame (Unity) point that lands on map (mx, my) under grid_map's transform."""
    rx, ry = mx - 0.5, my  # ROS target frame
    return Vec3(-ry, 0.0, rx)  # ROS (x, y, z) = Unity (z, -x, y)


def test_a_target_point_lands_in_the_map_through_unity_to_ros_and_map_from_target():
    assert map_point(grid_map(), Vec3(1.25, 0.0, -0.5)) == pytest.approx((0.0, -1.25))
    # a quarter turn about +z: ROS target x becomes map y
    quarter = Quat(0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4))  # ROS axes: about +z
    turned = grid_map(map_from_target=(Vec3(0, 0, 0), quarter))
    assert map_point(turned, Vec3(0.0, 0.0, 1.0)) == pytest.approx((0.0, 1.0), abs=1e-9)


def test_goals_in_free_cells_are_fine_and_the_others_say_why():
    m = grid_map()
    assert goal_refusal(m, unity_at(1.2, -0.5)) is None
    assert "is in an obstacle" in goal_refusal(m, unity_at(0.0, -1.25))
    assert "closer to an obstacle than the robot's footprint (0.2 m)" in goal_refusal(m, unity_at(0.6, -1.25))
    assert goal_refusal(grid_map(radius=0.05), unity_at(0.6, -1.25)) is None  # a smaller robot fits
    assert "has not mapped" in goal_refusal(m, unity_at(1.2, -1.97))
    assert "is outside it" in goal_refusal(m, unity_at(5.0, 5.0))


def test_a_point_far_off_the_map_is_outside_it_even_where_the_arithmetic_overflows():
    # found by schemathesis: a beacon at 1e300 m made GET /v1/robots and its Go answer 500 (floor(inf))
    m = grid_map()
    for far in (Vec3(1e300, 0.0, -1e300), Vec3(-1e308, 0.0, 1e308), Vec3(0.0, 0.0, 1e308)):
        assert goal_refusal(m, far).endswith("is outside it")
