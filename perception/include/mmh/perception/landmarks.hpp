#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "mmh/common/config.hpp"
#include "mmh/perception/bit_mask.hpp"
#include "mmh/perception/blobs.hpp"
#include "mmh/perception/ground_projection.hpp"
#include "mmh/perception/hsi.hpp"
#include "mmh/perception/obstacles.hpp"
#include "mmh/perception/pixel_classes.hpp"
#include "mmh/perception/self_mask.hpp"

namespace mmh::perception {

/// The marks' true geometry on the floor (from the site file: one place for the scenarios and
/// perception).
struct MarkGeometry {
  double strip_length_m = 0.30, strip_width_m = 0.05;
  std::vector<double> ring_outer_radii_m{0.12, 0.17, 0.22};  ///< one per station code
  double ring_inner_ratio = 0.5;                             ///< inner / outer radius
};

/// How far a candidate's size on the floor may be from the geometry and still be a mark.
struct MarkValidation {
  bool enabled =
      true;  ///< off: every ring- or strip-shaped blob is a mark (the paper's recogniser)
  double strip_length_tolerance = 0.35;   ///< relative: blur, dirt and a cut end shorten a strip
  double strip_width_tolerance = 0.6;     ///< relative: a 5 cm width is a few pixels far away
  double ring_radius_tolerance_m = 0.03;  ///< outer radius from the nearest station code
  double ring_inner_ratio_tolerance = 0.15;
  double max_range_m = 3.0;  ///< candidates farther from the camera's foot are not trusted
  /// A mark lies on a floor: the band around it (2 to 5 px out) must be uniform. Intensity: the
  /// standard deviation in each of 8 sectors about the centroid, the third largest at most this
  /// (a shadow's edge across the mark splits two sectors); chromaticity (r, g = R/sum, G/sum),
  /// which a shadow keeps: its standard deviation over the band at most this.
  double surround_intensity_sigma_max = 0.08;
  double surround_chroma_sigma_max = 0.085;
};

struct LandmarkOptions {
  HsiBand band;  ///< the orange of the marks
  /// The paper's weighted average filter before the colour test; false: the raw frame is
  /// classified (and is what the obstacle segmentation and the surround test read).
  bool weighted_average = true;
  int morph_kernel_px = 3;  ///< opening then closing with a square kernel of this side
  /// A ring's hole is a quarter of its disc; a worn mark's scuffs are not holes.
  BlobOptions blobs{60, 6, 0.08};
  double ring_roundness_min = 0.70;    ///< ring: round ...
  int ring_holes = 1;                  ///< ... with exactly one hole
  double strip_aspect_min = 2.5;       ///< strip: elongated, no hole
  double axis_offset_fraction = 0.25;  ///< §III.B offset along the axis, x the blob's length
  bool reject_border_blobs = true;     ///< a blob cut by the image border has a biased CoG
  /// A mark-coloured blob that is no landmark (cut by the border, or of another shape) but covers
  /// at most this much floor is still part of a mark, so never an obstacle; larger ones (an orange
  /// box) are obstacles.
  double max_mark_area_m2 = 0.2;
  MarkValidation validation;
  MarkGeometry geometry;  ///< set from the site (not in perception.yaml)
};

LandmarkOptions loadLandmarkOptions(const ConfigNode& node);

/// What config/perception.yaml holds: the `landmarks` and `obstacles` sections and
/// `projection_model`.
struct PerceptionConfig {
  LandmarkOptions landmarks;
  ObstacleOptions obstacles;
  SelfMaskOptions self_mask;
  ProjectionModel projection = ProjectionModel::kExact;
};

/// Reads a perception file; InputError names the file, line and key.
PerceptionConfig loadPerceptionFile(const std::string& path);

enum class LandmarkType { kRing, kStrip };
const char* toString(LandmarkType t);

struct Landmark {
  LandmarkType type = LandmarkType::kStrip;
  Blob blob;                   ///< image measurements
  Eigen::Vector2d p_BK{0, 0};  ///< mark centre on the floor in the base frame, m
  /// Strip only: the principal axis on the floor, angle from x_B (rad, in (-pi/2, pi/2]; a strip
  /// has no front, so the direction is known modulo pi).
  double orientation_B_rad = 0.0;
  /// Ring only: radius of the disc with the area of the outer outline projected on the floor, m.
  /// Rings of different stations differ in size; this is how they are told apart.
  double outer_radius_m = 0.0;
  double inner_radius_m = 0.0;           ///< ring only: from the hole's share of the outline's area
  double length_m = 0.0, width_m = 0.0;  ///< strip only: measured on the floor
};

/// A mark-coloured blob that was not accepted, and why: "border" (cut by the image border),
/// "shape" (neither ring nor strip), "horizon" (reaches above it), "range" (too far to trust),
/// "size" (its size on the floor is no mark's), "surround" (what lies around it is no floor),
/// "self" (cut by the robot's own body in the view).
struct RejectedCandidate {
  Blob blob;
  std::string reason;
  bool on_floor = false;  ///< the outline projected onto the floor (the measures below are valid)
  Eigen::Vector2d p_BK{0, 0};
  double length_m = 0.0, width_m = 0.0;               ///< as a strip
  double outer_radius_m = 0.0, inner_radius_m = 0.0;  ///< as a ring
  double surround_intensity_sigma = 0.0, surround_chroma_sigma = 0.0;
};

/// A circle on the floor (base frame).
struct FloorCircle {
  Eigen::Vector2d centre{0, 0};
  double radius_m = 0.0;
};

/// The landmark pipeline of §III.A: weighted average filter, HSI band, opening and closing,
/// 8-connected labels, blob features, ring and strip recognition; then §III.B ground projection.
/// The filter and the band test run as one pass that also classifies floor (classifyPixels), so
/// that the obstacle segmentation of the same frame reads its classes instead of the pixels.
/// Holds scratch images so that a frame allocates nothing once sizes settle.
class LandmarkDetector {
 public:
  explicit LandmarkDetector(const LandmarkOptions& options);
  /// `floor`: the floor model whose table the pass folds in (classes()); nullptr: none.
  std::vector<Landmark> detect(const cv::Mat& bgr, const GroundProjector& projector,
                               const FloorModel* floor = nullptr);
  /// The class byte (PixelClassBit) of every pixel of the last detect()'s filtered frame, and the
  /// floor table revision (FloorModel::revision()) its floor bits come from.
  const cv::Mat& classes() const { return seg_.classes(); }
  uint64_t classesFloorRevision() const { return seg_.floorRevision(); }
  /// The pixels next to the robot's own body in the view (SelfMask::touching(), or empty): a
  /// blob that reaches them is cut by the body, as one at the image border is by the border.
  void setSelfMask(const cv::Mat& touching) { self_touching_ = touching; }
  /// The candidates the last detect() rejected, with the reason.
  const std::vector<RejectedCandidate>& rejected() const { return rejected_; }
  /// The binary mask after opening and closing of the last detect() call.
  const cv::Mat& mask() const { return seg_.mask(); }
  /// The weighted-average-filtered frame of the last detect() call.
  const cv::Mat& filtered() const { return seg_.filtered(); }
  /// 255 on the pixels of the last detect()'s marks, grown by margin_px: every mark-coloured pixel
  /// except those of blobs that cover more floor than max_mark_area_m2 (or reach above the
  /// horizon). These pixels are never obstacles.
  const cv::Mat& markMask(int margin_px);

