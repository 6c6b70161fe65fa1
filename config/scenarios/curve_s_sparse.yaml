# An S-curve of two 1 m arcs (90 deg right, then 90 deg left), marks every 0.9 m
# The marks are laid along `world.path`, the curve the run is graded against. Robot, camera,
# floor and faults as in straight.yaml (the hand-eye error is drawn by mmh campaign).
# World frame W: x east, y north, z up; lengths in m, angles in deg.
name: curve_s_sparse
description: An S-curve of two 1 m arcs (90 deg right, then 90 deg left), marks every 0.9 m
seed: 17
# System config files, relative to this file (these are the defaults):
robot_file: ../robot.yaml
camera_file: ../camera.yaml
perception_file: ../perception.yaml
navigation_file: ../navigation.yaml
faults:
  wheel_slip_sigma: 0.02   # relative wheel speed error per 5 ms physics step
  camera_noise_sigma: 2.0
# The simulated camera. These are the defaults, a real hall's camera; 1, 0 or false turns an
# effect off.
sensor:
  supersampling: 2          # subsamples per pixel side at surface edges
  exposure_s: 0.008         # motion blur from the camera's motion during the exposure
  auto_exposure_tau_s: 0.3  # the exposure follows a change of light with this lag
  auto_exposure_target: 0.45
  vignetting: 0.15          # light lost at the image corners
  soft_shadows: true        # contact shadows at the feet of obstacles
  frame_drop_rate: 0.0      # probability that a frame is lost
  # stalls: [{at_s: 8.0, duration_s: 1.5}]   # the camera delivers nothing for a while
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
  goal_station: station_b     # stop with its ring 60 cm ahead of the front edge (config/site.yaml)
  max_time_s: 120
world:
  floor: {color_rgb: [128, 128, 124], texture_amplitude: 10, texture_cell_m: 0.02}
  path:
    start: {xy: [0.0, 0.0], yaw_deg: 0.0}
    segments:
      - {line_m: 1.6}
      - {arc_deg: -90, radius_m: 1}
      - {arc_deg: 90, radius_m: 1}
      - {line_m: 2.4}
    strips: {from_m: 1.0, spacing_m: 0.9, to_m: 5.242}
    ring: {name: station_b, at_m: 6.142, outer_radius_m: 0.12}
    station: {name: station_b, at_m: 7.042, size_m: [0.50, 1.00, 0.90]}
