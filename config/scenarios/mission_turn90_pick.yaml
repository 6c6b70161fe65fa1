# The default mission, the whole of it: along strip marks with a 90 deg left turn (0.8 m radius) to
# station B, beside the path on the right, dock there, then pick the workpiece from the station's
# top with the neural fuzzy servo (dock_turn90 is the same run without the pick).
# World frame W: x east, y north, z up; lengths in m, angles in deg.
name: mission_turn90_pick
description: Strip marks along x, a 90 deg left turn on a 0.8 m arc, along y to station B, dock there, pick the workpiece
seed: 2
# System config files, relative to this file (these are the defaults):
robot_file: ../robot.yaml
camera_file: ../camera.yaml
perception_file: ../perception.yaml
navigation_file: ../navigation.yaml
faults:
  wheel_slip_sigma: 0.02   # relative wheel speed error per 5 ms physics step
  camera_noise_sigma: 2.0
  # The true camera mounting differs from the nominal X_EC the software is told.
  hand_eye_error: {xyz: [0.005, -0.003, 0.004], rpy_deg: [0.3, -0.4, 0.2]}
# The simulated camera. These are the defaults, a real hall's camera; 1, 0 or false turns an
# effect off.
sensor:
  supersampling: 4          # subsamples per pixel side at surface edges (4: the docking mark's axis to 0.03 deg)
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
  hand_eye_rpy_deg: 0.4    # +- each angle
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
  goal_station: station_b     # its ring 1 m ahead of the docked base (config/site.yaml docking)
  dock: true
  pick: true                  # once docked: the camera to the top location, the servo, Catch
  max_time_s: 200
world:
  floor: {color_rgb: [128, 128, 124], texture_amplitude: 10, texture_cell_m: 0.02}
  # The curve the marks below were laid along (the run is graded against it, not the chords).
  path:
    start: {xy: [0.0, 0.0], yaw_deg: 0.0}
    segments: [{line_m: 3.0}, {arc_deg: 90, radius_m: 0.8}, {line_m: 4.6}]
  marks:
    - {type: strip, xy: [1.000, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [1.600, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [2.200, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [2.800, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [3.306, 0.061], yaw_deg: 22.5, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [3.566, 0.234], yaw_deg: 45.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [3.739, 0.494], yaw_deg: 67.5, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [3.800, 1.200], yaw_deg: 90.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [3.800, 1.800], yaw_deg: 90.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [3.800, 2.400], yaw_deg: 90.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [3.800, 3.000], yaw_deg: 90.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [3.800, 3.600], yaw_deg: 90.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [3.800, 4.200], yaw_deg: 90.0, length_m: 0.30, width_m: 0.05}
    - {type: ring, name: station_b, xy: [3.800, 5.200], outer_radius_m: 0.12, inner_radius_m: 0.06}
  stations:
    # Beside the path on the right; the base docks with B on the positioning strip.
    - name: station_b
      xy: [4.750, 4.350]
      yaw_deg: 90.0
      size_m: [1.20, 0.50, 0.90]
      dock:
        pose: {xy: [3.800, 4.200], yaw_deg: 90.0}   # the designated pose of B
        mark: {xy: [4.300, 4.350], yaw_deg: 90.0}  # site docking.mark_xy_m from it
  workpieces:
    # 6 x 4 x 4 cm on the station's top (0.90 m) where the site's pick_top_xyz_m looks down from the
    # docked base (0.15 m ahead, 0.85 m right of B), tilted 6 deg about its length, turned 4 deg.
    - {name: workpiece, xyz: [4.650, 4.350, 0.9021], rpy_deg: [6.0, 0.0, 94.0], size_m: [0.06, 0.04, 0.04],
       color_rgb: [150, 150, 160], top_color_rgb: [40, 80, 200]}
