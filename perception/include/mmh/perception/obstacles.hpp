#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "mmh/common/config.hpp"
#include "mmh/perception/floor_model.hpp"
#include "mmh/perception/ground_projection.hpp"

namespace mmh::perception {

/// The image area the robot knows to be free floor (the strip just ahead of it, at the bottom of
/// the view, as in Ulrich and Nourbakhsh's appearance-based obstacle detection), as fractions of
/// the image width and height.
struct ReferenceArea {
  double u_min = 0.05, u_max = 0.95;
  double v_min = 0.80, v_max = 1.00;
  /// The lane the robot drives onto, within the area: a floor class must show there too.
  double core_u_min = 0.30, core_u_max = 0.70;
  cv::Rect rect(cv::Size image) const;
  cv::Rect core(cv::Size image) const;
};

struct ObstacleOptions {
  FloorModelOptions floor;
  ReferenceArea reference;
  int reference_step_px = 2;    ///< every n-th pixel of the reference area each way is sampled
  int min_reference_px = 300;   ///< fewer usable reference pixels: the model is not learnt
  int adapt_every_frames = 15;  ///< the floor model adapts every n-th frame (0: never)
  /// When less than this share of the reference area is floor under the model (the hall's light
  /// changed), the model is learnt again from scratch.
  double relearn_below = 0.5;
  /// When less than this share of the lane is floor (the exposure drifts), the model adapts at
  /// once instead of waiting for its turn.
  double adapt_below = 0.98;
  /// When the lane's mean intensity has moved by more than this fraction since the model was
  /// learnt or last adapted (the camera's auto exposure is settling), the model adapts at once:
  /// the image corners, darkened by vignetting, leave the floor's class before the lane does.
  double adapt_gain_change = 0.01;
  int min_run_px = 4;        ///< a foot is the lowest pixel of a vertical obstacle run this long
  int mark_margin_px = 2;    ///< marks grown by this much are never obstacles (edge pixels)
  double max_range_m = 4.0;  ///< feet and free floor farther from the camera are not used
  /// A column whose lowest obstacle pixel lies on an outline running towards the nadir (the image
  /// of vertical lines) on both sides sees the obstacle's silhouette, not its foot: within this
  /// angle the column has no foot (its floor is free up to there, unknown beyond).
  double silhouette_angle_deg = 12.0;
};

ObstacleOptions loadObstacleOptions(const ConfigNode& node);

/// What one image column says about the floor: where an obstacle stands on it (its foot: the
/// lowest obstacle pixel, the only one that touches the floor) and the free floor seen between the
/// near edge of the view and the foot. Everything beyond the foot is unknown.
struct ColumnFoot {
  int u = 0;
  /// The column's lowest row that sees the world (the bottom row, or the one above the robot's
  /// own body where that hides the bottom: SelfMask).
  int near_v = -1;
  int foot_v = -1;  ///< row of the foot pixel, -1 when the column shows no obstacle
  /// The lowest obstacle pixel when it lies on a silhouette (not a foot): the floor is free up to
  /// it and unknown beyond; -1 otherwise.
  int silhouette_v = -1;
  bool has_floor = false;          ///< the column's floor could be projected (below the horizon)
  Eigen::Vector2d p_B_near{0, 0};  ///< floor point of the column's bottom pixel, base frame
  /// The foot's floor point when foot_v >= 0, else the farthest free floor seen (the top pixel or
  /// max_range_m), base frame.
  Eigen::Vector2d p_B_far{0, 0};
  bool hasFoot() const { return foot_v >= 0; }
};

/// Obstacle segmentation with the HSI background model and obstacle feet on the floor. Pixels that
/// are neither floor (under the model) nor mark are obstacle pixels.
class ObstacleDetector {
 public:
  explicit ObstacleDetector(const ObstacleOptions& options = {});

