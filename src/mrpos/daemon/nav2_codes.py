"""Nav2 Jazzy's navigation error codes as a person reads them.

Jazzy's NavigateToPose and NavigateThroughPoses results define only NONE = 0: bt_navigator copies
into ``error_code`` the lowest non-zero code its behaviour tree's nodes left on the blackboard
(``error_code_names``: by default compute_path_error_code and follow_path_error_code, see
nav2_behavior_tree's bt_action_server_impl.hpp, populateErrorCode) and leaves ``error_msg``
empty. The codes are those of the tree's actions (nav2_msgs/action, branch jazzy):
ComputePathToPose 200-208, ComputePathThroughPoses 300-309, FollowPath 100-107. A goal that
was preempted, or refused because another navigator was running, ends aborted with code 0.
"""

from __future__ import annotations

NONE = 0
# ComputePathToPose
PATH_UNKNOWN, START_OUTSIDE_MAP, GOAL_OUTSIDE_MAP, GOAL_OCCUPIED, NO_VALID_PATH = 200, 203, 204, 206, 208
# ComputePathThroughPoses: the same meanings a hundred higher
THROUGH_POSES = 100
# FollowPath
FAILED_TO_MAKE_PROGRESS = 105

_PLANNER = {
    0: "the planner failed",
    1: "no such planner",
    2: "the planner could not transform the poses (TF)",
    3: "the robot is outside the map",
    4: "the goal is outside the map",
    5: "the robot stands in an occupied cell",
    6: "the goal is in an occupied cell",
    7: "the planner timed out",
    8: "no path to the goal",
    9: "no stops were given",
}
_CONTROLLER = {
    100: "the controller failed",
    101: "no such controller",
    102: "the controller could not transform the path (TF)",
    103: "the path was invalid",
    104: "the controller ran out of patience",
    105: "the robot made no progress (blocked?)",
    106: "the controller found no valid command",
    107: "the controller timed out",
}


def describe(code: int) -> str | None:
    """What a Jazzy navigation error code means, or None for 0 and codes Jazzy does not define."""
    if code in _CONTROLLER:
        return _CONTROLLER[code]
    if 200 <= code <= 208 or 300 <= code <= 309:
        return _PLANNER.get(code % 100)
    return None
