# The mobile manipulator: differential-drive base and 6-DOF vertical articulated arm.
# Frames: B on the floor midway between the drive wheels (x forward, y left, z up), E the arm's
# flange, C the camera's optical frame (x right, y down, z forward). Lengths in m, angles in deg.
base:
  wheel_separation_m: 0.50
  length_m: 0.80
  width_m: 0.60
  height_m: 0.80             # deck height; the arm stands on it
  footprint_center_x_m: 0.0  # footprint centre along x_B: front edge at +0.40 m
  max_wheel_speed_mps: 0.60
  max_wheel_accel_mps2: 1.0

arm:
  mount: {xyz: [0.15, 0.0, 0.80], rpy_deg: [0, 0, 0]}  # arm base in B, on the deck
  # Each joint: the fixed transform from the previous joint's frame, then a rotation about `axis`.
  joints:
    - {name: waist,    axis: z, origin: {xyz: [0, 0, 0.00], rpy_deg: [0, 0, 0]}, limits_deg: [-170, 170], max_speed_deg_s: 60}
    - {name: shoulder, axis: y, origin: {xyz: [0, 0, 0.10], rpy_deg: [0, 0, 0]}, limits_deg: [-110, 110], max_speed_deg_s: 60}
    - {name: elbow,    axis: y, origin: {xyz: [0, 0, 0.55], rpy_deg: [0, 0, 0]}, limits_deg: [-150, 150], max_speed_deg_s: 60}
    - {name: forearm,  axis: z, origin: {xyz: [0, 0, 0.50], rpy_deg: [0, 0, 0]}, limits_deg: [-180, 180], max_speed_deg_s: 90}
    - {name: wrist,    axis: y, origin: {xyz: [0, 0, 0.00], rpy_deg: [0, 0, 0]}, limits_deg: [-150, 150], max_speed_deg_s: 90}
    - {name: flange,   axis: z, origin: {xyz: [0, 0, 0.10], rpy_deg: [0, 0, 0]}, limits_deg: [-350, 350], max_speed_deg_s: 120}
  flange: {xyz: [0, 0, 0], rpy_deg: [0, 0, 0]}          # E in the last joint's frame
  # Nominal camera mounting X_EC: 5 cm in front of the flange, image x along -y_E.
  camera_mount: {xyz: [0, 0, 0.05], rpy_deg: [0, 0, -90]}
  named_poses:
    # Paper §V.A: camera 178.5 cm above the floor, pitched 62 deg below horizontal, looking ahead.
    navigate: [0, 0, 20.790543, 0, 131.209457, 0]
    home: [0, 0, 0, 0, 0, 0]
# Two-finger parallel gripper on the flange: the tool centre point G between the fingertips (z_G
# along the fingers, the fingers closing along x_G); the camera looks past the fingers.
gripper:
  tcp: {xyz: [0, 0, 0.20], rpy_deg: [0, 0, 0]}
  max_opening_m: 0.08
  close_time_s: 0.5
# The arm's body for collision checks: links as capsules between successive joint origins, the
# camera and gripper housing as a box from the flange along z_E (the fingers are not in it). The
# map's footprint check takes the driving pose's outline over the gaze's swing; the simulator's
# ground truth the arm wherever it is.
body:
  link_radius_m: 0.045
  tool_housing_size_m: [0.09, 0.09, 0.14]