 private:
  LandmarkOptions options_;
  BandSegmenter seg_;
  cv::Mat scratch_, labels_;
  MaskUnpacker marks_;
  BitMask mark_bits_, grown_bits_;
  /// Outlines of the last frame's mark-coloured blobs too large to be marks (obstacles).
  std::vector<std::vector<cv::Point>> mark_contours_;
  std::vector<Eigen::Vector2d> floor_polygon_;
  std::vector<RejectedCandidate> rejected_;
  cv::Mat blob_mask_, band_inner_, band_outer_;
  cv::Mat self_touching_;
  /// A circle fitted on the floor to the outline's points away from the fingers and the border:
  /// none when too few, not round, or seen around less than half of it.
  std::optional<FloorCircle> fitVisibleCircle(const std::vector<cv::Point>& contour,
                                              const GroundProjector& projector);
  struct CutRing {
    Eigen::Vector2d centre{0, 0};
    double outer_radius_m = 0.0, inner_radius_m = 0.0;
  };
  /// A ring cut by the fingers from its outline's and hole's visible parts (none when either is
  /// too little seen or not round, or they are not concentric).
  std::optional<CutRing> fitCutRing(const Blob& blob, const GroundProjector& projector);
  struct CutStrip {
    Eigen::Vector2d centre{0, 0};
    double axis_rad = 0.0;  ///< in (-pi/2, pi/2]
    double visible_length_m = 0.0, width_m = 0.0;
  };
  /// A strip cut at one end by the fingers, from its visible part on the floor: the axis and the
  /// lateral place from its two long edges, the centre half the strip's length from the end it
  /// shows (none when an edge or that end is too little seen, or both ends are cut).
  std::optional<CutStrip> fitCutStrip(const Blob& blob, const GroundProjector& projector);
  std::vector<cv::Point> cut_px_;
  std::vector<Eigen::Vector2d> cut_floor_;
  cv::Mat cut_local_;
  std::vector<cv::Point> hull_, on_hull_;
  std::vector<std::vector<cv::Point>> hole_contours_;
  std::vector<cv::Vec4i> hierarchy_;
  std::vector<cv::Point> visible_px_;
  std::vector<Eigen::Vector2d> visible_floor_;
  /// Standard deviations of intensity and chromaticity in the band around the blob (filtered()).
  Eigen::Vector2d surround(const Blob& blob);
};

/// Draws detections on a copy of `bgr` (and the rejected candidates in grey, with their reason).
cv::Mat annotate(const cv::Mat& bgr, const std::vector<Landmark>& landmarks,
                 const std::vector<RejectedCandidate>& rejected = {});

}  // namespace mmh::perception
