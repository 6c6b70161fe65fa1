# Transfer D -> A on the loop site (config/sites/loop.yaml), out of the spur through its merge.
# The robot comes down the loop's west side to the junction's ring, takes the right branch onto the
# spur (ignoring the loop's strips beside it), docks at station D and picks the workpiece onto its
# deck, then drives on out of the spur: where the spur turns back and merges with the loop (a
# merge has no ring), the loop's strips come into view from the side; they do not continue the way
# on and are not followed, and past the merge the loop's strips are. On through the south-west
# corner to A, dock, place on A's fixture. Graded in ground truth along the route driven.
# World frame W: x east, y north, z up; lengths in m, angles in deg.
name: transfer_merge
description: Transfer D -> A on the loop - right at the junction onto the spur, dock at D, pick onto the deck, out of the spur through its merge with the loop, to A, dock, place
seed: 5
site_file: ../sites/loop.yaml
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
start: {xy: [-0.4, 7.0], yaw_deg: 180.0, arm_pose: navigate}
task:
  start_before: junction_1
  jobs:
    - {pick: {station: station_d}, place: {station: station_a}}
  max_time_s: 500
world:
  floor: {color_rgb: [128, 128, 124], texture_amplitude: 10, texture_cell_m: 0.02}
  # The route driven: west, the north-west corner, south to the junction's ring, right onto the
  # spur (a 45 deg kink), south past D, 45 deg back towards the loop, the merge's kink onto the
  # loop where its south-west corner begins, east to A.
  path:
    start: {xy: [-0.4, 7.0], yaw_deg: 180.0}
    segments: [{line_m: 1.6}, {arc_deg: 90, radius_m: 0.8}, {line_m: 1.0}, {kink_deg: -45}, {line_m: 1.0},
               {kink_deg: 45}, {line_m: 2.893}, {kink_deg: 45}, {line_m: 1.0}, {kink_deg: -45},
               {line_m: 0.093}, {arc_deg: 90, radius_m: 0.8}, {line_m: 5.2}]
  branches:
    # The junction's straight branch: the loop's west side, which the spur merges with again.
    - start: {xy: [-2.8, 5.2], yaw_deg: -90.0}
      segments: [{line_m: 4.4}]
    # The rest of the loop: east past A, north past B, west past C to the way in.
    - start: {xy: [3.2, 0.0], yaw_deg: 0.0}
      segments: [{line_m: 2.8}, {arc_deg: 90, radius_m: 0.8}, {line_m: 5.4}, {arc_deg: 90, radius_m: 0.8},
                 {line_m: 6.4}]
  marks:
    # Bottom straight, east: the way in, station A's positioning strip at x = 1.6, its ring at 2.6.
    - {type: strip, xy: [-0.200, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [0.400, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [1.000, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [1.600, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: ring, name: station_a, xy: [2.600, 0.000], outer_radius_m: 0.17, inner_radius_m: 0.085}
    - {type: strip, xy: [3.200, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [3.800, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [4.400, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [5.000, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [5.600, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    # South-east corner (r 0.8 m).
    - {type: strip, xy: [6.306, 0.061], yaw_deg: 22.5, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [6.566, 0.234], yaw_deg: 45.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [6.739, 0.494], yaw_deg: 67.5, length_m: 0.30, width_m: 0.05}
    # East straight, north: station B, passed on the way to C.
    - {type: strip, xy: [6.800, 1.200], yaw_deg: 90.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [6.800, 1.800], yaw_deg: 90.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [6.800, 2.400], yaw_deg: 90.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [6.800, 3.000], yaw_deg: 90.0, length_m: 0.30, width_m: 0.05}
    - {type: ring, name: station_b, xy: [6.800, 4.000], outer_radius_m: 0.12, inner_radius_m: 0.060}
    - {type: strip, xy: [6.800, 4.600], yaw_deg: 90.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [6.800, 5.200], yaw_deg: 90.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [6.800, 5.800], yaw_deg: 90.0, length_m: 0.30, width_m: 0.05}
    # North-east corner.
    - {type: strip, xy: [6.739, 6.506], yaw_deg: 112.5, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [6.566, 6.766], yaw_deg: 135.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [6.306, 6.939], yaw_deg: 157.5, length_m: 0.30, width_m: 0.05}
    # North straight, west: station C.
    - {type: strip, xy: [5.600, 7.000], yaw_deg: 180.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [5.000, 7.000], yaw_deg: 180.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [4.400, 7.000], yaw_deg: 180.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [3.800, 7.000], yaw_deg: 180.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [3.200, 7.000], yaw_deg: 180.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [2.600, 7.000], yaw_deg: 180.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [2.000, 7.000], yaw_deg: 180.0, length_m: 0.30, width_m: 0.05}
    - {type: ring, name: station_c, xy: [1.000, 7.000], outer_radius_m: 0.22, inner_radius_m: 0.110}
    - {type: strip, xy: [0.400, 7.000], yaw_deg: 180.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [-0.200, 7.000], yaw_deg: 180.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [-0.800, 7.000], yaw_deg: 180.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [-1.400, 7.000], yaw_deg: 180.0, length_m: 0.30, width_m: 0.05}
    # North-west corner.
    - {type: strip, xy: [-2.306, 6.939], yaw_deg: 202.5, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [-2.566, 6.766], yaw_deg: 225.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [-2.739, 6.506], yaw_deg: 247.5, length_m: 0.30, width_m: 0.05}
    # West straight, south: the junction's ring, the last mark before the split at y = 5.2.
    - {type: ring, name: junction_1, xy: [-2.800, 5.600], outer_radius_m: 0.27, inner_radius_m: 0.135}
    - {type: strip, xy: [-2.800, 4.750], yaw_deg: -90.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [-2.800, 4.150], yaw_deg: -90.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [-2.800, 3.550], yaw_deg: -90.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [-2.800, 2.950], yaw_deg: -90.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [-2.800, 2.350], yaw_deg: -90.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [-2.800, 1.750], yaw_deg: -90.0, length_m: 0.30, width_m: 0.05}
    # The spur, right at the split: 45 deg out, south past station D, 45 deg back in to merge
    # with the loop at y = 1.193.
    - {type: strip, xy: [-3.118, 4.882], yaw_deg: -135.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [-3.507, 4.200], yaw_deg: -90.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [-3.507, 3.600], yaw_deg: -90.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [-3.507, 3.000], yaw_deg: -90.0, length_m: 0.30, width_m: 0.05}
    - {type: ring, name: station_d, xy: [-3.507, 2.000], outer_radius_m: 0.07, inner_radius_m: 0.035}
    - {type: strip, xy: [-3.118, 1.211], yaw_deg: -45.0, length_m: 0.30, width_m: 0.05}
    # South-west corner, back onto the way in.
    - {type: strip, xy: [-2.739, 0.494], yaw_deg: 292.5, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [-2.566, 0.234], yaw_deg: 315.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [-2.306, 0.061], yaw_deg: 337.5, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [-1.400, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
  stations:
    - name: station_a
      xy: [1.750, -0.950]
      yaw_deg: 0.0
      size_m: [1.20, 0.50, 0.90]
      dock:
        pose: {xy: [1.600, 0.000], yaw_deg: 0.0}    # the designated pose of B
        mark: {xy: [1.750, -0.500], yaw_deg: 0.0}   # site docking.mark_xy_m from it
    - name: station_b
      xy: [7.750, 3.150]
      yaw_deg: 90.0
      size_m: [1.20, 0.50, 0.90]
      dock:
        pose: {xy: [6.800, 3.000], yaw_deg: 90.0}
        mark: {xy: [7.300, 3.150], yaw_deg: 90.0}
    - name: station_c
      xy: [1.850, 7.950]
      yaw_deg: 180.0
      size_m: [1.20, 0.50, 0.90]
      dock:
        pose: {xy: [2.000, 7.000], yaw_deg: 180.0}
        mark: {xy: [1.850, 7.500], yaw_deg: 180.0}
    - name: station_d
      xy: [-4.457, 2.850]
      yaw_deg: -90.0
      size_m: [1.20, 0.50, 0.90]
      dock:
        pose: {xy: [-3.507, 3.000], yaw_deg: -90.0}
        mark: {xy: [-4.007, 2.850], yaw_deg: -90.0}
  workpieces:
    # 6 x 4 x 4 cm on station D's top (0.90 m), tilted 6 deg about its length (raised 2.1 mm so
    # that its lower edge rests on the top), turned 4 deg from the station's axis.
    - {name: workpiece, xyz: [-4.357, 2.850, 0.9021], rpy_deg: [6.0, 0.0, -86.0], size_m: [0.06, 0.04, 0.04],
       color_rgb: [150, 150, 160], top_color_rgb: [40, 80, 200]}
  fixtures:
    # Station A's nest: a 15 x 12 cm green plate, 4 mm thick, along the station turned 2 deg.
    - {name: fixture_a, station: station_a, xyz: [1.750, -0.850, 0.900], yaw_deg: 2.0,
       size_m: [0.15, 0.12, 0.004], color_rgb: [50, 160, 70]}
