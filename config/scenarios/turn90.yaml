# A path of strip marks with a 90 deg left turn (0.8 m radius) to station B.
# World frame W: x east, y north, z up; lengths in m, angles in deg.
name: turn90
description: Strip marks along x, a 90 deg left turn on a 0.8 m arc, then along y to the ring of station B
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
# The plant: the simulated robot's true physics, apart from the nominal files above (only the
# simulator reads it). plant_file is read first (this is the default), then the keys below over
# it; these are its values, every key listed.
plant_file: ../plant.yaml
plant:
  arm:
    joint_zero_offsets_deg: [0.06, -0.08, 0.07, -0.05, 0.08, -0.04]  # true = encoder + this
    link_length_errors_m: [0.0, 0.0004, -0.0005, 0.0003, 0.0, -0.0002]
    encoder_resolution_deg: 0.0055
    backlash_deg: 0.02
    sag_deg_per_m: 0.02
    tracking_lag_s: 0.004
    ring_deg: 0.02
    ring_hz: 8.0
    ring_decay_s: 0.06
  base:
    wheel_radius_errors: [0.002, -0.0015]   # relative, left and right
    wheel_separation_error: 0.004
    deadband_mps: 0.002
    tilt_deg_per_m: 0.05
    caster_swivel_deg: 0.2
    caster_swivel_m: 0.03
  camera:
    focal_error: 0.003
    principal_point_error_px: [1.2, -0.8]
    distortion_residual: [0.004, 0.0, 0.0, 0.0, 0.0]
    zoom_repeatability: 0.001
    latency_frames: 1
    rolling_shutter_s: 0.03
    response_gamma: 1.0
  gripper:
    fingers_in_view: true
    finger_rgb: [70, 72, 78]
    finger_size_error_m: [0.0003, -0.0002, 0.0005]
  tool_error: {xyz: [0.0005, -0.0003, 0.0004], rpy_deg: [0.1, -0.1, 0.05]}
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
  # The plant, drawn per seed in place of the values above (+- each, uniform).
  plant_joint_zero_deg: 0.15       # each joint's zero
  plant_link_length_m: 0.0005      # each joint origin's length
  plant_wheel_radius: 0.003        # each wheel's radius, relative
  plant_wheel_separation: 0.005    # relative
  plant_focal: 0.005               # relative
  plant_principal_point_px: 2.0    # each axis
  # mark_wear: [0.0, 0.1]          # the marks' wear (world.mark_wear), drawn per seed
  # The plant's dynamics, drawn per seed in [low, high] in place of plant: above (not drawn in
  # the shipped scenarios yet):
  # plant_tracking_lag_s: [0.002, 0.01]
  # plant_ring_deg: [0.0, 0.04]
  # plant_tilt_deg_per_m: [0.0, 0.1]
  # plant_caster_swivel_deg: [-0.4, 0.4]
  # plant_response_gamma: [0.8, 1.25]
# A run succeeds when the robot's outcome is the task's and, in the simulator's ground truth, these
# held (the defaults; the robot's own verdict is reported beside the grade).
tolerances:
  stop_m: 0.05               # the stop before the ring, along and across the path
  dock_longitudinal_m: 0.005
  dock_lateral_m: 0.010
  dock_yaw_deg: 0.5
  grasp_position_m: 0.002    # the tool point at the close against the true grasp pose
  grasp_angle_deg: 1.0
# A pick task teaching itself (no task.reference_file): the person guiding the fingers onto the
# target location misses it by this much (directions drawn from the seed). The defaults:
teaching:
  placing_error_m: 0.0005
  placing_error_deg: 0.2
  # A docking task's commissioning stands the base on the station's docking pose within this
  # and teaches the look-down measurement's offset there (what the arm's errors do to it).
  dock_placing_error_m: 0.0005
  dock_placing_error_deg: 0.02
start: {xy: [0.0, 0.0], yaw_deg: 0.0, arm_pose: navigate}
task:
  goal_station: station_b     # stop with its ring 60 cm ahead of the front edge (config/site.yaml)
  max_time_s: 90
world:
  floor: {color_rgb: [128, 128, 124], texture_amplitude: 10, texture_cell_m: 0.02}
  # A glossy (epoxy) floor mirrors the ceiling's lights (strength: grey levels added at a
  # highlight's centre before the exposure; the robot then needs perception.yaml's
  # obstacles.floor_model.glare_white, else the highlights are mapped as obstacles):
  # floor: {color_rgb: [128, 128, 124], texture_amplitude: 10, texture_cell_m: 0.02,
  #         glare: {strength: 80, shininess: 300, light_spacing_m: 3.0, light_height_m: 4.5, light_origin_xy_m: [0, 0]}}
  # Worn tape: the share of each strip's and ring's area scuffed through to the floor (4-10 mm
  # bites drawn per run), half of it the share its colour fades towards the floor's. 0: new tape.
  mark_wear: 0.0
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
    - {name: station_b, xy: [3.800, 6.100], yaw_deg: 90.0, size_m: [0.50, 1.00, 0.90]}
