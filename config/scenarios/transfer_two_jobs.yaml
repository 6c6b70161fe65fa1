# Two jobs in one run, on one straight line of marks: A -> C, then C -> B. The robot picks the
# workpiece from station A onto its deck, drives on over A's ring to station C, places it on C's
# fixture, picks it from the fixture again at once (the second job picks where the first placed),
# leaves C over its ring and places it on station B's fixture further along the line. Graded in
# ground truth: each job's place within 2 mm and 1 deg of its fixture's designated pose, zero
# collisions. World frame W: x east, y north, z up; lengths in m, angles in deg.
name: transfer_two_jobs
description: Two jobs - A -> C on the line, then from C's fixture on to B's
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
  jobs:
    - {pick: {station: station_a}, place: {station: station_c}}
    - {pick: {station: station_c}, place: {station: station_b}}
  max_time_s: 700
world:
  floor: {color_rgb: [128, 128, 124], texture_amplitude: 10, texture_cell_m: 0.02}
  path:
    start: {xy: [0.0, 0.0], yaw_deg: 0.0}
    segments: [{line_m: 13.2}]
  marks:
    - {type: strip, xy: [1.000, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [1.600, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [2.200, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [2.800, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: ring, name: station_a, xy: [3.800, 0.000], outer_radius_m: 0.17, inner_radius_m: 0.085}
    - {type: strip, xy: [4.400, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [5.000, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [5.600, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [6.200, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [6.800, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [7.400, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: ring, name: station_c, xy: [8.400, 0.000], outer_radius_m: 0.22, inner_radius_m: 0.11}
    - {type: strip, xy: [9.000, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [9.600, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [10.200, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [10.800, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [11.400, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: strip, xy: [12.000, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: ring, name: station_b, xy: [13.000, 0.000], outer_radius_m: 0.12, inner_radius_m: 0.06}
  stations:
    - name: station_a
      xy: [2.950, -0.950]
      yaw_deg: 0.0
      size_m: [1.20, 0.50, 0.90]
      dock:
        pose: {xy: [2.800, 0.000], yaw_deg: 0.0}
        mark: {xy: [2.950, -0.500], yaw_deg: 0.0}
    - name: station_c
      xy: [7.550, -0.950]
      yaw_deg: 0.0
      size_m: [1.20, 0.50, 0.90]
      dock:
        pose: {xy: [7.400, 0.000], yaw_deg: 0.0}
        mark: {xy: [7.550, -0.500], yaw_deg: 0.0}
    - name: station_b
      xy: [12.150, -0.950]
      yaw_deg: 0.0
      size_m: [1.20, 0.50, 0.90]
      dock:
        pose: {xy: [12.000, 0.000], yaw_deg: 0.0}
        mark: {xy: [12.150, -0.500], yaw_deg: 0.0}
  workpieces:
    # 6 x 4 x 4 cm on station A's top (0.90 m), tilted 6 deg about its length (raised 2.1 mm so
    # that its lower edge rests on the top), turned 4 deg.
    - {name: workpiece, xyz: [2.950, -0.850, 0.9021], rpy_deg: [6.0, 0.0, 4.0], size_m: [0.06, 0.04, 0.04],
       color_rgb: [150, 150, 160], top_color_rgb: [40, 80, 200]}
  fixtures:
    # Station C's nest: a 15 x 12 cm green plate, 4 mm thick, turned 2 deg; the workpiece is
    # placed on it, centred and along it.
    - {name: fixture_c, station: station_c, xyz: [7.550, -0.850, 0.900], yaw_deg: 2.0,
       size_m: [0.15, 0.12, 0.004], color_rgb: [50, 160, 70]}
    # Station B's: the same plate turned -3 deg.
    - {name: fixture_b, station: station_b, xyz: [12.150, -0.850, 0.900], yaw_deg: -3.0,
       size_m: [0.15, 0.12, 0.004], color_rgb: [50, 160, 70]}
