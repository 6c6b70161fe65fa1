#include "perceive.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>

#include "mmh/common/geometry.hpp"
#include "mmh/common/image_io.hpp"
#include "mmh/common/io.hpp"
#include "mmh/drivers/camera.hpp"
#include "mmh/mission/robot_config.hpp"
#include "mmh/navigation/station_approach.hpp"
#include "report.hpp"

namespace mmh::app {

PosedCamera loadPosedCamera(const std::string& path) {
  const ConfigNode root = ConfigNode::loadFile(path);
  const CameraConfig cfg = loadCameraConfig(root.child("camera"));
  const double zoom = root.numberOr("zoom", cfg.zoom_min, cfg.zoom_min, cfg.zoom_max);
  PosedCamera c;
  c.config = cfg;
  c.zoom = zoom;
  c.intrinsics = cfg.atZoom(zoom);
  c.X_BC = root.pose("pose_in_base") * opticalInBody();
  if (c.X_BC.translation().z() <= 0.0) root.fail("pose_in_base", "camera must be above the floor");
  root.finish();
  return c;
}

perception::PerceptionConfig loadPerceptionWithSite(const std::string& perception_file,
                                                    const std::string& site_file) {
  perception::PerceptionConfig pc = perception::loadPerceptionFile(perception_file);
  if (!site_file.empty()) {
    pc.landmarks.geometry = mission::markGeometryOf(navigation::loadSiteFile(site_file));
  }
  return pc;
}

nlohmann::json rejectedJson(const std::vector<perception::RejectedCandidate>& rejected) {
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& c : rejected) {
    nlohmann::json j;
    j["reason"] = c.reason;
    j["pixel_cog"] = {c.blob.cog_px.x, c.blob.cog_px.y};
    j["area_px"] = c.blob.area_px;
    j["holes"] = c.blob.holes;
    j["aspect_ratio"] = c.blob.aspect_ratio;
    j["roundness"] = c.blob.roundness;
    if (c.reason == "surround") {
      j["surround_intensity_sigma"] = c.surround_intensity_sigma;
      j["surround_chroma_sigma"] = c.surround_chroma_sigma;
    }
    if (c.reason == "size" || c.reason == "range" || c.reason == "surround") {
      j["ground_xy_m"] = {c.p_BK.x(), c.p_BK.y()};
      if (c.blob.holes == 0) {
        j["length_m"] = c.length_m;
        j["width_m"] = c.width_m;
      } else {
        j["outer_radius_m"] = c.outer_radius_m;
        j["inner_radius_m"] = c.inner_radius_m;
      }
    }
    arr.push_back(j);
  }
  return arr;
}

nlohmann::json detectionsJson(const std::vector<perception::Landmark>& landmarks) {
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& lm : landmarks) {
    nlohmann::json j;
    j["type"] = perception::toString(lm.type);
    j["pixel_cog"] = {lm.blob.cog_px.x, lm.blob.cog_px.y};
    j["ground_xy_m"] = {lm.p_BK.x(), lm.p_BK.y()};
    if (lm.type == perception::LandmarkType::kStrip) {
      j["orientation_rad"] = lm.orientation_B_rad;
      j["length_m"] = lm.length_m;
      j["width_m"] = lm.width_m;
    } else {
      j["orientation_rad"] = nullptr;
      j["outer_radius_m"] = lm.outer_radius_m;
      j["inner_radius_m"] = lm.inner_radius_m;
    }
    j["area_px"] = lm.blob.area_px;
    j["roundness"] = lm.blob.roundness;
    j["holes"] = lm.blob.holes;
    j["aspect_ratio"] = lm.blob.aspect_ratio;
    j["principal_axis_px_rad"] = lm.blob.axis_angle_rad;
    arr.push_back(j);
  }
  return arr;
}

nlohmann::json floorModelJson(const perception::FloorModel& m) {
  nlohmann::json classes = nlohmann::json::array();
  for (const auto& c : m.classes()) {
    nlohmann::json j = {{"chromatic", c.chromatic}, {"sat_mean", c.sat_mean},
                        {"sat_sigma", c.sat_sigma}, {"int_mean", c.int_mean},
                        {"int_sigma", c.int_sigma}, {"weight", c.weight}};
    if (c.chromatic) {
      j["hue_mean_deg"] = c.hue_mean_deg;
      j["hue_sigma_deg"] = c.hue_sigma_deg;
    }
    classes.push_back(j);
  }
  return {{"version", perception::FloorModel::kFileVersion},
          {"k_sigma", m.options().k_sigma},
          {"chroma_sat_min", m.options().chroma_sat_min},
          {"classes", classes}};
}

