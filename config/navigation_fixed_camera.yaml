# config/navigation.yaml with the camera fixed in the driving pose (no gaze): for comparison,
# mmh campaign ... --navigation FILE.
# Path following (§III.C, eqs. 5-7).
path_following:
  # curve: eqs. 5-7 against the closest point of one smooth curve through the remembered marks
  # (cubic Hermite, the marks' directions as tangents), its curvature fed forward;
  # rays: the paper's model, each mark's ray in turn.
  path_model: curve
  lookahead_m: 0.05        # the curvature fed forward is the curve's this far ahead
  lateral_accel_max_mps2: 0.12   # v^2 * curvature at most this: slow into tight curves
  curve_decel_mps2: 0.25         # braking towards a tighter stretch ahead
  curve_preview_m: 0.6           # how far ahead the curvature is looked at
  d_max_m: 0.30            # eq. (6) d_max
  steer_max_deg: 40.0      # eq. (6) theta_steerMax
  steer_gamma: 1.0         # eq. (6) gamma
  v_max_mps: 0.40          # eq. (7) V_max
  v_min_mps: 0.05          # eq. (7) V_min
  speed_gamma: 2.0         # eq. (7) gamma
  turn_gain_per_s: 2.0     # omega = gain * theta_steer
  omega_max_radps: 1.0
  merge_radius_m: 0.20     # sightings this close are the same mark
  switch_lead_m: 0.15      # take the next ray this far before the rays cross
  search_speed_mps: 0.10   # straight ahead until the first mark is seen
  lost_distance_m: 3.0     # travelled without seeing a mark: stop, mission lost
# The stop at the goal station's ring (§V.B). Rings of other stations are driven past.
station_approach:
  stop_distance_m: 0.60    # ring centre 60 cm ahead of the front edge
  decel_mps2: 0.25
  creep_speed_mps: 0.02
  ring_merge_radius_m: 0.30
  min_sightings: 2         # a ring is identified by its size after this many sightings
# The camera looks where the path goes: the arm's first joint (vertical) turns it towards the
# next mark expected on the path, and back when the path is straight.
gaze:
  enabled: false
  max_yaw_deg: 40.0          # from the driving pose
  max_rate_deg_s: 20.0       # the camera turns no faster (frames stay sharp)
  trust_rate_deg_s: 30.0     # frames taken while the arm turns the camera faster are not used
  ahead_of_last_mark_m: 0.6  # the next mark is expected this far past the last one seen
