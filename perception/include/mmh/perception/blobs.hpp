#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace mmh::perception {

/// Geometry of one 8-connected region of a binary mask, in pixels.
struct Blob {
  int area_px = 0;
  cv::Rect bbox;
  cv::Point2d cog_px;                   ///< centre of gravity (u, v)
  double mu20 = 0, mu11 = 0, mu02 = 0;  ///< central second moments / area, px^2
  double axis_angle_rad = 0.0;          ///< principal axis, from +u towards +v, in (-pi/2, pi/2]
  double aspect_ratio = 1.0;            ///< sqrt(major / minor eigenvalue): L / W for a rectangle
  double major_length_px = 0.0;         ///< sqrt(12 major eigenvalue): L for a rectangle
  // Shape measures, only filled for blobs that pass the minimum area (see extractBlobs).
  double roundness = 0.0;          ///< 4 pi A / P^2 of the outer contour; 1 for a disc
  int holes = 0;                   ///< 4-connected background regions enclosed by the blob
  int largest_hole_px = 0;         ///< the largest such region's area (0 without holes)
  std::vector<cv::Point> contour;  ///< outer contour, image coordinates
};

struct BlobOptions {
  int min_area_px = 60;      ///< smaller regions are dropped
  int min_hole_area_px = 6;  ///< smaller enclosed gaps are noise, not holes
  /// ... and so are gaps smaller than this share of the filled outline's area: a worn mark's
  /// scuffs (a few percent each), not a ring's hole (a quarter of its disc).
  double min_hole_share = 0.0;
};

/// Labels `mask` (CV_8U, nonzero = foreground) with 8-connectivity and measures every region of at
/// least `min_area_px` pixels. `labels` is scratch space reused between calls.
std::vector<Blob> extractBlobs(const cv::Mat& mask, const BlobOptions& options, cv::Mat& labels);

}  // namespace mmh::perception
