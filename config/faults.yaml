# A fault profile: what `mmh campaign --faults config/faults.yaml` (and `mmh run --faults ...`)
# injects into every scenario, drawn per seed on top of the scenario's own faults and
# variations. Each timed fault happens on a seed with its probability, starting at a time drawn
# from at_s (simulated seconds; a fault drawn after the mission's end does not happen) and lasting
# a time drawn from duration_s. Ranges are [low, high], uniform.
frame_drop_rate: [0.0, 0.05]     # the camera loses frames now and then
camera_stall:                    # a USB reset: no frames for a while
  probability: 0.3
  at_s: [1.0, 20.0]
  duration_s: [0.1, 0.8]
light_step:                      # a door opens, a lamp fails
  probability: 0.3
  at_s: [1.0, 20.0]
  illumination: [0.6, 1.4]       # times the scenario's light
slip_burst:                      # a wet or oily patch: the wheels lose grip
  probability: 0.3
  at_s: [1.0, 20.0]
  duration_s: [0.5, 2.0]
  sigma: [0.1, 0.3]              # relative wheel speed error per 5 ms physics step
stuck_wheel:                     # debris jammed in a wheel (left or right)
  probability: 0.2
  at_s: [1.0, 20.0]
  duration_s: [0.5, 0.5]
joint_stall:                     # an arm drive stalls: the arm halts its move (any joint)
  probability: 0.2
  at_s: [1.0, 20.0]
  duration_s: [0.2, 2.0]
walker:                          # a person steps out and walks across the route
  probability: 0.5
  speed_mps: [0.5, 1.2]
  side_m: [1.5, 3.0]             # starts this far beside the route, ends as far on the other side
  # They set off when the robot is as far from the crossing as it drives (at robot_speed_mps)
  # while they walk to the route, plus lead_m: > 0 they are on the route before the robot,
  # < 0 they reach it after the robot's front has passed (and may walk into its side).
  lead_m: [-0.6, 1.5]
  robot_speed_mps: 0.4