nlohmann::json perceiveImage(const std::string& image_path, const std::string& camera_file,
                             const std::string& perception_file, const std::string& out_dir,
                             const std::string& floor_model_file,
                             const std::string& save_floor_model, const std::string& site_file) {
  const PosedCamera cam = loadPosedCamera(camera_file);
  const perception::PerceptionConfig pc = loadPerceptionWithSite(perception_file, site_file);
  const perception::LandmarkOptions& options = pc.landmarks;
  const perception::ProjectionModel model = pc.projection;
  cv::Mat img = readImage(image_path, cv::IMREAD_COLOR);
  if (img.cols != cam.intrinsics.width || img.rows != cam.intrinsics.height) {
    throw InputError(image_path + ": image is " + std::to_string(img.cols) + "x" +
                     std::to_string(img.rows) + " but " + camera_file + " says " +
                     std::to_string(cam.intrinsics.width) + "x" +
                     std::to_string(cam.intrinsics.height));
  }
  const perception::GroundProjector projector(cam.intrinsics, cam.X_BC, model);
  perception::LandmarkDetector detector(options);
  const auto landmarks = detector.detect(img, projector);
  // Obstacles: the floor model from a file or from the image's own reference area.
  perception::ObstacleDetector obstacles(pc.obstacles);
  const cv::Mat& marks = detector.markMask(pc.obstacles.mark_margin_px);
  std::string model_source = "reference area";
  if (!floor_model_file.empty()) {
    obstacles.setFloorModel(perception::FloorModel::load(floor_model_file));
    model_source = floor_model_file;
  } else {
    const cv::Rect ref = pc.obstacles.reference.rect(img.size());
    const int used = obstacles.learnFloor(detector.filtered(), marks);
    if (obstacles.floorModel().empty()) {
      throw InputError(image_path + ": the floor reference area (" + std::to_string(ref.width) +
                       "x" + std::to_string(ref.height) + " px at " + std::to_string(ref.x) + "," +
                       std::to_string(ref.y) + ") holds " + std::to_string(used) +
                       " usable floor pixels, fewer than obstacles.min_reference_px = " +
                       std::to_string(pc.obstacles.min_reference_px) + " in " + perception_file +
                       "; give a saved model with --floor-model");
    }
  }
  const auto& columns = obstacles.detect(detector.filtered(), marks, projector);
  nlohmann::json cols = nlohmann::json::array();
  int feet = 0;
  for (const auto& c : columns) {
    nlohmann::json j;
    j["u"] = c.u;
    if (c.hasFoot()) {
      ++feet;
      j["foot_px"] = {c.u, c.foot_v};
      j["ground_xy_m"] = {c.p_B_far.x(), c.p_B_far.y()};
    } else {
      j["foot_px"] = nullptr;
      j["ground_xy_m"] = nullptr;
    }
    cols.push_back(j);
  }
  nlohmann::json obs;
  obs["image"] = image_path;
  obs["frame"] = "base";
  obs["floor_model_source"] = model_source;
  obs["floor_model"] = floorModelJson(obstacles.floorModel());
  obs["obstacle_pixels"] = cv::countNonZero(obstacles.mask());
  obs["columns_with_foot"] = feet;
  obs["columns"] = cols;
  nlohmann::json out;
  out["image"] = image_path;
  out["camera_file"] = camera_file;
  out["detections"] = detectionsJson(landmarks);
  out["rejected"] = rejectedJson(detector.rejected());
  ensureDir(out_dir);
  writeImageAtomic(out_dir + "/annotated.png",
                   perception::annotate(img, landmarks, detector.rejected()));
  writeImageAtomic(out_dir + "/mask.png", detector.mask());
  writeImageAtomic(out_dir + "/obstacle_mask.png", obstacles.mask());
  writeFileAtomic(out_dir + "/obstacles.json", obs.dump(2) + "\n");
  writeFileAtomic(out_dir + "/detections.json", out.dump(2) + "\n");
  if (!save_floor_model.empty()) obstacles.floorModel().save(save_floor_model);
  out["columns_with_foot"] = feet;
  return out;
}

int replaySource(const std::string& source, const std::string& camera_file,
                 const std::string& perception_file, const std::string& out_dir, int max_frames,
                 int annotate_every, const std::atomic<bool>* stop, const std::string& site_file) {
  const PosedCamera cam = loadPosedCamera(camera_file);
  const perception::PerceptionConfig pc = loadPerceptionWithSite(perception_file, site_file);
  const perception::LandmarkOptions& options = pc.landmarks;
  const perception::ProjectionModel model = pc.projection;
  std::unique_ptr<drivers::Camera> camera;
  std::error_code ec;
  if (std::filesystem::is_directory(source, ec)) {
    camera = std::make_unique<drivers::ReplayCamera>(source, cam.config);
  } else {
    camera = std::make_unique<drivers::VideoCaptureCamera>(source, cam.config);
  }
  camera->setZoom(cam.zoom);
  ensureDir(out_dir);
  perception::LandmarkDetector detector(options);
  std::string lines;
  drivers::Frame frame;
  int n = 0;
  while ((max_frames <= 0 || n < max_frames) && !(stop && stop->load()) && camera->grab(frame)) {
    if (frame.bgr.cols != cam.intrinsics.width || frame.bgr.rows != cam.intrinsics.height) {
      throw InputError(source + ": frame " + std::to_string(n) + " is " +
                       std::to_string(frame.bgr.cols) + "x" + std::to_string(frame.bgr.rows) +
                       " but " + camera_file + " says " + std::to_string(cam.intrinsics.width) +
                       "x" + std::to_string(cam.intrinsics.height));
    }
    const perception::GroundProjector projector(camera->intrinsics(), cam.X_BC, model);
    const auto landmarks = detector.detect(frame.bgr, projector);
    nlohmann::json j;
    j["frame"] = n;
    j["stamp_s"] = frame.stamp_s;
    j["detections"] = detectionsJson(landmarks);
    j["rejected"] = rejectedJson(detector.rejected());
    lines += j.dump() + "\n";
    if (annotate_every > 0 && n % annotate_every == 0) {
      char name[64];
      std::snprintf(name, sizeof(name), "/annotated_%05d.png", n);
      writeImageAtomic(out_dir + name,
                       perception::annotate(frame.bgr, landmarks, detector.rejected()));
    }
    ++n;
  }
  if (n == 0 && !(stop && stop->load())) {
    throw InputError(source + ": no frame could be read (not a video OpenCV can decode)");
  }
  writeFileAtomic(out_dir + "/detections.jsonl", lines);
  return n;
}

}  // namespace mmh::app
