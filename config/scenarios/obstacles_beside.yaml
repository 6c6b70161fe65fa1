# A straight run past obstacles standing beside the path: the robot keeps following and maps them.
# World frame W: x east, y north, z up; lengths in m, angles in deg.
name: obstacles_beside
description: Straight path of strip marks with boxes and cylinders of a hall's colours beside it; map them, stop at the ring of station B
seed: 3
faults:
  wheel_slip_sigma: 0.02   # relative wheel speed error per 5 ms physics step
  camera_noise_sigma: 2.0
sensor:
  supersampling: 2
  exposure_s: 0.008
  auto_exposure_tau_s: 0.3
  auto_exposure_target: 0.45
  vignetting: 0.15
  soft_shadows: true
  frame_drop_rate: 0.0
variations:
  start_xy_m: 0.03
  start_yaw_deg: 2.0
  illumination: [0.7, 1.2]
  wheel_slip_sigma: [0.01, 0.04]
  camera_noise_sigma: [1.5, 3.0]
  hand_eye_xyz_m: 0.005
  hand_eye_rpy_deg: 0.5
  frame_drop_rate: [0.0, 0.03]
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
    - {type: strip, xy: [4.000, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [4.600, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [5.200, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [5.800, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [6.400, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: ring, name: station_b, xy: [7.400, 0.000], outer_radius_m: 0.12, inner_radius_m: 0.06}
  obstacles:   # grey, dark, light, cardboard, blue and yellow objects 0.5-0.8 m beside the path
    - {type: box, name: grey_crate, xy: [2.0, 0.65], yaw_deg: 10.0, size_m: [0.40, 0.30, 0.50], color_rgb: [88, 88, 94]}
    - {type: cylinder, name: dark_drum, xy: [2.8, -0.70], radius_m: 0.18, height_m: 0.80, color_rgb: [35, 35, 40]}
    - {type: box, name: cardboard, xy: [3.8, 0.60], yaw_deg: -15.0, size_m: [0.35, 0.35, 0.40], color_rgb: [165, 130, 95]}
    - {type: cylinder, name: blue_barrel, xy: [4.6, 0.75], radius_m: 0.20, height_m: 0.90, color_rgb: [40, 70, 160]}
    - {type: box, name: white_bin, xy: [5.2, -0.65], yaw_deg: 30.0, size_m: [0.30, 0.30, 0.60], color_rgb: [235, 235, 238]}
    - {type: box, name: yellow_case, xy: [6.0, 0.62], yaw_deg: 0.0, size_m: [0.30, 0.45, 0.35], color_rgb: [205, 185, 40]}
  stations:
    - {name: station_b, xy: [8.300, 0.000], yaw_deg: 0.0, size_m: [0.50, 1.00, 0.90]}
