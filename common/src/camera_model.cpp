#include "mmh/common/camera_model.hpp"

#include <cmath>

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

CameraConfig loadCameraConfig(const ConfigNode& node) {
  CameraConfig c;
  c.wide.width = node.integer("width_px", 16, 8192);
  c.wide.height = node.integer("height_px", 16, 8192);
  if (node.has("hfov_deg")) {
    const double hfov = node.number("hfov_deg", -1e9, 1e9);
    if (!(hfov > 1.0 && hfov < 170.0)) {
      node.fail("hfov_deg", "impossible field of view, must be in (1, 170) degrees");
    }
    c.wide.fx = 0.5 * c.wide.width / std::tan(0.5 * deg2rad(hfov));
    c.wide.fy = c.wide.fx;
    c.wide.cx = 0.5 * c.wide.width;
    c.wide.cy = 0.5 * c.wide.height;
    for (const char* k : {"fx", "fy", "cx", "cy"}) {
      if (node.has(k)) node.fail(k, "give either hfov_deg or fx, fy, cx, cy, not both");
    }
  } else {
    c.wide.fx = node.number("fx", 1e-3, 1e6);
    c.wide.fy = node.number("fy", 1e-3, 1e6);
    c.wide.cx = node.number("cx", 0.0, c.wide.width);
    c.wide.cy = node.number("cy", 0.0, c.wide.height);
    const double hfov = rad2deg(c.wide.hfovRad());
    const double vfov = rad2deg(c.wide.vfovRad());
    if (!(hfov > 1.0 && hfov < 170.0)) node.fail("fx", "impossible horizontal field of view");
    if (!(vfov > 1.0 && vfov < 170.0)) node.fail("fy", "impossible vertical field of view");
  }
  if (node.has("distortion")) {
    const auto d = node.numbers("distortion", 5, -10.0, 10.0);
    for (int i = 0; i < 5; ++i) c.wide.distortion[i] = d[i];
  }
  if (node.has("zoom_range")) {
    const auto z = node.numbers("zoom_range", 2, 1.0, 100.0);
    if (z[1] < z[0]) node.fail("zoom_range", "max must not be below min");
    c.zoom_min = z[0];
    c.zoom_max = z[1];
  }
  c.frame_rate_hz = node.numberOr("frame_rate_hz", c.frame_rate_hz, 0.5, 1000.0);
  c.noise_sigma = node.numberOr("noise_sigma", c.noise_sigma, 0.0, 100.0);
  return c;
}

}  // namespace mmh