  void setFloorModel(const FloorModel& model) { model_ = model; }
  /// Whether the reference lane just ahead is known to be floor (the default). A caller whose map
  /// shows an obstacle there says no: the model is then neither adapted nor learnt again from the
  /// lane, which would teach it the obstacle's colours as floor.
  void setLaneKnownFree(bool free) { lane_known_free_ = free; }
  /// The pixels where the camera sees the robot itself (SelfMask::mask(), CV_8U, or empty: none),
  /// and that mask's revision (the columns' limits are worked out again when it changes). They
  /// are neither obstacle nor floor: nothing is learnt from them, and a column sees the floor
  /// from above the body at its bottom up to the body at its top (unknown beyond).
  void setSelfMask(const cv::Mat& self, uint64_t revision);
  const FloorModel& floorModel() const { return model_; }
  const ObstacleOptions& options() const { return options_; }

  /// Learns the floor model from the reference area of `bgr`, skipping mark pixels (`marks`,
  /// CV_8U or empty). Returns the pixels used; the model is unchanged when they are too few.
  int learnFloor(const cv::Mat& bgr, const cv::Mat& marks);

  /// Segments `bgr` (CV_8UC3; the weighted-average-filtered frame) and extracts one ColumnFoot per
  /// image column. Learns the floor model on the first frame, adapts it every adapt_every_frames.
  /// Without a floor model (the reference area held too few pixels) every column is unknown.
  /// `classes` (optional): the frame's class bytes from the fused pass (LandmarkDetector::
  /// classes()) with the floor table revision they were made with; used when it is the model's
  /// current one, else the floor is looked up from `bgr`.
  const std::vector<ColumnFoot>& detect(const cv::Mat& bgr, const cv::Mat& marks,
                                        const GroundProjector& projector,
                                        const cv::Mat& classes = cv::Mat(),
                                        uint64_t classes_revision = 0);

  /// 255 where the last detect() saw an obstacle pixel.
  const cv::Mat& mask() const { return mask_; }
  const std::vector<ColumnFoot>& columns() const { return columns_; }
  /// Share of the reference area that was floor in the last detect().
  double referenceFloorShare() const { return reference_floor_share_; }

 private:
  void segment(const cv::Mat& bgr, const cv::Mat& marks, const cv::Mat& classes);
  void project(const cv::Size& size, const GroundProjector& projector);
  void rejectSilhouettes(const GroundProjector& projector);
  void maintainModel(const cv::Mat& bgr, const cv::Mat& marks);
  /// exclude_ over `ref`: 0 where the floor model calls the pixel floor once its channels are
  /// divided by `gain` (the lane's change of light), 255 elsewhere and on marks. Returns the share
  /// of `core`'s sampled pixels that are floor so.
  double excludeUnexplained(const cv::Mat& bgr, const cv::Mat& marks, const cv::Rect& ref,
                            const cv::Rect& core, double gain);
  /// The marks and the robot's own pixels (the marks alone without a self mask).
  const cv::Mat& withSelf(const cv::Mat& marks, cv::Size size);

  ObstacleOptions options_;
  FloorModel model_;
  cv::Mat mask_, exclude_;
  cv::Mat self_, excluded_;  ///< the robot's own pixels; marks and them
  uint64_t self_revision_ = ~0ULL;
  std::vector<int> self_near_, self_limit_;  ///< per column: the lowest row seen; the highest
  std::vector<int16_t> run_, foot_row_;      ///< per column, while segmenting (rows fit 16 bits)
  std::vector<uint8_t> floor_row_;           ///< the row's floor table entries (without classes)
  std::vector<int> foot_, silhouette_;
  std::vector<ColumnFoot> columns_;
  std::vector<cv::Point2d> px_;
  std::vector<std::optional<Eigen::Vector2d>> ground_;
  double reference_floor_share_ = 0.0;
  double model_intensity_ = 0.0;  ///< the lane's mean intensity when the model last changed
  bool lane_known_free_ = true;
  long frames_ = 0;
};

}  // namespace mmh::perception
