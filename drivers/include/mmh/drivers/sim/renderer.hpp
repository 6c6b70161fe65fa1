#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>

#include "mmh/common/camera_model.hpp"
#include "mmh/drivers/sim/world.hpp"

namespace mmh::drivers::sim {

/// Ray-casts the camera's view of the world: one ray per pixel through the (distorted) pinhole,
/// against the floor with its marks, boxes and cylinders. Deterministic: the static floor texture
/// is a hash of the floor cell, the sensor noise a hash of (seed, frame, pixel), so the image does
/// not depend on thread scheduling.
class Renderer {
 public:
  explicit Renderer(const World& world) : world_(world) {}

  /// Renders into `bgr` (CV_8UC3) from the camera optical frame's pose X_WC.
  void render(const Eigen::Isometry3d& X_WC, const CameraIntrinsics& k, double noise_sigma,
              uint64_t seed, uint64_t frame_index, cv::Mat& bgr);

 private:
  void updateRays(const CameraIntrinsics& k);

  const World& world_;
  CameraIntrinsics rays_for_;
  bool rays_valid_ = false;
  cv::Mat rays_;  ///< CV_32FC2: normalized undistorted coordinates (x, y) of each pixel
};

}  // namespace mmh::drivers::sim
