# The path's strips were laid 30 cm left of the station's axis (a misplaced tape); only the
# positioning mark (strip and ring) is right. Path following ends on the path, not on the axis: the
# first lateral check fails, the robot backs up along the axis and comes again.
name: dock_retry
description: The path leads in 30 cm left of station B axis; the first lateral check fails, the retry docks
seed: 1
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
  hand_eye_rpy_deg: 0.4    # +- each angle
  frame_drop_rate: [0.0, 0.03]   # a camera that loses a frame now and then
  # The plant (config/plant.yaml), drawn per seed: +- each, uniform.
  plant_joint_zero_deg: 0.15
  plant_link_length_m: 0.0005
  plant_wheel_radius: 0.003
  plant_wheel_separation: 0.005
  plant_focal: 0.005
  plant_principal_point_px: 2.0
# The look-down view measures the docking mark's axis to hundredths of a degree: edges are
# anti-aliased with 4 x 4 subsamples (a sensor integrates light over its pixels; 2 x 2 quantises an
# edge to half a pixel).
sensor:
  supersampling: 4
start: {xy: [0.000, 0.300], yaw_deg: 0.0, arm_pose: navigate}
task:
  goal_station: station_b     # its ring 1 m ahead of the docked base (config/site.yaml docking)
  dock: true
  max_time_s: 150
world:
  floor: {color_rgb: [128, 128, 124], texture_amplitude: 10, texture_cell_m: 0.02}
  marks:
    - {type: strip, xy: [1.000, 0.300], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [1.600, 0.300], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [2.200, 0.300], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [2.800, 0.300], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [3.400, 0.300], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [4.000, 0.300], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [4.600, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: ring, name: station_b, xy: [5.600, 0.000], outer_radius_m: 0.12, inner_radius_m: 0.06}
  stations:
    # Beside the path on the right; the base docks with B on the positioning strip.
    - name: station_b
      xy: [4.750, -0.950]
      yaw_deg: 0.0
      size_m: [1.20, 0.50, 0.90]
      dock:
        pose: {xy: [4.600, 0.000], yaw_deg: 0.0}   # the designated pose of B
        mark: {xy: [4.750, -0.500], yaw_deg: 0.0}  # site docking.mark_xy_m from it
