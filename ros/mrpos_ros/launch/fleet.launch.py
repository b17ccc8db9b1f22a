"""A daemon per robot of a fleet, from a YAML list (config/fleet.yaml shows the shape):
ros2 launch mrpos_ros fleet.launch.py fleet:=/etc/mrpos/fleet.yaml

Each robot gets its own namespace, robot id, token file and map <- target transform; what the
entries leave out comes from params_file, as for one robot."""

import yaml
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare

SHARE = FindPackageShare("mrpos_ros")
PER_ROBOT = ("robot_id", "target_x", "target_y", "target_z", "target_yaw_deg", "backend", "cursor_file")


def _daemons(context):
    fleet_file = LaunchConfiguration("fleet").perform(context)
    params_file = LaunchConfiguration("params_file").perform(context)
    with open(fleet_file) as f:
        fleet = yaml.safe_load(f)
    nodes = []
    for robot in fleet["robots"]:
        own = {k: robot[k] for k in PER_ROBOT if k in robot}
        own.setdefault("cursor_file", f"mrpos-{robot['robot_id']}.cursor.json")  # one stream position per robot
        nodes.append(
            Node(
                package="mrpos_ros",
                executable="daemon",
                name="mrpos_daemon",
                namespace=robot.get("namespace", robot["robot_id"]),
                parameters=[params_file, own],
                remappings=[("/tf", "tf"), ("/tf_static", "tf_static")],
                additional_env={"MRPOS_TOKEN_FILE": robot["token_file"]},
                output="screen",
            )
        )
    return nodes


def generate_launch_description():
    return LaunchDescription(
        [
            DeclareLaunchArgument(
                "fleet", default_value=PathJoinSubstitution([SHARE, "config", "fleet.yaml"]), description="the robots"
            ),
            DeclareLaunchArgument(
                "params_file",
                default_value=PathJoinSubstitution([SHARE, "config", "daemon.yaml"]),
                description="parameters every robot's daemon shares",
            ),
            OpaqueFunction(function=_daemons),
        ]
    )
