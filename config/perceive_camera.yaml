# Camera file for `mmh perceive`: intrinsics and the camera's pose in the base frame.
# pose_in_base is the camera body (x forward, y left, z up); pitch > 0 looks down.
# These values are the navigation pose of config/robot.yaml (178.5 cm up, 62 deg down).
camera:
  width_px: 640
  height_px: 480
  hfov_deg: 48.0
zoom: 1.0
pose_in_base: {xyz: [0.397897, 0.0, 1.785], rpy_deg: [0, 62, 0]}
