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
  enabled: true
  max_yaw_deg: 40.0          # from the driving pose
  max_rate_deg_s: 20.0       # the camera turns no faster (frames stay sharp)
  trust_rate_deg_s: 30.0     # frames taken while the arm turns the camera faster are not used
  ahead_of_last_mark_m: 0.6  # the next mark is expected this far past the last one seen
# The vision VFH (§III.D): when an obstacle of the map stands in the path's corridor ahead, the
# robot leaves the path along an open sector of the polar obstacle histogram on a Bezier detour
# checked against the map with FCL, and rejoins the path past the obstacle.
avoidance:
  enabled: true
  sectors: 72              # POH sectors of 5 deg
  window_m: 3.0            # obstacles farther are not counted
  safety_m: 0.05           # kept clear on top of the footprint
  look_ahead_m: 1.6        # the path's corridor is checked this far ahead ...
  corridor_margin_m: 0.02  # ... as wide as the robot plus this on each side (mapped feet err ~3-5 cm)
  decel_mps2: 0.25         # tau = v_max^2 / (2 decel) + tau_margin_m
  tau_margin_m: 0.25
  noise_band_m: 0.20       # Schmitt trigger: tau +- 0.10 m (eq. 8)
  detour_clearance_m: 0.15 # the detour passes the mapped obstacle this far from the robot's side
  max_detour_offset_m: 1.5 # an obstacle wider than the aisle blocks the path
  max_curvature_1pm: 4.0   # a detour bends no tighter (radius 0.25 m)
  rejoin_after_m: 1.0      # the detour rejoins the path at least this far past the obstacle
  obstacle_depth_m: 0.4    # an obstacle seen only by its front face is taken to be this deep
  stop_margin_m: 0.10      # the speed lets the robot stop this short of contact
  blocked_after_s: 3.0     # stopped with no open detour this long: the mission ends `blocked`
  backups: 2               # ... unless it stands on floor the camera cannot see: back up, look again
  backup_speed_mps: 0.10
  backup_room_m: 1.5       # ... the second back-up at least this far (where the map is clear): room for a detour
# A safety scanner's protective field on the camera's obstacle feet of the latest frame: the floor
# the driving outline sweeps along its arc before it could stop. A foot in it (a person stepping
# out, faster than the map confirms a cell) stops the robot at once; it drives on once the field
# at the speed it would drive has been clear for clear_s.
protective_field:
  enabled: true
  brake_decel_mps2: 0.8    # the base's braking (its wheel acceleration limit is 1.0)
  reaction_s: 0.15         # the frame's age and one control period, driven before braking
  margin_m: 0.05           # ahead, on top of the stopping distance
  side_margin_m: 0.02      # beside the outline (detours pass obstacles 0.15 m clear)
  min_feet: 6              # image columns with a foot in the field before it trips (not a speck)
  clear_s: 1.0             # clear this long before driving on
  blocked_after_s: 10.0    # held this long: the mission ends blocked
  back_up_after_s: 3.0     # held this long with the foot still there: back up and plan again ...
  back_up_m: 1.2           # ... this far (straight, on odometry, over the floor just driven) ...
  back_ups: 1              # ... at most this many times per leg (0: never)
  # An obstacle running out of the image's bottom stands somewhere on the column's line of sight
  # before the view (slanted across the floor before the robot when the camera looks into a
  # bend): anywhere on it, unless a mapped cell that has stood still this long (or a newer one
  # this near such a cell: the obstacle's side) lies this near it.
  cut_explain_m: 0.15
  static_after_s: 1.0
# Positioning and docking at the station (§III.E, Fig. 9), when the task says `dock: true`: the
# lateral check at the stop behind the positioning mark (retry: back up, come again), the camera
# turned to look straight down at the docking mark, its mounting error measured (the mark from the
# pose and from the pose turned half a turn about the optical axis, then a straight move), then the
# angle (turn in place), then the longitudinal position (straight), each measured again.
docking:
  settle_s: 0.3                     # base and arm at rest this long before a frame is measured
  frames: 3                         # measurements averaged per look
  lateral_check_tolerance_m: 0.02   # on the positioning mark (ring and strip), driving view
  lateral_tolerance_m: 0.006        # on the docking mark, look-down view
  max_retries: 2                    # back-ups before dock_failed (the paper: one)
  back_up_m: 1.0                    # behind the docking location, along the station's axis
  fine_back_up_m: 0.4               # the same after the look-down check, its error at most twice its tolerance (the casters swivel at the reversal)
  approach_speed_mps: 0.10          # backing up and coming again
  decel_mps2: 0.10
  look_down_height_m: 1.40          # camera above the docking mark (the paper: 140 cm)
  look_down_zoom: 4.0               # the mark fills most of the view
  calibration_move_m: 0.10          # the straight move that measures the camera's twist
  yaw_tolerance_deg: 0.08
  longitudinal_tolerance_m: 0.001
  turn_rate_max_deg_s: 5.0
  turn_accel_deg_s2: 20.0
  align_speed_mps: 0.03
  align_accel_mps2: 0.05
  min_speed_mps: 0.004             # the slowest the base moves reliably (above its motors' deadband)
  min_turn_rate_deg_s: 1.0          # the same turning (wheels at 4.4 mm/s)
  stall_s: 1.0                      # a move without progress this long ends; the next look measures it
  max_alignments: 10                # angle and longitudinal moves in all, before dock_failed
  mark_timeout_s: 5.0               # no usable measurement for this long: dock_failed
