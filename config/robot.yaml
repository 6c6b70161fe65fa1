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
  # The chain, its limits and speeds, the camera's and the tool point's mounts: config/robot.urdf.
  urdf: robot.urdf
  base_link: base_link        # B
  tip_link: flange            # E
  camera_link: camera_optical # C (fixed below E)
  named_poses:
    # Paper §V.A: camera 178.5 cm above the floor, pitched 62 deg below horizontal, looking ahead.
    navigate: [0, 0, 20.790543, 0, 131.209457, 0]
    home: [0, 0, 0, 0, 0, 0]
# Two-finger parallel gripper on the flange: the tool centre point G between the fingertips (z_G
# along the fingers, the fingers closing along x_G); the camera looks past the fingers.
gripper:
  tool_link: tool0            # G, fixed below the arm's tip_link in the URDF
  max_opening_m: 0.08
  close_time_s: 0.5
  # Each finger a box (thickness along x_G, width along y_G, length along z_G), its inner face at
  # half the opening from G, its tip this far beyond G: the camera sees them at the top and
  # bottom of its view, and perception masks them out (perception.yaml self_mask).
  fingers: {size_m: [0.012, 0.016, 0.07], tip_m: 0.01}
# The arm's body for collision checks: links as capsules between successive joint origins, the
# camera and gripper housing as a box from the flange along z_E (the fingers are not in it). The
# map's footprint check takes the driving pose's outline over the gaze's swing; the simulator's
# ground truth the arm wherever it is.
body:
  link_radius_m: 0.045
  tool_housing_size_m: [0.09, 0.09, 0.14]
