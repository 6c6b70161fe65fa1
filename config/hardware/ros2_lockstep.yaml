# The same as ros2.yaml, lock-step with `mmh sim-robot --lockstep` on the same domain.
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
  lockstep: true     # the simulator steps when the robot asks (mmh sim-robot --lockstep)
  timeout_s: 60.0    # how long one step may take, and connecting
