#include "perceive.hpp"

#include <opencv2/imgcodecs.hpp>

#include "mmh/common/geometry.hpp"
#include "report.hpp"
#include "scenario.hpp"

namespace mmh::app {

PosedCamera loadPosedCamera(const std::string& path) {
  const ConfigNode root = ConfigNode::loadFile(path);
  const CameraConfig cfg = loadCameraConfig(root.child("camera"));
  const double zoom = root.numberOr("zoom", cfg.zoom_min, cfg.zoom_min, cfg.zoom_max);
  PosedCamera c;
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
  perception::ProjectionModel model = perception::ProjectionModel::kExact;
  const perception::LandmarkOptions options = loadPerceptionFile(perception_file, &model);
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
  writeFileAtomic(out_dir + "/detections.json", out.dump(2) + "\n");
  return out;
}

}  // namespace mmh::app
