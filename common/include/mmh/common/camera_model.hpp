#pragma once

#include <array>
#include <string>

#include "mmh/common/config.hpp"

namespace mmh {

/// Pinhole intrinsics of one image size and zoom, with OpenCV's distortion (k1, k2, p1, p2, k3).
struct CameraIntrinsics {
  int width = 640;                                ///< px
  int height = 480;                               ///< px
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  ///< px
  std::array<double, 5> distortion{0.0, 0.0, 0.0, 0.0, 0.0};

  bool hasDistortion() const;
  double hfovRad() const;
  double vfovRad() const;
};

/// A zoom camera: intrinsics at the wide end, focal length scaled by the zoom factor.
struct CameraConfig {
  CameraIntrinsics wide;        ///< at zoom = 1
  double zoom_min = 1.0;        ///< the wide end
  double zoom_max = 10.0;       ///< the paper's 10x lens
  double frame_rate_hz = 30.0;  ///< frames per second
  double noise_sigma = 2.0;     ///< sensor noise, grey levels (simulator only)

  CameraIntrinsics atZoom(double zoom) const;
};

/// Reads `width_px, height_px` and either `hfov_deg` or `fx, fy, cx, cy` (px at the wide end),
/// optional `distortion: [k1, k2, p1, p2, k3]`, `zoom_range: [min, max]`, `frame_rate_hz`,
/// `noise_sigma`. A field of view outside (1°, 170°) is rejected.
CameraConfig loadCameraConfig(const ConfigNode& node);

}  // namespace mmh
