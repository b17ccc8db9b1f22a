"""Nav2 Jazzy's error codes as a person reads them, and what the daemon reports of a failure."""

from mrpos.daemon import nav2_codes
from mrpos.daemon.ros_node import failure_text


def test_the_planners_and_the_controllers_codes_are_named():
    assert nav2_codes.describe(208) == "no path to the goal"  # ComputePathToPose NO_VALID_PATH
    assert nav2_codes.describe(306) == "the goal is in an occupied cell"  # ComputePathThroughPoses
    assert nav2_codes.describe(105) == "the robot made no progress (blocked?)"  # FollowPath
    assert nav2_codes.describe(0) is None and nav2_codes.describe(209) is None and nav2_codes.describe(9000) is None


def test_a_failure_says_nav2s_message_else_its_codes_meaning_else_that_it_was_aborted():
    assert failure_text(208, "planner says no") == "planner says no"
    assert failure_text(208, "") == "no path to the goal (Nav2 error 208)"
    assert failure_text(0, "") == "the navigation server aborted the goal"
    assert failure_text(4242, "") == "the navigation server aborted the goal (error 4242)"
