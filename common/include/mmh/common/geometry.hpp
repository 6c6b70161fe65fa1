#pragma once

#include <Eigen/Geometry>
#include <cmath>

namespace mmh {

constexpr double kPi = 3.14159265358979323846;

constexpr double deg2rad(double deg) { return deg * kPi / 180.0; }
constexpr double rad2deg(double rad) { return rad * 180.0 / kPi; }

/// Wraps an angle to (-pi, pi].
double wrapAngle(double a);
/// The angle of a line (an axis with no front) wrapped to (-pi/2, pi/2].
double wrapHalfTurn(double a);

/// R = Rz(yaw) * Ry(pitch) * Rx(roll), angles in rad (fixed-axis roll-pitch-yaw, as URDF).
Eigen::Isometry3d makePose(const Eigen::Vector3d& p, double roll, double pitch, double yaw);

/// Roll, pitch, yaw (rad) of a rotation, inverse of makePose's convention.
Eigen::Vector3d rollPitchYaw(const Eigen::Matrix3d& R);

/// Rotation from a camera body frame (REP-103: x forward, y left, z up) to the optical frame of
/// OpenCV (x right, y down, z forward): X_BC = X_B_body * opticalInBody().
Eigen::Isometry3d opticalInBody();

/// A planar pose (x, y in m, yaw in rad) of a frame on the floor, e.g. X_WB.
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;

  /// this * other: frames chain like X_AB * X_BC = X_AC.
  Pose2 operator*(const Pose2& o) const;
  Pose2 inverse() const;
  /// Maps a point given in this pose's frame into the parent frame.
  Eigen::Vector2d apply(const Eigen::Vector2d& p) const;
  Eigen::Isometry3d to3d() const;
  static Pose2 from3d(const Eigen::Isometry3d& X);
};

}  // namespace mmh
