# The MRPoS daemon's ROS parameters that robots share, at their defaults (src/mrpos/daemon/config.py
# defines them; tests/daemon/test_ros_package.py keeps this file in step). The backend and, per
# robot, robot_id, target_x/y/z/yaw_deg and cursor_file come from the launch arguments or the fleet
# file instead. A parameter file beats flags and MRPOS_* variables: a copy of your own should hold
# only what you change.
# ros2 launch mrpos_ros daemon.launch.py params_file:=YOUR_COPY, or mrpos daemon --ros-args
# --params-file YOUR_COPY. The token is not here: MRPOS_TOKEN_FILE or MRPOS_TOKEN.
/**/mrpos_daemon:
  ros__parameters:
    # a certificate to trust for an https backend (mrpos serve --tls makes one)
    ca_file: ""
    # nav2: NavigateToPose with status; goal_pose: publish a PoseStamped, status 'sent' only; kachaka: the Kachaka's gRPC API, no ROS
    navigation: "nav2"
    # Nav2's NavigateToPose action
    action_name: "navigate_to_pose"
    # Nav2's NavigateThroughPoses action, for routes
    through_poses_action_name: "navigate_through_poses"
    # the topic of goal_pose mode (relative: in the node's namespace)
    goal_topic: "goal_pose"
    # the robot's map frame
    map_frame: "map"
    # the robot's base frame
    base_frame: "base_link"
    # the image target's frame on /tf_static
    target_frame: "mrpos_target"
    # robot pose reports per second
    pose_rate_hz: 5.0
    # progress reports per second while driving
    progress_rate_hz: 1.0
    # the robot's map (nav_msgs/OccupancyGrid, transient local); '' for none
    map_topic: "map"
    # the robot's planned path (nav_msgs/Path, Nav2's); '' for none
    plan_topic: "plan"
    # planned-path reports per second at most
    path_rate_hz: 2.0
    # the robot's battery (sensor_msgs/BatteryState); '' for none
    battery_topic: "battery_state"
    # the live beacons for RViz (visualization_msgs/MarkerArray, latched); '' for none
    markers_topic: "mrpos_beacons"
    # the Nav2 node whose lifecycle state says Nav2 is active (nav2 mode); '' for none
    lifecycle_node: "bt_navigator"
    # how often to check that the backend still has this map
    map_check_s: 10.0
    # longest wait between reconnections to the backend
    reconnect_max_s: 10.0
    # how far the robot's centre keeps from obstacles: goals closer are refused
    footprint_radius_m: 0.2
