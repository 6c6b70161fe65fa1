# Transfer A -> C through a junction. The robot follows the strip marks to station A, docks,
# picks the workpiece onto its deck, leaves A and drives on to the junction's ring, where the marks
# branch: straight on to station B, and right (a 45 deg corner in the tape) to station C. Its route
# through the site graph (config/sites/junction.yaml) says right: it takes that branch, ignores the
# straight branch's strips in view, docks at C and places the workpiece on C's fixture. Graded in
# ground truth along the route driven (a robot that went straight on would be metres off it).
# World frame W: x east, y north, z up; lengths in m, angles in deg.
name: transfer_junction
description: Transfer A -> C through a junction - to A, dock, pick onto the deck, on to the junction, right at its ring to C, dock, place
seed: 3
site_file: ../sites/junction.yaml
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
start: {xy: [-1.2, 0.0], yaw_deg: 0.0, arm_pose: navigate}
task:
  start_before: station_a
  jobs:
    - {pick: {station: station_a}, place: {station: station_c}}
  max_time_s: 400
world:
  floor: {color_rgb: [128, 128, 124], texture_amplitude: 10, texture_cell_m: 0.02}
  # The route driven: the trunk east to the split 0.4 m past the junction's ring, then right.
  path:
    start: {xy: [-1.2, 0.0], yaw_deg: 0.0}
    segments: [{line_m: 5.5}, {kink_deg: -45}, {line_m: 4.6}]
  # The branch straight on to station B: its strips in view at the junction, not to be followed.
  branches:
    - start: {xy: [4.3, 0.0], yaw_deg: 0.0}
      segments: [{line_m: 3.0}]
      strips: {from_m: 0.45, spacing_m: 0.6, to_m: 1.65}
  marks:
    - {type: strip, xy: [-0.200, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [0.400, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [1.000, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [1.600, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: ring, name: station_a, xy: [2.600, 0.000], outer_radius_m: 0.17, inner_radius_m: 0.085}
    - {type: strip, xy: [3.200, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    # The junction's ring: the last mark before the split.
    - {type: ring, name: junction_1, xy: [3.900, 0.000], outer_radius_m: 0.27, inner_radius_m: 0.135}
    # The right branch, along -45 deg from the split at (4.3, 0).
    - {type: strip, xy: [4.618, -0.318], yaw_deg: -45.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [5.042, -0.742], yaw_deg: -45.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [5.467, -1.167], yaw_deg: -45.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [5.891, -1.591], yaw_deg: -45.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [6.315, -2.015], yaw_deg: -45.0, length_m: 0.30, width_m: 0.05}
    - {type: ring, name: station_c, xy: [7.022, -2.722], outer_radius_m: 0.22, inner_radius_m: 0.11}
    # Station B's ring at the end of the straight branch.
    - {type: ring, name: station_b, xy: [7.000, 0.000], outer_radius_m: 0.12, inner_radius_m: 0.06}
  stations:
    - name: station_a
      xy: [1.750, -0.950]
      yaw_deg: 0.0
      size_m: [1.20, 0.50, 0.90]
      dock:
        pose: {xy: [1.600, 0.000], yaw_deg: 0.0}    # the designated pose of B
        mark: {xy: [1.750, -0.500], yaw_deg: 0.0}   # site docking.mark_xy_m from it
    - name: station_c
      xy: [5.750, -2.793]
      yaw_deg: -45.0
      size_m: [1.20, 0.50, 0.90]
      dock:
        pose: {xy: [6.315, -2.015], yaw_deg: -45.0}
        mark: {xy: [6.068, -2.475], yaw_deg: -45.0}
  workpieces:
    # 6 x 4 x 4 cm on station A's top (0.90 m), tilted 6 deg about its length (raised 2.1 mm so
    # that its lower edge rests on the top), turned 4 deg.
    - {name: workpiece, xyz: [1.750, -0.850, 0.9021], rpy_deg: [6.0, 0.0, 4.0], size_m: [0.06, 0.04, 0.04],
       color_rgb: [150, 150, 160], top_color_rgb: [40, 80, 200]}
  fixtures:
    # Station C's nest: a 15 x 12 cm green plate, 4 mm thick, along the station turned 2 deg.
    - {name: fixture_c, station: station_c, xyz: [5.820, -2.722, 0.900], yaw_deg: -43.0,
       size_m: [0.15, 0.12, 0.004], color_rgb: [50, 160, 70]}
