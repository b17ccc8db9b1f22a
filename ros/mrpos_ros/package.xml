<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>mrpos_ros</name>
  <version>0.1.0</version>
  <description>
    The robot side of MRPoS as a ROS 2 package: the daemon that follows the MRPoS backend's events and
    sends Nav2 goals and beacon frames, and a simulated Nav2 robot. The code is the mrpos Python
    distribution's (pip install mrpos, or the repository's ops/setup.sh); this package gives it
    ros2 run entry points, launch files and parameter files.
  </description>
  <maintainer email="maintainers@mrpos.invalid">MRPoS maintainers</maintainer>
  <license>MIT</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>nav2_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>action_msgs</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
