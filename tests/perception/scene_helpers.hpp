#pragma once
// Scene pieces the perception tests share: the navigation camera pose with the shipped camera and
// perception files, and marks and solids in the world (B = W: the robot at the origin).
#include <Eigen/Geometry>

#include "mmh/common/camera_model.hpp"
#include "mmh/common/geometry.hpp"
#include "mmh/perception/landmarks.hpp"
#include "mmh/sim/world.hpp"

namespace mmh::perception::test {

/// The shipped camera at the wide end in the paper's navigation pose (178.5 cm up, 62 deg down).
struct NavigationRig {
  CameraIntrinsics k;
  Eigen::Isometry3d X_BC;
  PerceptionConfig pc;
  NavigationRig() {
    k = loadCameraFile(std::string(MMH_CONFIG_DIR) + "/camera.yaml").atZoom(1.0);
    X_BC = makePose({0.3979, 0.0, 1.785}, 0, deg2rad(62), 0) * opticalInBody();
    pc = loadPerceptionFile(std::string(MMH_CONFIG_DIR) + "/perception.yaml");
  }
};

inline sim::FloorMark strip(double x, double y, double yaw_deg) {
  sim::FloorMark m;
  m.shape = sim::FloorMark::Shape::kStrip;
  m.X_WK = {x, y, deg2rad(yaw_deg)};
  m.length_m = 0.30;
  m.width_m = 0.05;
  return m;
}

/// A ring whose inner radius is half its outer one.
inline sim::FloorMark ring(double x, double y, double outer_radius_m) {
  sim::FloorMark m;
  m.shape = sim::FloorMark::Shape::kRing;
  m.X_WK = {x, y, 0.0};
  m.outer_radius_m = outer_radius_m;
  m.inner_radius_m = 0.5 * outer_radius_m;
  return m;
}

inline sim::Solid box(double x, double y, double yaw_deg, const Eigen::Vector3d& size,
                      const sim::Rgb& color) {
  sim::Solid s;
  s.shape = sim::Solid::Shape::kBox;
  s.X_WS = {x, y, deg2rad(yaw_deg)};
  s.size_m = size;
  s.color = color;
  return s;
}

inline sim::Solid cylinder(double x, double y, double r, double h, const sim::Rgb& color) {
  sim::Solid s;
  s.shape = sim::Solid::Shape::kCylinder;
  s.X_WS = {x, y, 0.0};
  s.radius_m = r;
  s.height_m = h;
  s.color = color;
  return s;
}

}  // namespace mmh::perception::test
