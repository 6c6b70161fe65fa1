# The eye-in-hand colour camera: 640x480, 48 x 37 deg at the wide end of a 10x zoom.
camera:
  width_px: 640
  height_px: 480
  hfov_deg: 48.0          # or fx, fy, cx, cy in px at the wide end
  # distortion: [k1, k2, p1, p2, k3]   # OpenCV's model; none by default
  zoom_range: [1.0, 10.0]
  frame_rate_hz: 30
