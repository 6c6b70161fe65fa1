# Landmark perception (§III.A) and monocular distance perception (§III.B).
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
