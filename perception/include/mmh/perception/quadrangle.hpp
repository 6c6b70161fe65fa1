#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "mmh/perception/blobs.hpp"
#include "mmh/perception/hsi.hpp"
#include "mmh/perception/pixel_classes.hpp"

namespace mmh::perception {

/// The image of the workpiece's top face (§IV): a quadrangle, its corners to a fraction of a pixel.
struct Quadrangle {
  /// Counter-clockwise as seen in the image (u right, v down: clockwise on screen), starting from
  /// the corner nearest the image's top-left; sides are corners[i] -> corners[(i + 1) % 4].
  std::array<cv::Point2d, 4> corners;
  bool touches_border = false;
  int area_px = 0;  ///< inside the outline it was fitted to
  /// The share of the quadrangle's area that is of the band (1: the whole face or plate seen;
  /// less where something lies on it or in front of it), its sides 2 px in (the edge's softness
  /// not counted).
  double fill = 1.0;
};

/// The six image features of §IV, one per degree of freedom of the camera.
struct QuadrangleFeatures {
  double xg_px = 0.0, yg_px = 0.0;  ///< the quadrangle's centre of gravity (of its area)
  /// Relative distance: the square root of the area (px). The distance to the face is inversely
  /// proportional to it.
  double size_px = 0.0;
  /// Ratios of the lengths of opposite sides: of the pair that runs along the principal axis, the
  /// side on the axis' left (image -normal side) over the one on its right; of the other pair,
  /// the side ahead along the axis over the one behind. 1 for a face seen square-on; a tilt about
  /// an axis in the image plane makes one side of a pair longer than the other.
  double ratio_along = 1.0, ratio_across = 1.0;
  /// Principal angle of the quadrangle's area in the image, from +u towards +v, in (-pi/2, pi/2].
  double angle_rad = 0.0;
};

/// Features from four corners (any order that goes round the quadrangle). The principal axis is
/// a line: its direction, which the two ratios are taken against, is the one within a quarter
/// turn of `axis_hint_rad`, and the angle is reported in (hint - pi/2, hint + pi/2]. A servo
/// passes its reference's angle, so that no feature jumps where the angle crosses +-90 deg.
QuadrangleFeatures quadrangleFeatures(const std::array<cv::Point2d, 4>& corners,
                                      double axis_hint_rad = 0.0);

/// The six errors feature - reference, the angle's wrapped to (-pi/2, pi/2].
std::array<double, 6> featureErrors(const QuadrangleFeatures& f, const QuadrangleFeatures& ref);

struct QuadrangleOptions {
  HsiBand band{0.0, 359.999, 0.0, 0.0, 1.0};  ///< the top face's colour (set from the scenario)
  int morph_kernel_px = 3;
  int min_area_px = 300;
  /// The face may be partly hidden inside its outline (a held workpiece in front of a fixture's
  /// plate): the corners come from the outline's convex hull and each side's line from the
  /// outline points within 1.5 px of the hull's side (those in a notch left out), then refined on
  /// the colour image only where the outline runs along the side (not at a notch, where the
  /// occluder's edges would pull it).
  bool occluded_inside = false;
};

/// Segments the face by colour (HSI band, opening and closing, the largest outer outline),
/// finds its four corners on the outline (the polygon approximation at decreasing tolerance until
/// it has four vertices), and refines each side by a least-squares line through the outline
/// points between its corners (those within 3 px of a corner left out): the corners are the
/// intersections of adjacent side lines. A servo sees the face move little between looks: after
/// a detection, the next looks only at its bounding box grown by a quarter of its size (the whole
/// frame again when the face reaches that window's edge or is not found there).
class QuadrangleDetector {
 public:
  explicit QuadrangleDetector(const QuadrangleOptions& options);
  std::optional<Quadrangle> detect(const cv::Mat& bgr);
  /// Forgets the last face's window (the next detect() looks at the whole frame).
  void reset() { window_.reset(); }
  /// The mask of the last window looked at (after opening and closing).
  const cv::Mat& mask() const { return seg_.mask(); }

 private:
  std::optional<Quadrangle> detectIn(const cv::Mat& bgr, const cv::Rect& window, bool* at_edge);
  /// Quadrangle::fill of q against the last window's mask.
  double fillOf(const Quadrangle& q);
  cv::Point last_offset_{0, 0};
  cv::Mat inside_;
  QuadrangleOptions o_;
  BandSegmenter seg_;
  std::vector<std::vector<cv::Point>> contours_;
  std::vector<cv::Point> merged_;  ///< the pieces' outlines together (occluded_inside)
  std::optional<cv::Rect> window_;
};

}  // namespace mmh::perception
