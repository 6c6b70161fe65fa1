#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "mmh/common/geometry.hpp"
#include "mmh/drivers/arm.hpp"
#include "mmh/drivers/base.hpp"
#include "mmh/navigation/navigation_config.hpp"
#include "mmh/navigation/path_curve.hpp"

namespace mmh::mission {

/// The floor point on the camera's optical axis for joint angles q, in B; nullopt when the axis
/// does not point below the horizon.
std::optional<Eigen::Vector2d> viewCentre(const drivers::ArmModel& arm, const Eigen::VectorXd& q);

/// The eye-in-hand camera's gaze while driving: the arm's first joint, a vertical axis, swings the
/// view about its axis (the pivot), everything else stays in the driving pose. Turning the first
/// joint by a turns the view centre by a about the pivot, so the joint angle that looks at a floor
/// point is a difference of bearings.
class WaistGaze {
 public:
  /// `q_drive` is the driving pose. Throws InputError when the first joint is not vertical, when
  /// the driving pose does not look at the floor, when max_rate exceeds the joint's speed limit, or
  /// when the camera or the flange would leave the base's footprint at +-max_yaw (the arm's safe
  /// envelope over the base).
  WaistGaze(const drivers::ArmModel& arm, const Eigen::VectorXd& q_drive,
            const drivers::BaseConfig& base, const navigation::GazeOptions& options);

  const Eigen::Vector2d& pivot() const { return p_B_pivot_; }
  /// The view centre's distance from the pivot in the driving pose.
  double lookRadius() const { return look_radius_m_; }
  /// The first joint's angle whose view centre lies on the bearing of p_B from the pivot, within
  /// +-max_yaw of the driving pose and the joint's limits.
  double yawFor(const Eigen::Vector2d& p_B) const;
  /// This cycle's joint targets: the driving pose with the first joint moved from its last command
  /// towards `yaw_rad` by at most max_rate * dt.
  Eigen::VectorXd step(double yaw_rad, double dt_s);
  /// The first joint's angle commanded last (the driving pose's before the first step).
  double commanded() const { return yaw_cmd_; }
  double drivingYaw() const { return q_drive_[0]; }

 private:
  Eigen::VectorXd q_drive_;
  navigation::GazeOptions o_;
  Eigen::Vector2d p_B_pivot_{0, 0};
  double look_radius_m_ = 0.0, bearing0_rad_ = 0.0, lo_ = 0.0, hi_ = 0.0, yaw_cmd_ = 0.0;
};

/// Where the camera should look (B): the point of the path at the look radius from the pivot,
/// walking from the robot's closest point along the curve and, past the last mark, along its
/// extrapolation (the path bending on as it did) up to where the next mark is expected. When the
/// path known so far ends nearer than that, its end. nullopt without a curve.
std::optional<Eigen::Vector2d> gazeTarget(const navigation::PathCurve& curve, double s_robot_m,
                                          const Pose2& X_OB, const Eigen::Vector2d& p_B_pivot,
                                          double look_radius_m, double ahead_of_last_mark_m);

}  // namespace mmh::mission
