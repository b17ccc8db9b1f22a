"""What the launch files check and derive, kept free of launch itself so that it is tested anywhere.

launch_ros reads a parameter given on the command line or in a dict as YAML: ``robot_id:=1``
arrives as an integer and the daemon's string parameter refuses it, ``target_x:=1`` as an integer
for a double. Every parameter the launch files pass is given its type here. A robot id may hold
``-`` or ``.``, which a ROS namespace may not; a namespace is derived from it safely, and one given
is checked, so that a typo stops the launch with a sentence instead of a node that never starts.
"""

from __future__ import annotations

import re
from pathlib import Path

# the daemon parameters a launch file passes, and their types (DaemonSettings')
PARAMETER_TYPES: dict[str, type] = {
    "backend": str,
    "robot_id": str,
    "target_x": float,
    "target_y": float,
    "target_z": float,
    "target_yaw_deg": float,
    "cursor_file": str,
    "navigation": str,
    "action_name": str,
    "through_poses_action_name": str,
    "goal_topic": str,
    "map_frame": str,
    "target_frame": str,
    "base_frame": str,
    "map_topic": str,
    "plan_topic": str,
    "battery_topic": str,
    "markers_topic": str,
    "lifecycle_node": str,
    "ca_file": str,
    "pose_rate_hz": float,
    "progress_rate_hz": float,
    "path_rate_hz": float,
    "map_check_s": float,
    "reconnect_max_s": float,
    "footprint_radius_m": float,
}
# keys of a fleet entry that are not daemon parameters
FLEET_KEYS = {"namespace", "token_file"}

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def ros_namespace(robot_id: str) -> str:
    """A valid ROS namespace for ``robot_id``: other characters become ``_``, a leading digit gets
    ``r`` before it ("robot-1" -> "robot_1", "1" -> "r1")."""
    name = re.sub(r"[^A-Za-z0-9_]", "_", str(robot_id)).strip("_") or "robot"
    name = re.sub(r"_+", "_", name)
    return name if _NAME.match(name) else f"r{name}"


def check_namespace(namespace: str) -> str:
    """``namespace`` ("" or "robot1" or "/lab/robot1") if ROS accepts it; ValueError saying why."""
    parts = [p for p in str(namespace).strip("/").split("/") if p] if namespace else []
    for part in parts:
        if not _NAME.match(part) or "__" in part:
            raise ValueError(
                f"namespace {namespace!r}: each part must start with a letter or _ and hold only letters, "
                f"digits and single underscores (try {ros_namespace(part)!r})"
            )
    return "/".join(parts)


def check_token_file(path: str) -> str:
    """The token file's path if it holds a token; ValueError saying what to do otherwise."""
    hint = "make one with: mrpos token create --role daemon --name NAME --robot ROBOT_ID > FILE"
    if not path:
        raise ValueError(f"no token_file given: the daemon needs its token ({hint})")
    file = Path(path)
    if not file.is_file():
        raise ValueError(f"token_file {path} does not exist ({hint})")
    if not file.read_text().strip():
        raise ValueError(f"token_file {path} is empty ({hint})")
    return path


def typed(values: dict) -> dict:
    """Parameters as the daemon declares them (YAML's 1 for robot_id becomes "1", 1 for target_x 1.0)."""
    out = {}
    for name, value in values.items():
        kind = PARAMETER_TYPES.get(name)
        if kind is None:
            raise ValueError(f"{name!r} is not a daemon parameter launch files pass ({', '.join(PARAMETER_TYPES)})")
        out[name] = kind(value)
    return out
