# One path past station A to station B: the robot must drive over station A's ring (a larger ring,
# the site's code for station A) and stop at station B's.
# World frame W: x east, y north, z up; lengths in m, angles in deg.
name: two_stations
description: Pass the ring of station A, stop at the ring of station B
seed: 4
faults:
  wheel_slip_sigma: 0.02
  camera_noise_sigma: 2.0
  hand_eye_error: {xyz: [0.004, 0.002, -0.003], rpy_deg: [-0.2, 0.3, -0.3]}
# mmh campaign (and mmh run --varied) draws these per seed.
variations:
  start_xy_m: 0.03         # +- each axis
  start_yaw_deg: 2.0       # +-
  illumination: [0.7, 1.2]
  wheel_slip_sigma: [0.01, 0.04]
  camera_noise_sigma: [1.5, 3.0]
  hand_eye_xyz_m: 0.005    # +- each axis of the true camera mount's error
  hand_eye_rpy_deg: 0.5    # +- each angle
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
  goal_station: station_b
  max_time_s: 90
world:
  floor: {color_rgb: [128, 128, 124], texture_amplitude: 10, texture_cell_m: 0.02}
  marks:
    - {type: strip, xy: [1.000, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [1.600, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [2.200, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [2.800, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [3.400, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: ring, name: station_a, xy: [4.100, 0.000], outer_radius_m: 0.17, inner_radius_m: 0.09}
    - {type: strip, xy: [4.800, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [5.400, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [6.000, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [6.600, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [7.200, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: ring, name: station_b, xy: [8.200, 0.000], outer_radius_m: 0.12, inner_radius_m: 0.06}
  stations:
    # Station A stands beside the path (paper Fig. 5), clear of the robot driving past it.
    - {name: station_a, xy: [5.100, 0.950], yaw_deg: 0.0, size_m: [1.00, 0.50, 0.90]}
    - {name: station_b, xy: [9.100, 0.000], yaw_deg: 0.0, size_m: [0.50, 1.00, 0.90]}
