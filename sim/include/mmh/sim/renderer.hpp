#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "mmh/common/camera_model.hpp"
#include "mmh/sim/world.hpp"

namespace mmh::sim {

/// Ray-casts the camera's view of the world: one ray per pixel through the (distorted) pinhole,
/// against the floor with its marks, boxes and cylinders. Deterministic: the static floor texture
/// is a fixed tile of hashed cell values, the sensor noise a window of a Gaussian table drawn from
/// the seed, placed by (seed, frame); nothing depends on thread scheduling.
class Renderer {
 public:
  explicit Renderer(const World& world);

  /// Renders into `bgr` (CV_8UC3) from the camera optical frame's pose X_WC.
  void render(const Eigen::Isometry3d& X_WC, const CameraIntrinsics& k, double noise_sigma,
              uint64_t seed, uint64_t frame_index, cv::Mat& bgr);

 private:
  struct Frame;
  void updateRays(const CameraIntrinsics& k);
  void shadeRow(const Frame& f, int v, uint8_t* out) const;

  const World& world_;
  CameraIntrinsics rays_for_;
  bool rays_valid_ = false;
  cv::Mat rays_;  ///< CV_32FC2: normalized undistorted coordinates (x, y) of each pixel
  std::vector<float> texture_;  ///< kTextureSide^2 floor cell values in [-1, 1]
  /// Pairs (intensity, colour) of unit Gaussian samples for one seed.
  std::shared_ptr<const std::vector<float>> noise_;
  uint64_t noise_seed_ = 0;
  static std::shared_ptr<const std::vector<float>> noiseTable(uint64_t seed);
};

}  // namespace mmh::sim
