"""One robot's MRPoS daemon: ros2 launch mrpos_ros daemon.launch.py robot_id:=kachaka-1 namespace:=robot1
token_file:=/etc/mrpos/kachaka-1.token backend:=https://mrpos.lab.example target_x:=1.2 target_yaw_deg:=90

The token is read from token_file (MRPOS_TOKEN_FILE), never passed as a parameter: any node on the
ROS graph can read parameters. Under a namespace, /tf and /tf_static are the namespace's own, as
multi-robot Nav2 has them. Every value is typed as the daemon declares it (robot_id:=1 is the
string "1"); a bad namespace or a missing or empty token file stops the launch with the reason."""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare
from mrpos_ros.launching import PARAMETER_TYPES, check_namespace, check_token_file, typed

ARGUMENTS = {
    "backend": ("http://127.0.0.1:8000", "the MRPoS backend's base URL"),
    "token_file": ("", "a file holding this robot's daemon token (mrpos token create --role daemon --robot ID)"),
    "robot_id": ("robot-1", "this robot's name in the API"),
    "namespace": ("", "the robot's ROS namespace, e.g. robot1"),
    "target_x": ("0.0", "the image target in the map: x, metres"),
    "target_y": ("0.0", "the image target in the map: y, metres"),
    "target_z": ("0.0", "the image target in the map: z (height above the floor), metres"),
    "target_yaw_deg": ("0.0", "the image target in the map: yaw about +z, degrees"),
    "cursor_file": ("mrpos-daemon.cursor.json", "where the daemon keeps its position in the event stream"),
    "params_file": (
        PathJoinSubstitution([FindPackageShare("mrpos_ros"), "config", "daemon.yaml"]),
        "the daemon's other parameters",
    ),
    "use_sim_time": ("false", "take time from /clock (a simulator)"),
    "log_level": ("info", "debug, info, warn, error"),
    "respawn": ("true", "start the daemon again if it dies"),
}

# the launch arguments that are daemon parameters (typed as the daemon declares them)
PARAMETERS = [name for name in ARGUMENTS if name in PARAMETER_TYPES]


def _daemon(context):
    value = {name: LaunchConfiguration(name).perform(context) for name in ARGUMENTS}
    token_file = check_token_file(value["token_file"])
    return [
        Node(
            package="mrpos_ros",
            executable="daemon",
            name="mrpos_daemon",
            namespace=check_namespace(value["namespace"]),
            parameters=[
                value["params_file"],
                typed({name: value[name] for name in PARAMETERS}),
                {"use_sim_time": value["use_sim_time"].lower() == "true"},
            ],
            remappings=[("/tf", "tf"), ("/tf_static", "tf_static")],
            additional_env={"MRPOS_TOKEN_FILE": token_file},
            ros_arguments=["--log-level", value["log_level"]],
            respawn=value["respawn"].lower() == "true",
            respawn_delay=2.0,
            output="screen",
        )
    ]


def generate_launch_description():
    return LaunchDescription(
        [
            DeclareLaunchArgument(name, default_value=default, description=why)
            for name, (default, why) in ARGUMENTS.items()
        ]
        + [OpaqueFunction(function=_daemon)]
    )
