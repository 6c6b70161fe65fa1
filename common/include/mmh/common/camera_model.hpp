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

  CameraIntrinsics atZoom(double zoom) const;
};

/// Reads the intrinsics at the wide end, either inline (`width_px, height_px` and either `hfov_deg`
/// or `fx, fy, cx, cy` in px, optional `distortion: [k1, k2, p1, p2, k3]`) or from a ROS
/// `camera_info` YAML named by `camera_info:` (as camera_calibration writes it); then the optional
/// `zoom_range: [min, max]` and `frame_rate_hz`. A field of view outside (1°, 170°) is rejected.
CameraConfig loadCameraConfig(const ConfigNode& node);

/// Intrinsics from a ROS camera_info YAML (image_width, image_height, camera_matrix,
/// distortion_model plumb_bob with 5 coefficients, rectification and projection matrices).
/// Throws InputError naming the file, line and key.
CameraIntrinsics loadRosCameraInfo(const std::string& path);

/// A file whose `camera:` section is read by loadCameraConfig (config/camera.yaml).
CameraConfig loadCameraFile(const std::string& path);

}  // namespace mmh
