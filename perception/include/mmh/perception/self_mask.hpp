#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <vector>

#include "mmh/common/camera_model.hpp"
#include "mmh/common/config.hpp"
#include "mmh/perception/floor_model.hpp"

namespace mmh::perception {

/// A box of the robot's own body the camera sees (a gripper finger), in the camera's optical
/// frame C: its frame at the centre of one face, x and y across, z along its length.
struct BodyBox {
  Eigen::Isometry3d X_CB = Eigen::Isometry3d::Identity();
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
};

struct SelfMaskOptions {
  bool enabled = true;
  /// Where the body may be seen: its nominal outline grown by this. The camera's mount and the
  /// tool point are not calibrated against each other (no hand-eye calibration): a few
  /// millimetres of mount error move a finger 0.1 m in front of the lens by tens of pixels.
  int search_margin_px = 40;
  /// The body's pixels are learnt within the search region as those that are no floor in each of
  /// this many frames taken from different places (the floor and everything on it moves through
  /// the view, the body does not). Before the first frame the whole search region is masked;
  /// from then on what stayed no floor in the frames so far.
  int learn_frames = 8;
  int margin_px = 3;  ///< the learnt outline grown by this (its edge pixels blend with the floor)
};

SelfMaskOptions loadSelfMaskOptions(const ConfigNode& node);

/// The image pixels where the robot sees itself (its gripper's fingers), so that perception takes
/// them for neither floor, obstacle nor mark: learnt online from the frames, within a search
/// region around the body's nominal outline.
class SelfMask {
 public:
  explicit SelfMask(const SelfMaskOptions& options = {});
  /// The body's boxes and the intrinsics of the frames to come; a change (another opening of the
  /// fingers, another zoom) starts learning again, or takes up the mask learnt for that geometry
  /// before. No boxes: no mask.
  void setGeometry(const std::vector<BodyBox>& boxes_C, const CameraIntrinsics& k);
  /// One frame's evidence: CV_8U, nonzero where the pixel is no floor. Call it only with frames
  /// taken from places far enough apart that the floor's features have moved in the view.
  void learn(const cv::Mat& not_floor);
  /// The same from a frame (CV_8UC3, as the floor model reads it) and its class bytes
  /// (PixelClassBit, or empty): no floor under `floor` and no mark colour (a strip followed
  /// down a straight line stays in place in the view as well).
  void learn(const cv::Mat& bgr, const FloorModel& floor, const cv::Mat& classes);
  /// All learn_frames frames taken: the mask is final for this geometry.
  bool learnt() const { return learnt_; }
  int framesLearnt() const { return frames_; }
  /// CV_8U, 255 on the robot's own pixels: the outline learnt so far, or the search region before
  /// any frame. Empty when there is no body in view (or the mask is disabled).
  const cv::Mat& mask() const { return frames_ > 0 ? learnt_mask_ : search_; }
  /// The same grown by 2 px (what a blob touching the body touches).
  const cv::Mat& touching() const { return touching_; }
  /// The nominal outline (the boxes projected through the calibrated intrinsics).
  const cv::Mat& nominal() const { return nominal_; }
  /// Increments whenever mask() changes.
  uint64_t revision() const { return revision_; }
  const SelfMaskOptions& options() const { return options_; }

 private:
  SelfMaskOptions options_;
  std::vector<BodyBox> boxes_;
  CameraIntrinsics k_;
  bool has_geometry_ = false;
  cv::Mat nominal_, search_, evidence_, opened_, learnt_mask_, touching_, labels_, not_floor_;
  int frames_ = 0;
  bool learnt_ = false;
  /// The masks learnt for the geometries left since (a zoom or opening the robot returns to).
  struct Learnt {
    std::vector<BodyBox> boxes;
    CameraIntrinsics k;
    cv::Mat mask, touching;
  };
  std::vector<Learnt> learnt_cache_;
  uint64_t revision_ = 0;
};

}  // namespace mmh::perception
