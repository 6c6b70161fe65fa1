# Landmark perception (§III.A) and monocular distance perception (§III.B).
projection_model: exact   # exact: ray-floor intersection from the full pose; paper: eqs. (1)-(4)
landmarks:
  mark_color:             # the orange of ring and strip marks, in the paper's HSI
    hue_min_deg: 5.0
    hue_max_deg: 45.0
    sat_min: 0.40
    int_min: 0.10
    int_max: 1.00
  weighted_average: true  # the paper's 3x3 filter before the colour test (false: the raw frame)
  morph_kernel_px: 3      # opening then closing
  min_area_px: 60
  min_hole_area_px: 6
  min_hole_share: 0.08    # a hole is a ring's (a quarter of its disc), not a worn mark's scuff
  ring_roundness_min: 0.70
  strip_aspect_min: 2.5
  axis_offset_fraction: 0.25   # offset along the principal axis, times the blob's length
  reject_border_blobs: true
  # A candidate is a mark only when its size on the floor fits the site's mark geometry
  # (config/site.yaml marks:, the rings' codes): this is what rejects orange-ish things that are
  # no marks (cardboard, wood, skin, a yellow wall).
  validation:
    enabled: true                   # false: every ring- or strip-shaped blob is a mark (the paper)
    strip_length_tolerance: 0.35    # relative to marks.strip_length_m
    strip_width_tolerance: 0.6      # relative to marks.strip_width_m
    ring_radius_tolerance_m: 0.03   # from the nearest station code
    ring_inner_ratio_tolerance: 0.15
    max_range_m: 3.0                # farther from the camera: not trusted
    surround_intensity_sigma_max: 0.08   # the band 2-5 px around a mark must be a uniform floor
    surround_chroma_sigma_max: 0.085
  max_mark_area_m2: 0.2        # a mark-coloured blob covering no more floor is part of a mark, never an obstacle
# Obstacle segmentation (§III.A, second half): the HSI background model of the floor, learnt from
# the reference area the robot knows to be free, and obstacle feet on the floor.
obstacles:
  floor_model:
    chroma_sat_min: 0.125     # a pixel has a valid hue only above this saturation
    k_sigma: 3.0              # a floor pixel lies within k standard deviations on every channel
    min_sigma_hue_deg: 4.0    # lower bounds of the classes' standard deviations
    min_sigma_sat: 0.03
    min_sigma_int: 0.025
    min_class_fraction: 0.03  # smaller histogram peaks are not floor classes
    max_classes: 4
    adapt_rate: 0.2           # weight of a new frame's histogram when the model adapts
    light_tolerance: 0.05     # the intensity band grows by this share of the mean (vignetting, exposure)
    glare_white: 0.0          # a glossy floor's highlights: floor plus up to this much white is floor (0: off)
  # The floor just ahead, as fractions of the image; a floor class must also show in the core
  # (the lane the robot drives onto), so that an object beside the lane is never learnt.
  reference_area: {u: [0.05, 0.95], v: [0.80, 1.00], core_u: [0.30, 0.70]}
  reference_step_px: 2
  min_reference_px: 300
  adapt_every_frames: 15
  relearn_below: 0.5          # floor share of the lane under which the model is relearnt
  adapt_below: 0.98           # floor share of the lane under which the model adapts at once
  adapt_gain_change: 0.01     # ... or when the lane's mean intensity moved this much (auto exposure)
  min_run_px: 4               # a foot is the lowest pixel of a vertical obstacle run this long
  mark_margin_px: 2           # marks grown by this much are never obstacles
  max_range_m: 4.0            # feet and free floor farther from the camera are not used
  silhouette_angle_deg: 12.0  # an outline towards the nadir (vertical edges) is a silhouette, not a foot
# The robot's own fingers in the view (robot.yaml gripper.fingers): neither floor, obstacle nor
# mark. Learnt online within the fingers' nominal outline grown by search_margin_px (the camera's
# mount is not calibrated against the tool point): the pixels that stay no floor over
# learn_frames frames taken 3 cm of travel apart; the whole search region until then.
self_mask:
  enabled: true
  search_margin_px: 40
  learn_frames: 8
  margin_px: 3
