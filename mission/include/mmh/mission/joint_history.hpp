#pragma once

#include <Eigen/Core>
#include <deque>
#include <optional>

#include "mmh/drivers/arm.hpp"
#include "mmh/drivers/base.hpp"

namespace mmh::mission {

/// Joint states polled every cycle, to read the arm as it was when a frame was exposed.
class JointHistory {
 public:
  void add(const drivers::JointState& s);
  /// Linear interpolation at t_s between the bracketing states (the nearest end outside them).
  std::optional<Eigen::VectorXd> at(double t_s) const;
  /// Joint velocities at t_s: the difference quotient of the bracketing states (of the last two
  /// after them); nullopt with fewer than two states.
  std::optional<Eigen::VectorXd> rateAt(double t_s) const;

 private:
  std::deque<drivers::JointState> states_;
};

/// Odometry polled every cycle, to read where the base was when a frame was exposed (a camera
/// delivers its frames late: what a frame shows is relative to the base at its stamp).
class PoseHistory {
 public:
  void add(const drivers::Odometry& odom);
  /// X_OB at t_s, interpolated between the bracketing readings (position linearly, heading along
  /// the shorter way); the nearest end outside them; nullopt when empty.
  std::optional<Pose2> at(double t_s) const;

 private:
  std::deque<drivers::Odometry> readings_;
};

}  // namespace mmh::mission
