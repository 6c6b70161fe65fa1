#include "mmh/mission/gaze.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "mmh/common/error.hpp"

namespace mmh::mission {

namespace {

constexpr double kProbeRad = deg2rad(30.0);  ///< first-joint swing used to find its axis
constexpr double kStepM = 0.02;              ///< walk along the curve

double bearing(const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
  const Eigen::Vector2d d = to - from;
  return std::atan2(d.y(), d.x());
}

/// Centre of the circle through three points; nullopt when they are collinear.
std::optional<Eigen::Vector2d> circumcentre(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                            const Eigen::Vector2d& c) {
  const double d =
      2.0 * (a.x() * (b.y() - c.y()) + b.x() * (c.y() - a.y()) + c.x() * (a.y() - b.y()));
  if (std::abs(d) < 1e-12) return std::nullopt;
  const double a2 = a.squaredNorm(), b2 = b.squaredNorm(), c2 = c.squaredNorm();
  return Eigen::Vector2d((a2 * (b.y() - c.y()) + b2 * (c.y() - a.y()) + c2 * (a.y() - b.y())) / d,
                         (a2 * (c.x() - b.x()) + b2 * (a.x() - c.x()) + c2 * (b.x() - a.x())) / d);
}

}  // namespace

std::optional<Eigen::Vector2d> viewCentre(const drivers::ArmModel& arm, const Eigen::VectorXd& q) {
  const Eigen::Isometry3d X_BC = arm.cameraPose(q);
  const Eigen::Vector3d c = X_BC.translation(), z = X_BC.linear().col(2);
  if (z.z() > -1e-6 || c.z() <= 0.0) return std::nullopt;
  return Eigen::Vector2d((c + (-c.z() / z.z()) * z).head<2>());
}

WaistGaze::WaistGaze(const drivers::ArmModel& arm, const Eigen::VectorXd& q_drive,
                     const drivers::BaseConfig& base, const navigation::GazeOptions& options)
    : q_drive_(q_drive), o_(options), yaw_cmd_(q_drive[0]) {
  arm.checkSize(q_drive, "WaistGaze: the driving pose");
  if (o_.max_rate_radps > arm.maxSpeed()[0]) {
    throw InputError("gaze: max_rate_deg_s exceeds the first joint's max_speed_deg_s");
  }
  lo_ = std::max(arm.lower()[0], q_drive[0] - o_.max_yaw_rad);
  hi_ = std::min(arm.upper()[0], q_drive[0] + o_.max_yaw_rad);
  // The first joint's axis: the circle the view centre runs on as the joint swings.
  Eigen::VectorXd qm = q_drive, qp = q_drive;
  qm[0] -= kProbeRad;
  qp[0] += kProbeRad;
  const auto v0 = viewCentre(arm, q_drive), vm = viewCentre(arm, qm), vp = viewCentre(arm, qp);
  if (!v0 || !vm || !vp) throw InputError("gaze: the driving pose does not look at the floor");
  const double z0 = arm.cameraPose(q_drive).translation().z();
  const auto pivot = circumcentre(*vm, *v0, *vp);
  if (!pivot || std::abs(arm.cameraPose(qm).translation().z() - z0) > 1e-6 ||
      std::abs(arm.cameraPose(qp).translation().z() - z0) > 1e-6) {
    throw InputError("gaze: the arm's first joint must turn about a vertical axis");
  }
  p_B_pivot_ = *pivot;
  look_radius_m_ = (*v0 - p_B_pivot_).norm();
  bearing0_rad_ = bearing(p_B_pivot_, *v0);
  // The safe envelope: camera and flange over the base's footprint at both ends of the swing.
  const double x0 = base.footprint_center_x_m - 0.5 * base.length_m;
  const double x1 = base.footprint_center_x_m + 0.5 * base.length_m;
  for (const double yaw : {lo_, hi_}) {
    Eigen::VectorXd q = q_drive;
    q[0] = yaw;
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(arm.cameraPose(q).translation()),
                                     Eigen::Vector3d(arm.forward(q).translation())}) {
      if (p.x() < x0 || p.x() > x1 || std::abs(p.y()) > 0.5 * base.width_m) {
        char deg[32];
        std::snprintf(deg, sizeof(deg), "%+.1f", rad2deg(yaw - q_drive[0]));
        throw InputError(
            std::string("gaze: at ") + deg +
            " deg the camera or flange leaves the base's footprint; lower max_yaw_deg");
      }
    }
  }
}

double WaistGaze::yawFor(const Eigen::Vector2d& p_B) const {
  const double a = q_drive_[0] + wrapAngle(bearing(p_B_pivot_, p_B) - bearing0_rad_);
  return std::clamp(a, lo_, hi_);
}

Eigen::VectorXd WaistGaze::step(double yaw_rad, double dt_s) {
  const double want = std::clamp(yaw_rad, lo_, hi_);
  const double max_step = o_.max_rate_radps * std::max(dt_s, 0.0);
  yaw_cmd_ += std::clamp(want - yaw_cmd_, -max_step, max_step);
  Eigen::VectorXd q = q_drive_;
  q[0] = yaw_cmd_;
  return q;
}

std::optional<Eigen::Vector2d> gazeTarget(const navigation::PathCurve& curve, double s_robot_m,
                                          const Pose2& X_OB, const Eigen::Vector2d& p_B_pivot,
                                          double look_radius_m, double ahead_of_last_mark_m) {
  if (curve.empty()) return std::nullopt;
  const Pose2 X_BO = X_OB.inverse();
  const double s_end = curve.lastKnotS() + ahead_of_last_mark_m;
  Eigen::Vector2d last = X_BO.apply(curve.extrapolated(s_robot_m).p);
  for (double s = s_robot_m + kStepM; s <= s_end; s += kStepM) {
    const Eigen::Vector2d p = X_BO.apply(curve.extrapolated(s).p);
    const double r = (p - p_B_pivot).norm();
    if (r >= look_radius_m) {
      // Between the last step and this one, where the distance crosses the radius.
      const double r_last = (last - p_B_pivot).norm();
      const double w =
          r > r_last ? std::clamp((look_radius_m - r_last) / (r - r_last), 0.0, 1.0) : 1.0;
      return Eigen::Vector2d(last + w * (p - last));
    }
    last = p;
  }
  const Eigen::Vector2d end = X_BO.apply(curve.extrapolated(s_end).p);
  // Too near the pivot for a bearing to mean anything: no target (the driving pose).
  if ((end - p_B_pivot).norm() < 0.25 * look_radius_m) return std::nullopt;
  return end;
}

}  // namespace mmh::mission
