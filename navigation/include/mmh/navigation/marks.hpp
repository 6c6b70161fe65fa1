#pragma once

#include <Eigen/Core>

namespace mmh::navigation {

/// A floor mark as perception reports it, in the base frame B.
struct MarkObservation {
  enum class Type { kStrip, kRing } type = Type::kStrip;
  Eigen::Vector2d p_BK{0, 0};      ///< centre on the floor, m
  double orientation_B_rad = 0.0;  ///< strips: axis angle from x_B, modulo pi
  double outer_radius_m = 0.0;     ///< rings: measured outer radius on the floor (station code)
};

}  // namespace mmh::navigation
