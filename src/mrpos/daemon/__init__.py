"""The robot-side daemon: follows the backend's events and drives a ROS 2 robot (Nav2) to beacons."""
