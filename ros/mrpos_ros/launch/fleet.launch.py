"""A daemon per robot of a fleet, from a YAML list (config/fleet.yaml shows the shape):
ros2 launch mrpos_ros fleet.launch.py fleet:=/etc/mrpos/fleet.yaml

Each robot gets its own namespace (its own, checked, or one derived safely from its robot id:
"robot-1" -> robot_1), token file and map <- target transform; any other daemon parameter may be
set per robot in its entry (typed as the daemon declares it), and what the entries leave out
comes from params_file, as for one robot."""

import yaml
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare
from mrpos_ros.launching import FLEET_KEYS, check_namespace, check_token_file, ros_namespace, typed

SHARE = FindPackageShare("mrpos_ros")
ARGUMENTS = {
    "fleet": (PathJoinSubstitution([SHARE, "config", "fleet.yaml"]), "the robots"),
    "params_file": (PathJoinSubstitution([SHARE, "config", "daemon.yaml"]), "parameters every robot's daemon shares"),
    "use_sim_time": ("false", "take time from /clock (a simulator)"),
    "log_level": ("info", "debug, info, warn, error"),
    "respawn": ("true", "start a daemon again if it dies"),
}


def _daemons(context):
    value = {name: LaunchConfiguration(name).perform(context) for name in ARGUMENTS}
    with open(value["fleet"]) as f:
        fleet = yaml.safe_load(f)
    nodes = []
    for robot in fleet["robots"]:
        robot_id = str(robot["robot_id"])
        own = typed({k: v for k, v in robot.items() if k not in FLEET_KEYS})
        own.setdefault("cursor_file", f"mrpos-{robot_id}.cursor.json")  # one stream position per robot
        namespace = check_namespace(robot["namespace"]) if "namespace" in robot else ros_namespace(robot_id)
        nodes.append(
            Node(
                package="mrpos_ros",
                executable="daemon",
                name="mrpos_daemon",
                namespace=namespace,
                parameters=[value["params_file"], own, {"use_sim_time": value["use_sim_time"].lower() == "true"}],
                remappings=[("/tf", "tf"), ("/tf_static", "tf_static")],
                additional_env={"MRPOS_TOKEN_FILE": check_token_file(str(robot.get("token_file", "")))},
                ros_arguments=["--log-level", value["log_level"]],
                respawn=value["respawn"].lower() == "true",
                respawn_delay=2.0,
                output="screen",
            )
        )
    return nodes


def generate_launch_description():
    return LaunchDescription(
        [
            DeclareLaunchArgument(name, default_value=default, description=why)
            for name, (default, why) in ARGUMENTS.items()
        ]
        + [OpaqueFunction(function=_daemons)]
    )
