"""Which robot a Go that names none is for: exactly one, the nearest free one."""

import pytest

from mrpos.backend.domain.decisions import FleetRobot, choose_robot
from mrpos.backend.domain.errors import Conflict
from mrpos.backend.domain.geometry import Vec3

GOAL = Vec3(1.0, 0.0, 1.0)


def test_the_nearest_free_robot_takes_the_go():
    fleet = [FleetRobot("far", Vec3(4, 0, 4), True), FleetRobot("near", Vec3(1.2, 0, 0.9), True)]
    assert choose_robot(GOAL, fleet).robot_id == "near"


def test_a_driving_robot_is_passed_over_while_another_is_free():
    fleet = [FleetRobot("busy", Vec3(1, 0, 1), False), FleetRobot("free", Vec3(3, 0, 3), True)]
    assert choose_robot(GOAL, fleet).robot_id == "free"


def test_with_every_robot_driving_the_nearest_takes_it_and_ties_go_by_name():
    both_driving = [FleetRobot("b", Vec3(2, 0, 1), False), FleetRobot("a", Vec3(0, 0, 1), False)]
    assert choose_robot(GOAL, both_driving).robot_id == "a"


def test_with_no_robot_known_nobody_is_sent_and_the_answer_says_why():
    # before any robot is localised, a Go every daemon took would send every robot
    with pytest.raises(Conflict, match="no robot has reported a pose") as refused:
        choose_robot(GOAL, [])
    assert "robot_id" in refused.value.detail
