"""The robot side as a ROS developer meets it: the mrpos_ros package builds with colcon, its launch
and parameter files hold what they must (launch and launch_ros have no PyPI wheels, so the launch
files are read, not run), and a daemon under a namespace, with its parameters from a YAML file and
--ros-args, drives a namespaced robot and answers parameter requests from another node."""

from __future__ import annotations

import ast
import math
import os
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml

from mrpos.daemon.config import DaemonSettings
from mrpos.daemon.ros_params import NO_ROS, SECRET
from tests.support.corpus import REPO
from tests.support.ros import make_world, posed, stop_world

PACKAGE = REPO / "ros" / "mrpos_ros"
FROM_LAUNCH = {"backend", "robot_id", "target_x", "target_y", "target_z", "target_yaw_deg", "cursor_file"}
NAMESPACED = ["-r", "__ns:=/robot1", "-r", "/tf:=tf", "-r", "/tf_static:=tf_static"]


def test_colcon_builds_the_package_and_its_entry_points_run(tmp_path):
    colcon = Path(sys.executable).with_name("colcon")
    build = subprocess.run(
        [str(colcon), "--log-base", "log", "build", "--base-paths", str(REPO / "ros")]
        + ["--build-base", "build", "--install-base", "install"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert build.returncode == 0, build.stdout[-3000:] + build.stderr[-3000:]
    installed = tmp_path / "install" / "mrpos_ros"
    share = installed / "share" / "mrpos_ros"
    assert (installed / "share" / "ament_index" / "resource_index" / "packages" / "mrpos_ros").is_file()
    assert {p.name for p in (share / "launch").iterdir()} == {"daemon.launch.py", "fleet.launch.py"}
    assert {p.name for p in (share / "config").iterdir()} == {"daemon.yaml", "fleet.yaml"}
    [site] = (installed / "lib").glob("python3*/site-packages")
    env = {**os.environ, "PYTHONPATH": str(site)}
    for executable, words in (("daemon", "--robot-id"), ("sim_robot", "--linear-speed")):
        run = subprocess.run(
            [str(installed / "lib" / "mrpos_ros" / executable), "--help"], env=env, capture_output=True, text=True
        )
        assert run.returncode == 0 and words in run.stdout, run.stdout + run.stderr
    # ros2 run starts the script with the interpreter colcon ran under (its shebang): that one must
    # import mrpos, which is why a system Jazzy builds from the venv's colcon (docs/robots.md)
    script = installed / "lib" / "mrpos_ros" / "daemon"
    assert script.read_text().splitlines()[0] == f"#!{sys.executable}"
    # an interpreter without mrpos says what to install instead of a traceback
    bare = subprocess.run(
        [
            sys._base_executable,
            "-I",
            "-c",
            f"import sys; sys.path.insert(0, {str(site)!r}); "
            "sys.argv = ['daemon', '--help']; from mrpos_ros.entry import daemon; daemon()",
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert bare.returncode != 0 and "pip install mrpos" in bare.stderr and "Traceback" not in bare.stderr, bare.stderr


def test_package_xml_is_format_3_with_the_robot_sides_dependencies():
    root = ET.parse(PACKAGE / "package.xml").getroot()
    assert root.tag == "package" and root.get("format") == "3"
    assert root.findtext("name") == "mrpos_ros"
    depends = {e.text for e in root.iter("exec_depend")}
    assert {"rclpy", "geometry_msgs", "nav2_msgs", "tf2_msgs", "action_msgs", "nav_msgs"} <= depends
    assert root.find("export/build_type").text == "ament_python"


def _declared(launch: Path) -> set[str]:
    """The launch arguments a launch file declares in its ARGUMENTS table, read from its source."""
    tree = ast.parse(launch.read_text())
    assert any(isinstance(n, ast.FunctionDef) and n.name == "generate_launch_description" for n in tree.body)
    for node in tree.body:
        if isinstance(node, ast.Assign) and getattr(node.targets[0], "id", None) == "ARGUMENTS":
            assert isinstance(node.value, ast.Dict)
            return {k.value for k in node.value.keys if isinstance(k, ast.Constant)}
    return set()


def test_the_launch_files_take_what_one_robot_and_a_fleet_need():
    arguments = _declared(PACKAGE / "launch" / "daemon.launch.py")
    wanted = {"backend", "token_file", "robot_id", "namespace", "target_x", "target_y", "target_z", "target_yaw_deg"}
    assert wanted <= arguments
    daemon_source = (PACKAGE / "launch" / "daemon.launch.py").read_text()
    fleet_source = (PACKAGE / "launch" / "fleet.launch.py").read_text()
    for source in (daemon_source, fleet_source):
        assert 'executable="daemon"' in source and 'name="mrpos_daemon"' in source
        assert '("/tf", "tf")' in source and '("/tf_static", "tf_static")' in source  # TF in the namespace
        assert "MRPOS_TOKEN_FILE" in source and '"token"' not in source  # never a parameter
    fleet = yaml.safe_load((PACKAGE / "config" / "fleet.yaml").read_text())
    ids = [r["robot_id"] for r in fleet["robots"]]
    assert len(ids) == len(set(ids)) >= 2 and all("token_file" in r for r in fleet["robots"])


def test_the_shipped_parameter_file_is_every_shared_setting_at_its_default():
    [(key, node)] = yaml.safe_load((PACKAGE / "config" / "daemon.yaml").read_text()).items()
    assert key == "/**/mrpos_daemon"
    shipped = node["ros__parameters"]
    shared = set(DaemonSettings.model_fields) - SECRET - NO_ROS - FROM_LAUNCH
    assert set(shipped) == shared
    for name, value in shipped.items():
        assert value == DaemonSettings.model_fields[name].default, name


def _parameters(node, service_ns: str, names: list[str]):
    import rclpy
    from rcl_interfaces.srv import DescribeParameters, GetParameters, ListParameters, SetParameters

    def call(kind, suffix, request):
        client = node.create_client(kind, f"{service_ns}/{suffix}")
        assert client.wait_for_service(timeout_sec=10), f"no {service_ns}/{suffix}"
        future = client.call_async(request)
        rclpy.spin_until_future_complete(node, future, timeout_sec=10)
        return future.result()

    values = call(GetParameters, "get_parameters", GetParameters.Request(names=names)).values
    listed = call(ListParameters, "list_parameters", ListParameters.Request()).result.names
    described = call(DescribeParameters, "describe_parameters", DescribeParameters.Request(names=names)).descriptors
    from rcl_interfaces.msg import Parameter, ParameterValue

    attempt = SetParameters.Request(
        parameters=[Parameter(name="robot_id", value=ParameterValue(type=4, string_value="x"))]
    )
    refused = call(SetParameters, "set_parameters", attempt).results[0]
    return values, listed, described, refused


@pytest.fixture
def namespaced_world(tmp_path, ros_env):
    daemon_ros = ["--ros-args", *NAMESPACED, "--params-file", str(PACKAGE / "config" / "daemon.yaml")]
    daemon_ros += ["-p", "robot_id:=fleet-1", "-p", "target_x:=0.5", "-p", "target_yaw_deg:=30"]
    w = make_world(tmp_path, sim_args=["--ros-args", *NAMESPACED], daemon_args=daemon_ros)
    yield w
    stop_world(w)


def test_a_namespaced_daemon_takes_its_parameters_from_ros_and_drives_a_namespaced_robot(namespaced_world):
    import rclpy

    world = namespaced_world
    with world.client() as c:
        half = math.radians(45) / 2
        rot = {"x": 0.0, "y": math.sin(half), "z": 0.0, "w": math.cos(half)}
        b = c.post("/v1/beacons", json={"position": {"x": 0.4, "y": 0.0, "z": 0.9}, "rotation": rot}).json()
        nav = c.post(f"/v1/beacons/{b['id']}/go").json()
        done = world.wait_status(c, nav["id"], {"succeeded", "failed", "rejected"})
        assert done["status"] == "succeeded" and done["robot_id"] == "fleet-1"  # -p beat --robot-id
        [goal] = world.goals()
        assert goal["x"] == pytest.approx(0.5 + 0.9 * math.cos(math.radians(30)) + 0.4 * math.sin(math.radians(30)))
        deadline = time.monotonic() + 10
        while not [r for r in posed(c) if r["robot_id"] == "fleet-1"]:
            assert time.monotonic() < deadline, "the namespaced robot's pose never came (TF in the namespace)"
            time.sleep(0.2)

    rclpy.init()
    node = rclpy.create_node("mrpos_test_parameters")
    try:
        names = ["robot_id", "navigation", "target_x", "pose_rate_hz", "map_topic"]
        values, listed, described, refused = _parameters(node, "/robot1/mrpos_daemon", names)
    finally:
        node.destroy_node()
        rclpy.shutdown()
    got = dict(zip(names, values, strict=True))
    assert got["robot_id"].string_value == "fleet-1" and got["navigation"].string_value == "nav2"
    assert got["target_x"].double_value == 0.5 and got["pose_rate_hz"].double_value == 5.0
    assert got["map_topic"].string_value == "map"  # relative: /robot1/map
    assert "token" not in listed and "token_file" not in listed and "robot_id" in listed
    robot_id = described[0]
    assert robot_id.read_only and "name in the API" in robot_id.description
    assert described[3].floating_point_range[0].to_value == 5.0
    assert not refused.successful
    assert "[robot1.mrpos_daemon]" in world.daemon.text()  # logged through the node's logger


@pytest.fixture
def launching():
    sys.path.insert(0, str(PACKAGE))
    try:
        from mrpos_ros import launching

        yield launching
    finally:
        sys.path.remove(str(PACKAGE))


def test_launch_files_type_every_daemon_parameter_as_the_daemon_declares_it(launching):
    """launch_ros reads ``robot_id:=1`` as YAML, an int the daemon's string parameter refuses."""
    ros = set(DaemonSettings.model_fields) - SECRET - NO_ROS
    assert set(launching.PARAMETER_TYPES) == ros
    for name, kind in launching.PARAMETER_TYPES.items():
        declared = DaemonSettings.model_fields[name].annotation
        assert kind is (float if declared is float else str), name
    assert launching.typed({"robot_id": 1, "target_x": 1, "backend": "http://b"}) == {
        "robot_id": "1",
        "target_x": 1.0,
        "backend": "http://b",
    }
    with pytest.raises(ValueError, match="'token' is not a daemon parameter"):
        launching.typed({"token": "secret"})  # never a parameter: the graph can read parameters


def test_namespaces_are_derived_safely_from_robot_ids_and_checked_when_given(launching):
    assert launching.ros_namespace("robot-1") == "robot_1"
    assert launching.ros_namespace("kachaka.lab-2") == "kachaka_lab_2"
    assert launching.ros_namespace("1") == "r1"
    for ok in ("", "robot1", "/lab/robot1"):
        launching.check_namespace(ok)
    for bad in ("robot-1", "1robot", "lab//x y"):
        with pytest.raises(ValueError, match="namespace"):
            launching.check_namespace(bad)


def test_a_missing_or_empty_token_file_stops_the_launch_with_what_to_do(launching, tmp_path):
    with pytest.raises(ValueError, match="no token_file given"):
        launching.check_token_file("")
    with pytest.raises(ValueError, match="does not exist"):
        launching.check_token_file(str(tmp_path / "nothing"))
    (tmp_path / "empty").write_text("\n")
    with pytest.raises(ValueError, match="is empty.*mrpos token create"):
        launching.check_token_file(str(tmp_path / "empty"))
    (tmp_path / "t").write_text("abc\n")
    assert launching.check_token_file(str(tmp_path / "t")) == str(tmp_path / "t")
    # and the daemon itself says so rather than starting without a token
    with pytest.raises(ValueError, match="is empty"):
        DaemonSettings(token_file=tmp_path / "empty")


def test_the_example_fleet_launches_as_written(launching):
    fleet = yaml.safe_load((PACKAGE / "config" / "fleet.yaml").read_text())
    for robot in fleet["robots"]:
        launching.typed({k: v for k, v in robot.items() if k not in launching.FLEET_KEYS})
        launching.check_namespace(robot.get("namespace", launching.ros_namespace(robot["robot_id"])))
