# The pick (§IV): the base stands docked beside station B (within 1 cm and 1 deg of its designated
# pose), the workpiece lies on the station's top tilted by 6 deg, and the camera's true mount is
# 2 cm and 5 deg away from the nominal one the controllers are told. From the top location (the
# camera 40 cm above the station's top, wide zoom) the six neural fuzzy controllers servo the
# camera onto the taught view, then Catch: down to the grasp pose, close, lift.
name: pick_workpiece_ibvs
description: pick_workpiece by the baseline ibvs servo
seed: 1
# System config files, relative to this file (these are the defaults):
robot_file: ../robot.yaml
camera_file: ../camera.yaml
perception_file: ../perception.yaml
navigation_file: ../navigation.yaml
manipulation_file: ../manipulation_ibvs.yaml
faults:
  wheel_slip_sigma: 0.02   # relative wheel speed error per 5 ms physics step
  camera_noise_sigma: 2.0
  # The true camera mount, 2.0 cm and 5.0 deg away from the nominal one.
  hand_eye_error: {xyz: [0.0115, -0.0115, 0.0115], rpy_deg: [2.9, -2.9, 2.9]}
# mmh campaign (and mmh run --varied) draws these per seed.
variations:
  start_xy_m: 0.007        # +- each axis: the docking error, up to 1 cm
  start_yaw_deg: 1.0       # +-
  illumination: [0.7, 1.2]
  camera_noise_sigma: [1.5, 3.0]
  hand_eye_offset_m: 0.02  # the true mount this far from the nominal, in a direction drawn per seed
  hand_eye_angle_deg: 5.0  # and turned by this much about an axis drawn per seed
  # The plant (config/plant.yaml), drawn per seed: +- each, uniform.
  plant_joint_zero_deg: 0.15
  plant_link_length_m: 0.0005
  plant_wheel_radius: 0.003
  plant_wheel_separation: 0.005
  plant_focal: 0.005
  plant_principal_point_px: 2.0
start: {xy: [6.40, 0.00], yaw_deg: 0.0, arm_pose: navigate}
task:
  goal_station: station_b
  start_docked: true          # the base stands at station B's docking pose
  pick: true
  max_time_s: 120
world:
  floor: {color_rgb: [128, 128, 124], texture_amplitude: 10, texture_cell_m: 0.02}
  marks:
    - {type: strip, xy: [6.400, 0.000], yaw_deg: 0.0, length_m: 0.30, width_m: 0.05}
    - {type: ring, name: station_b, xy: [7.400, 0.000], outer_radius_m: 0.12, inner_radius_m: 0.06}
  stations:
    - name: station_b
      xy: [6.55, -0.95]
      yaw_deg: 0.0
      size_m: [1.20, 0.50, 0.90]
      dock:
        pose: {xy: [6.40, 0.00], yaw_deg: 0.0}
        mark: {xy: [6.55, -0.50], yaw_deg: 0.0}
  workpieces:
    # 6 x 4 x 4 cm on the station's top (0.90 m), tilted 6 deg about its length (raised 2.1 mm so
    # that its lower edge rests on the top), turned 4 deg.
    - {name: workpiece, xyz: [6.55, -0.85, 0.9021], rpy_deg: [6.0, 0.0, 4.0], size_m: [0.06, 0.04, 0.04],
       color_rgb: [150, 150, 160], top_color_rgb: [40, 80, 200]}
