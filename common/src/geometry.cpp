#include "mmh/common/geometry.hpp"

#include <algorithm>

namespace mmh {

double wrapAngle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

double wrapHalfTurn(double a) {
  while (a > 0.5 * kPi) a -= kPi;
  while (a <= -0.5 * kPi) a += kPi;
  return a;
}

Eigen::Isometry3d makePose(const Eigen::Vector3d& p, double roll, double pitch, double yaw) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = p;
  return X;
}

Eigen::Vector3d rollPitchYaw(const Eigen::Matrix3d& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return {roll, pitch, yaw};
}

Eigen::Isometry3d opticalInBody() {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  // Columns: the optical axes expressed in the body frame.
  X.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return X;
}

Pose2 Pose2::operator*(const Pose2& o) const {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {x + c * o.x - s * o.y, y + s * o.x + c * o.y, wrapAngle(yaw + o.yaw)};
}

Pose2 Pose2::inverse() const {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {-(c * x + s * y), -(-s * x + c * y), wrapAngle(-yaw)};
}

Eigen::Vector2d Pose2::apply(const Eigen::Vector2d& p) const {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {x + c * p.x() - s * p.y(), y + s * p.x() + c * p.y()};
}

Eigen::Isometry3d Pose2::to3d() const { return makePose({x, y, 0.0}, 0.0, 0.0, yaw); }

Pose2 Pose2::from3d(const Eigen::Isometry3d& X) {
  const Eigen::Vector3d t = X.translation();
  return {t.x(), t.y(), std::atan2(X.linear()(1, 0), X.linear()(0, 0))};
}

}  // namespace mmh
