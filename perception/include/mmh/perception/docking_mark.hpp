#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "mmh/perception/blobs.hpp"
#include "mmh/perception/ground_projection.hpp"
#include "mmh/perception/hsi.hpp"
#include "mmh/perception/pixel_classes.hpp"

namespace mmh::perception {

/// The docking mark (§III.E, Fig. 5): one mark-coloured rectangle on the floor between the base
/// and the station, its long side parallel to the station. In the look-down view its centroid
/// fixes the base's position along and across the station, its long axis the base's angle: one
/// image fixes all three. It is too short and too wide to pass for a strip mark, and has no hole.
struct DockingMarkOptions {
  HsiBand band;             ///< the marks' orange (perception.yaml landmarks.mark_color)
  int morph_kernel_px = 3;  ///< opening then closing
  int min_area_px = 200;
  double length_m = 0.16, width_m = 0.10;  ///< the mark's size (site.yaml docking)
  double size_tolerance = 0.25;            ///< relative, on length and width
};

struct DockingMarkMeasurement {
  bool found = false;           ///< a blob of the mark's size, wholly inside the image
  bool touches_border = false;  ///< the largest blob reaches the image border (zoom out)
  Eigen::Vector2d p_BD{0, 0};   ///< the mark's centre on the floor, in B
  double yaw_B_rad = 0.0;       ///< its long axis from x_B, in (-pi/2, pi/2]
  double length_m = 0.0, width_m = 0.0;
  Blob blob;  ///< image measurements (the outline)
};

/// Measures the docking mark in a look-down frame: the weighted average filter, the marks' HSI
/// band, opening and closing, the largest 8-connected blob; its outline is projected onto the
/// floor (exact ground projection at the frame's zoom) and its centroid and principal axis are
/// taken from the area moments of that polygon (perspective does not bias them).
class DockingMarkDetector {
 public:
  explicit DockingMarkDetector(const DockingMarkOptions& options);
  DockingMarkMeasurement measure(const cv::Mat& bgr, const GroundProjector& projector);
  const DockingMarkOptions& options() const { return o_; }

 private:
  DockingMarkOptions o_;
  BandSegmenter seg_;
  cv::Mat labels_;
  std::vector<Eigen::Vector2d> polygon_;
};

}  // namespace mmh::perception
