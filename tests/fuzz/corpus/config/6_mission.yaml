# The robot loop (mission module): the mode supervisor's protective limits.
supervisor:
  max_blind_s: 0.30        # no camera frame for this long: protective stop until frames return
  camera_timeout_s: 3.0    # no camera frame for this long: the mission fails (camera fault)
