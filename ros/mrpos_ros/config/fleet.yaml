# ros2 launch mrpos_ros fleet.launch.py fleet:=THIS_FILE — one daemon per entry.
# token_file: that robot's token (mrpos token create --role daemon --name NAME --robot ROBOT_ID).
# target_*: where the image target lies in that robot's map (ROS axes, metres, degrees).
robots:
  - robot_id: robot1
    namespace: robot1
    token_file: /etc/mrpos/robot1.token
    target_x: 0.0
    target_y: 0.0
    target_yaw_deg: 0.0
  - robot_id: robot2
    namespace: robot2
    token_file: /etc/mrpos/robot2.token
    target_x: 1.5
    target_y: -0.5
    target_yaw_deg: 90.0
