# The baseline comparison: the same pick with the six controllers' consequents fixed (no back-propagation).
# Picking the workpiece from the station (§IV), once docked: the camera at the top location, the
# behaviour-based look-and-move servo onto the taught view, then Catch (down to the grasp pose,
# close, lift).
pick:
  target_offset_m: 0.10     # the taught view is taken this far back from the grasp pose (the paper: 10 cm)
  grasp_depth_m: 0.02       # the fingertips this far below the top face (nominal)
  settle_s: 0.3             # the arm at rest this long before a look
  dither_roll_deg: [3.0, 9.0]  # each look sees the face turned -/+ a roll taught from this range (0, 0: once)
  max_iterations: 60        # looks before grasp_failed
  lift_m: 0.10
  top_zoom: 1.0             # the wide end
  face_color:               # the workpiece's top face, in the paper's HSI
    hue_min_deg: 200.0
    hue_max_deg: 250.0
    sat_min: 0.35
    int_min: 0.08
    int_max: 1.00
# The transfer job (pick at one station, place at another). The camera looks past the fingers
# along its optical axis: a held workpiece fills the middle of every view, so the robot does not
# drive with it in the gripper. It sets it on its own deck after the pick, drives with the camera
# free, and at the place station picks it up from the deck again (the same look-and-move servo
# onto a view taught on the deck) before placing it.
carry:
  deck_slot_xyz_m: [-0.22, 0.0, 0.80]  # where the workpiece's bottom centre rests on the deck, in B
  workpiece_height_m: 0.04  # nominal (the drop's height above the deck comes from it)
  drop_clearance_m: 0.003   # the workpiece's bottom this far above the deck when the fingers open
  approach_m: 0.10          # the drop and the deck's look come from this far above, along the fingers
  deck_look_height_m: 0.25  # the deck's top location: the camera this far above the workpiece's top
  deck_view_tolerance: 0.25 # the face seen at the deck's look within this share of the taught size (centre and
                            # size) of the deck's view, else it is not on the deck: workpiece_lost
  # A plate of the fixtures' colour (place.fixture_color) fixed on the deck beside the slot. Before
  # each pick and place the camera looks at it from the deck's look and must see its corners
  # within max_shift_px of where commissioning saw them, else the camera has moved on its mount
  # since teaching (knocked): camera_moved, and nothing is picked or placed 2 mm off.
  check_plate:
    xy_m: [-0.22, 0.05]     # its centre on the deck's top, in B: 1.5 cm beside the slot's workpiece
    size_m: [0.03, 0.03]
    color_rgb: [60, 160, 80]
    max_shift_px: 2.5
place:
  top_drop_m: 0.12          # the place's top location: the pick's (site docking.pick_top_xyz_m) this much lower
  retreat_m: 0.10           # after opening, back along the fingers
  min_free_fill: 0.90       # looked at first, the fixture's plate seen over this share of its outline, else place_blocked
  fixture_color:            # the place fixture (a plate larger than the workpiece), in the paper's HSI
    hue_min_deg: 90.0
    hue_max_deg: 150.0
    sat_min: 0.35
    int_min: 0.08
    int_max: 1.00
# The six neural fuzzy controllers (or the baseline) and their behaviours.
servo:
  method: fuzzy_fixed       # fuzzy | fuzzy_fixed (no back-propagation) | ibvs (point features, the baseline)
  sets: 7                   # triangular input sets per controller
  initial_step: 0.6         # the initial consequents remove this share of an error per look
  learning_rate: 0.5        # back-propagation on the consequents
  input_scale: {centre_px: 150, size_px: 60, ratio: 0.2, angle_deg: 35}   # the outer sets saturate here
  approach_centre_px: 6.0   # Approach (Center + Zoom) until the CoG is this close ...
  approach_size_share: 0.03 # ... and the size within this share: then Surround (Yaw, Pitch, Roll)
  fine: {centre_px: 0.8, size_px: 0.5, ratio: 0.0006, angle_deg: 0.2}    # converged: every error within
  max_translation_m: 0.03   # per look
  max_rotation_deg: 5.0
  max_roll_deg: 20.0        # per look, about the optical axis (it cannot lose the face)
  ibvs_gain: 0.6
