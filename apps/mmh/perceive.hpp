#pragma once

#include <Eigen/Geometry>
#include <atomic>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mmh/common/camera_model.hpp"
#include "mmh/perception/landmarks.hpp"

namespace mmh::app {

/// A camera file for one image: `camera:` intrinsics (see loadCameraConfig: inline, or a ROS
/// camera_info YAML named by `camera_info:`), `zoom` (optional,
/// default the wide end) and `pose_in_base: {xyz, rpy_deg}`, the camera body (x forward, y left,
/// z up) in the base frame; the optical frame follows from it.
struct PosedCamera {
  CameraConfig config;
  double zoom = 1.0;
  CameraIntrinsics intrinsics;                             ///< config at zoom
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();  ///< optical frame in B
};

PosedCamera loadPosedCamera(const std::string& path);

nlohmann::json detectionsJson(const std::vector<perception::Landmark>& landmarks);

/// `mmh perceive`: landmark pipeline on one image file; writes detections.json, annotated.png and
/// mask.png (the binary mark mask after opening and closing) into out_dir. Throws InputError for a
/// missing or unreadable image or a bad file.
/// Also obstacle_mask.png (255 on obstacle pixels) and obstacles.json (one entry per image column:
/// foot pixel and its floor point in the base frame, or null; the floor model used). The floor
/// model is learnt from the image's reference area unless `floor_model_file` names a saved one;
/// `save_floor_model` writes the model used. An empty reference area is an InputError.
nlohmann::json perceiveImage(const std::string& image_path, const std::string& camera_file,
                             const std::string& perception_file, const std::string& out_dir,
                             const std::string& floor_model_file = "",
                             const std::string& save_floor_model = "",
                             const std::string& site_file = "");

/// The rejected mark candidates, each with its reason and its measures on the floor.
nlohmann::json rejectedJson(const std::vector<perception::RejectedCandidate>& rejected);

nlohmann::json floorModelJson(const perception::FloorModel& m);

/// `mmh replay`: the landmark pipeline on every frame of a source: an image folder (replay
/// camera), a video file or a camera device index (OpenCV VideoCapture). Writes
/// `detections.jsonl` (one line per frame: frame, stamp_s, detections) and every
/// `annotate_every`-th frame annotated as PNG. Returns the number of frames processed.
/// Stops at the end of the source, after `max_frames` (> 0), or when `*stop` turns true (Ctrl-C on
/// a live camera); what was processed is written in every case.
int replaySource(const std::string& source, const std::string& camera_file,
                 const std::string& perception_file, const std::string& out_dir, int max_frames,
                 int annotate_every, const std::atomic<bool>* stop = nullptr,
                 const std::string& site_file = "");

/// The perception file's options with the mark geometry of a site file (the shipped geometry when
/// `site_file` is empty).
perception::PerceptionConfig loadPerceptionWithSite(const std::string& perception_file,
                                                    const std::string& site_file);

}  // namespace mmh::app
