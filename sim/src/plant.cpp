#include "mmh/sim/plant.hpp"

#include <cmath>
#include <stdexcept>

namespace mmh::sim {

CameraConfig trueCamera(const CameraConfig& calibrated, const CameraPlant& plant) {
  CameraConfig c = calibrated;
  c.wide.fx *= 1.0 + plant.focal_error;
  c.wide.fy *= 1.0 + plant.focal_error;
  c.wide.cx += plant.principal_point_error_px.x();
  c.wide.cy += plant.principal_point_error_px.y();
  for (std::size_t i = 0; i < 5; ++i) c.wide.distortion[i] += plant.distortion_residual[i];
  return c;
}

drivers::ArmModel trueArm(const drivers::ArmModel& nominal, const ArmPlant& plant) {
  if (plant.link_length_error_m.empty()) return nominal;
  return nominal.withLinkLengthErrors(plant.link_length_error_m);
}

Eigen::VectorXd gravitySag(const drivers::ArmModel& arm, const Eigen::VectorXd& q,
                           double sag_rad_per_m) {
  Eigen::VectorXd sag = Eigen::VectorXd::Zero(arm.dof());
  if (sag_rad_per_m == 0.0) return sag;
  const std::vector<Eigen::Isometry3d> frames = arm.jointFrames(q);
  const std::vector<int> axes = arm.axes();
  const Eigen::Vector3d p_flange = arm.forward(q).translation();
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  for (int j = 0; j < arm.dof(); ++j) {
    const Eigen::Vector3d a = frames[j].linear().col(axes[j]);
    const Eigen::Vector3d lever = p_flange - frames[j].translation();
    const Eigen::Vector3d horizontal = a.cross(up);
    if (horizontal.norm() < 0.5) continue;  // an axis within 30 deg of vertical carries no sag
    // The reach gravity pulls on: the lever's part across the axis in the horizontal plane.
    const double reach = std::abs(lever.dot(horizontal.normalized()));
    // Turning about a by +d moves the flange by d * (a x lever); the sag turns it downwards.
    const double rise = a.cross(lever).z();
    if (std::abs(rise) < 1e-9) continue;
    sag[j] = -std::copysign(sag_rad_per_m * reach, rise);
  }
  return sag;
}

}  // namespace mmh::sim
