#include "mmh/common/camera_model.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "mmh/common/error.hpp"
#include "mmh/common/geometry.hpp"

namespace mmh {

bool CameraIntrinsics::hasDistortion() const {
  for (double d : distortion) {
    if (d != 0.0) return true;
  }
  return false;
}

double CameraIntrinsics::hfovRad() const { return 2.0 * std::atan(0.5 * width / fx); }
double CameraIntrinsics::vfovRad() const { return 2.0 * std::atan(0.5 * height / fy); }

CameraIntrinsics CameraConfig::atZoom(double zoom) const {
  CameraIntrinsics k = wide;
  k.fx *= zoom;
  k.fy *= zoom;
  return k;
}

namespace {

void checkFieldOfView(const ConfigNode& node, const CameraIntrinsics& k, const std::string& fx_key,
                      const std::string& fy_key) {
  const double hfov = rad2deg(k.hfovRad());
  const double vfov = rad2deg(k.vfovRad());
  if (!(hfov > 1.0 && hfov < 170.0)) node.fail(fx_key, "impossible horizontal field of view");
  if (!(vfov > 1.0 && vfov < 170.0)) node.fail(fy_key, "impossible vertical field of view");
}

CameraIntrinsics inlineIntrinsics(const ConfigNode& node) {
  CameraIntrinsics k;
  k.width = node.integer("width_px", 16, 8192);
  k.height = node.integer("height_px", 16, 8192);
  if (node.has("hfov_deg")) {
    const double hfov = node.number("hfov_deg", -1e9, 1e9);
    if (!(hfov > 1.0 && hfov < 170.0)) {
      node.fail("hfov_deg", "impossible field of view, must be in (1, 170) degrees");
    }
    k.fx = 0.5 * k.width / std::tan(0.5 * deg2rad(hfov));
    k.fy = k.fx;
    k.cx = 0.5 * k.width;
    k.cy = 0.5 * k.height;
    for (const char* key : {"fx", "fy", "cx", "cy"}) {
      if (node.has(key)) node.fail(key, "give either hfov_deg or fx, fy, cx, cy, not both");
    }
  } else {
    k.fx = node.number("fx", 1e-3, 1e6);
    k.fy = node.number("fy", 1e-3, 1e6);
    k.cx = node.number("cx", 0.0, k.width);
    k.cy = node.number("cy", 0.0, k.height);
    checkFieldOfView(node, k, "fx", "fy");
  }
  if (node.has("distortion")) {
    const auto d = node.numbers("distortion", 5, -10.0, 10.0);
    for (std::size_t i = 0; i < 5; ++i) k.distortion[i] = d[i];
  }
  return k;
}

/// A camera_info matrix: {rows, cols, data} with rows x cols numbers.
std::vector<double> rosMatrix(const ConfigNode& parent, const std::string& key, int rows,
                              int cols) {
  const ConfigNode m = parent.child(key);
  if (m.integer("rows", 0, 100) != rows) m.fail("rows", "must be " + std::to_string(rows));
  if (m.integer("cols", 0, 100) != cols) m.fail("cols", "must be " + std::to_string(cols));
  return m.numbers("data", rows * cols, -1e9, 1e9);
}

}  // namespace

CameraIntrinsics loadRosCameraInfo(const std::string& path) {
  const ConfigNode root = ConfigNode::loadFile(path);
  CameraIntrinsics k;
  k.width = root.integer("image_width", 16, 8192);
  k.height = root.integer("image_height", 16, 8192);
  root.stringOr("camera_name", "");
  const auto K = rosMatrix(root, "camera_matrix", 3, 3);
  k.fx = K[0];
  k.fy = K[4];
  k.cx = K[2];
  k.cy = K[5];
  if (K[1] != 0.0 || K[3] != 0.0 || K[6] != 0.0 || K[7] != 0.0 || K[8] != 1.0) {
    root.fail("camera_matrix", "must be [fx, 0, cx, 0, fy, cy, 0, 0, 1] (no skew)");
  }
  if (!(k.fx > 0.0 && k.fy > 0.0)) root.fail("camera_matrix", "focal lengths must be positive");
  if (k.cx < 0.0 || k.cx > k.width || k.cy < 0.0 || k.cy > k.height) {
    root.fail("camera_matrix", "principal point outside the image");
  }
  checkFieldOfView(root, k, "camera_matrix", "camera_matrix");
  const std::string model = root.string("distortion_model");
  if (model != "plumb_bob" && model != "rational_polynomial") {
    root.fail("distortion_model",
              "must be plumb_bob (OpenCV's k1, k2, p1, p2, k3), got '" + model + "'");
  }
  const ConfigNode dist = root.child("distortion_coefficients");
  const auto d = dist.numbers("data", -1, -10.0, 10.0);
  if (dist.integer("rows", 0, 100) * dist.integer("cols", 0, 100) != static_cast<int>(d.size())) {
    dist.fail("data", "rows x cols does not match the number of coefficients");
  }
  if (d.size() != 5 && !(model == "rational_polynomial" && d.size() == 8)) {
    dist.fail("data", "expected 5 coefficients (k1, k2, p1, p2, k3)");
  }
  for (std::size_t i = 5; i < d.size(); ++i) {
    if (d[i] != 0.0) dist.fail("data", "rational coefficients k4-k6 are not supported");
  }
  for (std::size_t i = 0; i < 5 && i < d.size(); ++i) k.distortion[i] = d[i];
  // A monocular camera: the rectification is the identity and P repeats K; read for strictness.
  rosMatrix(root, "rectification_matrix", 3, 3);
  rosMatrix(root, "projection_matrix", 3, 4);
  root.finish();
  return k;
}

CameraConfig loadCameraConfig(const ConfigNode& node) {
  CameraConfig c;
  if (node.has("camera_info")) {
    for (const char* key :
         {"width_px", "height_px", "hfov_deg", "fx", "fy", "cx", "cy", "distortion"}) {
      if (node.has(key)) node.fail(key, "give either camera_info or inline intrinsics, not both");
    }
    try {
      c.wide = loadRosCameraInfo(node.pathOf("camera_info"));
    } catch (const InputError& e) {
      throw InputError(std::string(e.what()) + " (camera_info of " + node.file() + ")");
    }
  } else {
    c.wide = inlineIntrinsics(node);
  }
  if (node.has("zoom_range")) {
    const auto z = node.numbers("zoom_range", 2, 1.0, 100.0);
    if (z[1] < z[0]) node.fail("zoom_range", "max must not be below min");
    c.zoom_min = z[0];
    c.zoom_max = z[1];
  }
  c.frame_rate_hz = node.numberOr("frame_rate_hz", c.frame_rate_hz, 0.5, 1000.0);
  return c;
}

CameraConfig loadCameraFile(const std::string& path) {
  const ConfigNode root = ConfigNode::loadFile(path);
  CameraConfig c = loadCameraConfig(root.child("camera"));
  root.finish();
  return c;
}

}  // namespace mmh
