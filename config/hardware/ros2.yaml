# A hardware file for `mmh drive` (and what `mmh serve --hardware` reads): the robot's system
# files and its drivers. Here: a ROS 2 robot whose drivers publish rt/odom (nav_msgs/Odometry),
# rt/joint_states (sensor_msgs/JointState, config/robot.urdf's joint names),
# rt/camera/image_raw + rt/camera/camera_info and rt/gripper/state, and take rt/cmd_vel
# (geometry_msgs/Twist), rt/forward_position_controller/commands (std_msgs/Float64MultiArray),
# rt/gripper/command and rt/camera/zoom. Paths are relative to this file.
robot_file: ../robot.yaml
camera_file: ../camera.yaml
perception_file: ../perception.yaml
navigation_file: ../navigation.yaml
site_file: ../site.yaml
mission_file: ../mission.yaml
mapping_file: ../mapping.yaml
manipulation_file: ../manipulation.yaml
drivers:
  kind: ros2_dds
  domain_id: 0       # ROS_DOMAIN_ID
  lockstep: false    # true: a simulator that steps when the robot asks (mmh sim-robot --lockstep)
  timeout_s: 5.0     # connecting waits this long for the robot (a grab: three frame periods at most)
