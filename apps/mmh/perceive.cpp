#include "perceive.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>

#include "mmh/common/geometry.hpp"
#include "mmh/common/io.hpp"
#include "mmh/drivers/camera.hpp"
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

nlohmann::json detectionsJson(const std::vector<perception::Landmark>& landmarks) {
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& lm : landmarks) {
    nlohmann::json j;
    j["type"] = perception::toString(lm.type);
    j["pixel_cog"] = {lm.blob.cog_px.x, lm.blob.cog_px.y};
    j["ground_xy_m"] = {lm.p_BK.x(), lm.p_BK.y()};
    if (lm.type == perception::LandmarkType::kStrip) {
      j["orientation_rad"] = lm.orientation_B_rad;
    } else {
      j["orientation_rad"] = nullptr;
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

nlohmann::json perceiveImage(const std::string& image_path, const std::string& camera_file,
                             const std::string& perception_file, const std::string& out_dir) {
  const PosedCamera cam = loadPosedCamera(camera_file);
  const perception::PerceptionConfig pc = perception::loadPerceptionFile(perception_file);
  const perception::LandmarkOptions& options = pc.landmarks;
  const perception::ProjectionModel model = pc.projection;
  cv::Mat img = cv::imread(image_path, cv::IMREAD_COLOR);
  if (img.empty()) throw InputError(image_path + ": missing, unreadable or not an image");
  if (img.cols != cam.intrinsics.width || img.rows != cam.intrinsics.height) {
    throw InputError(image_path + ": image is " + std::to_string(img.cols) + "x" +
                     std::to_string(img.rows) + " but " + camera_file + " says " +
                     std::to_string(cam.intrinsics.width) + "x" +
                     std::to_string(cam.intrinsics.height));
  }
  const perception::GroundProjector projector(cam.intrinsics, cam.X_BC, model);
  perception::LandmarkDetector detector(options);
  const auto landmarks = detector.detect(img, projector);
  nlohmann::json out;
  out["image"] = image_path;
  out["camera_file"] = camera_file;
  out["detections"] = detectionsJson(landmarks);
  ensureDir(out_dir);
  writeImageAtomic(out_dir + "/annotated.png", perception::annotate(img, landmarks));
  writeImageAtomic(out_dir + "/mask.png", detector.mask());
  writeFileAtomic(out_dir + "/detections.json", out.dump(2) + "\n");
  return out;
}

int replaySource(const std::string& source, const std::string& camera_file,
                 const std::string& perception_file, const std::string& out_dir, int max_frames,
                 int annotate_every, const std::atomic<bool>* stop) {
  const PosedCamera cam = loadPosedCamera(camera_file);
  const perception::PerceptionConfig pc = perception::loadPerceptionFile(perception_file);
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
    lines += j.dump() + "\n";
    if (annotate_every > 0 && n % annotate_every == 0) {
      char name[64];
      std::snprintf(name, sizeof(name), "/annotated_%05d.png", n);
      writeImageAtomic(out_dir + name, perception::annotate(frame.bgr, landmarks));
    }
    ++n;
  }
  writeFileAtomic(out_dir + "/detections.jsonl", lines);
  return n;
}

}  // namespace mmh::app
