"""One robot's MRPoS daemon: ros2 launch mrpos_ros daemon.launch.py robot_id:=kachaka-1 namespace:=robot1
token_file:=/etc/mrpos/kachaka-1.token backend:=https://mrpos.lab.example target_x:=1.2 target_yaw_deg:=90

The token is read from token_file (MRPOS_TOKEN_FILE), never passed as a parameter: any node on the
ROS graph can read parameters. Under a namespace, /tf and /tf_static are the namespace's own, as
multi-robot Nav2 has them."""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare

ARGUMENTS = {
    "backend": ("http://127.0.0.1:8000", "the MRPoS backend's base URL"),
    "token_file": ("", "a file holding this robot's daemon token (mrpos token create --role daemon --robot ID)"),
    "robot_id": ("robot-1", "this robot's name in the API"),
    "namespace": ("", "the robot's ROS namespace, e.g. robot1"),
    "target_x": ("0.0", "the image target in the map: x, metres"),
    "target_y": ("0.0", "the image target in the map: y, metres"),
    "target_yaw_deg": ("0.0", "the image target in the map: yaw about +z, degrees"),
    "cursor_file": ("mrpos-daemon.cursor.json", "where the daemon keeps its position in the event stream"),
    "params_file": (
        PathJoinSubstitution([FindPackageShare("mrpos_ros"), "config", "daemon.yaml"]),
        "the daemon's other parameters",
    ),
}


PARAMETERS = ("backend", "robot_id", "target_x", "target_y", "target_yaw_deg", "cursor_file")


def generate_launch_description():
    arg = LaunchConfiguration
    daemon = Node(
        package="mrpos_ros",
        executable="daemon",
        name="mrpos_daemon",
        namespace=arg("namespace"),
        parameters=[
            arg("params_file"),
            {
                name: arg(name)
                for name in ("backend", "robot_id", "target_x", "target_y", "target_yaw_deg", "cursor_file")
            },
        ],
        remappings=[("/tf", "tf"), ("/tf_static", "tf_static")],
        additional_env={"MRPOS_TOKEN_FILE": arg("token_file")},
        output="screen",
    )
    return LaunchDescription(
        [
            DeclareLaunchArgument(name, default_value=default, description=why)
            for name, (default, why) in ARGUMENTS.items()
        ]
        + [daemon]
    )
