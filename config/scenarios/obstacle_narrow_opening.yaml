# Two boxes flank the straight path with an opening of 0.72 m between them, barely wider than
# the robot (0.60 m); beside them, round the left box, a wide detour. The robot takes one of
# them and keeps it: the chosen opening must not flap between the two.
# World frame W: x east, y north, z up; lengths in m, angles in deg.
name: obstacle_narrow_opening
description: An opening of 0.72 m between two boxes on the path, a wide detour beside it; no flapping between them
seed: 23
# System config files, relative to this file (these are the defaults):
robot_file: ../robot.yaml
camera_file: ../camera.yaml
perception_file: ../perception.yaml
navigation_file: ../navigation.yaml
faults:
  wheel_slip_sigma: 0.02   # relative wheel speed error per 5 ms physics step
  camera_noise_sigma: 2.0
# mmh campaign (and mmh run --varied) draws these per seed.
variations:
  start_xy_m: 0.03         # +- each axis
  start_yaw_deg: 2.0       # +-
  illumination: [0.7, 1.2]
  wheel_slip_sigma: [0.01, 0.04]
  camera_noise_sigma: [1.5, 3.0]
  hand_eye_xyz_m: 0.005    # +- each axis of the true camera mount's error
  hand_eye_rpy_deg: 0.5    # +- each angle
  obstacle_xy_m: 0.10      # +- each axis of every obstacle
  frame_drop_rate: [0.0, 0.03]   # a camera that loses a frame now and then
  # The plant (config/plant.yaml), drawn per seed: +- each, uniform.
  plant_joint_zero_deg: 0.15
  plant_link_length_m: 0.0005
  plant_wheel_radius: 0.003
  plant_wheel_separation: 0.005
  plant_focal: 0.005
  plant_principal_point_px: 2.0
start: {xy: [0.0, 0.0], yaw_deg: 0.0, arm_pose: navigate}
task:
  goal_station: station_b     # stop with its ring 60 cm ahead of the front edge (config/site.yaml)
  max_time_s: 120
world:
  floor: {color_rgb: [128, 128, 124], texture_amplitude: 10, texture_cell_m: 0.02}
  marks:
    - {type: strip, xy: [1.000, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [1.600, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [2.200, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [2.800, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [3.400, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [4.000, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [4.600, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [5.200, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [5.800, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [6.400, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: ring, name: station_b, xy: [7.400, 0.000], outer_radius_m: 0.12, inner_radius_m: 0.06}
  obstacles:
    - {type: box, name: box_left, xy: [3.700, 0.560], yaw_deg: 0.0, size_m: [0.40, 0.40, 0.60], color_rgb: [60, 90, 150]}
    - {type: box, name: box_right, xy: [3.700, -0.660], yaw_deg: 0.0, size_m: [0.40, 0.60, 0.60], color_rgb: [165, 130, 95]}
  stations:
    - {name: station_b, xy: [8.300, 0.000], yaw_deg: 0.0, size_m: [0.50, 1.00, 0.90]}
