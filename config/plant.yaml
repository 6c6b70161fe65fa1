# The simulated robot's true physics: what the world does, apart from what the robot believes
# (robot.yaml, camera.yaml). Only the simulator reads this file; the onboard software never does.
# Every value is an error against the nominal model, as a real robot of this kind has them; a
# scenario reads it by default (plant_file) and may override any key under its own `plant:`.
# `variations:` draws the arm's zeros and links, the wheels and the lens per seed (plant_*).
plant:
  arm:
    # The link's true angle = the encoder's + this (a mastering error), per joint.
    joint_zero_offsets_deg: [0.06, -0.08, 0.07, -0.05, 0.08, -0.04]
    # Each joint's origin this much longer along its link (config/robot.yaml's origins), m.
    link_length_errors_m: [0.0, 0.0004, -0.0005, 0.0003, 0.0, -0.0002]
    encoder_resolution_deg: 0.0055   # 16 bits a turn
    backlash_deg: 0.02               # about an arc minute, a harmonic drive's
    sag_deg_per_m: 0.02              # gravity: horizontal joints give way with reach
    tracking_lag_s: 0.004            # the links follow the motors this far behind (a drive's following error)
    ring_deg: 0.02                   # a joint stopping from full speed rings at this amplitude ...
    ring_hz: 8.0                     # ... this frequency ...
    ring_decay_s: 0.06               # ... decaying with this time constant
  base:
    wheel_radius_errors: [0.002, -0.0015]   # relative, left and right
    wheel_separation_error: 0.004           # relative
    deadband_mps: 0.002                     # a wheel commanded slower than this does not turn
    tilt_deg_per_m: 0.05                    # the suspension gives: tilted towards the flange per m of reach
    # After a reversal the casters swivel round, turning the base (what a base of this kind does;
    # the docking measures its camera's twist on a move with the casters trailing: README).
    caster_swivel_deg: 0.2
    caster_swivel_m: 0.03                   # ... over this much travel
  camera:
    focal_error: 0.003                      # true fx, fy = calibrated * (1 + this)
    principal_point_error_px: [1.2, -0.8]   # true cx, cy - calibrated
    distortion_residual: [0.004, 0.0, 0.0, 0.0, 0.0]   # k1 k2 p1 p2 k3 the calibration left
    zoom_repeatability: 0.001               # relative focal error of each zoom change, +-
    latency_frames: 1                       # grabs from an exposure to its arrival (1: one frame period)
    rolling_shutter_s: 0.03                  # rows exposed one after the other over this read-out time (0: global shutter)
    response_gamma: 1.0                     # the sensor's response: out = 255 (in / 255)^(1 / this)
  gripper:
    fingers_in_view: true                   # the camera sees the fingers (robot.yaml gripper.fingers)
    finger_rgb: [70, 72, 78]                # anodised aluminium
    finger_size_error_m: [0.0003, -0.0002, 0.0005]   # thicker, narrower, longer than drawn
  # True tool point = nominal tcp * this: fingers off the flange's axis.
  tool_error: {xyz: [0.0005, -0.0003, 0.0004], rpy_deg: [0.1, -0.1, 0.05]}
