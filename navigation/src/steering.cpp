#include "mmh/navigation/steering.hpp"

#include <algorithm>
#include <cmath>

#include "mmh/common/geometry.hpp"

namespace mmh::navigation {

std::string SteeringOptions::validate() const {
  if (v_min_mps > v_max_mps) return "v_min_mps must not exceed v_max_mps";
  return {};
}

SteeringOptions loadSteeringOptions(const ConfigNode& node) {
  SteeringOptions o;
  o.d_max_m = node.number("d_max_m", 1e-3, 10.0);
  o.steer_max_rad = deg2rad(node.number("steer_max_deg", 1.0, 90.0));
  o.steer_gamma = node.number("steer_gamma", 0.1, 10.0);
  o.v_max_mps = node.number("v_max_mps", 0.01, 5.0);
  o.v_min_mps = node.number("v_min_mps", 0.0, 5.0);
  o.speed_gamma = node.number("speed_gamma", 0.1, 10.0);
  o.turn_gain_per_s = node.number("turn_gain_per_s", 0.01, 100.0);
  o.omega_max_radps = node.number("omega_max_radps", 0.01, 20.0);
  if (const auto err = o.validate(); !err.empty()) node.fail("v_min_mps", err);
  return o;
}

double steeringAngle(double d_m, double theta_err_rad, const SteeringOptions& o) {
  const double sign = d_m > 0.0 ? 1.0 : (d_m < 0.0 ? -1.0 : 0.0);
  const double ratio = std::abs(d_m) / o.d_max_m;
  const double lateral =
      ratio < 1.0 ? o.steer_max_rad * std::pow(ratio, o.steer_gamma) : o.steer_max_rad;
  return -theta_err_rad - sign * lateral;
}

double headingSpeed(double theta_steer_rad, const SteeringOptions& o) {
  const double ratio = std::abs(theta_steer_rad / o.steer_max_rad);
  if (ratio >= 1.0) return o.v_min_mps;
  return (o.v_max_mps - o.v_min_mps) * std::pow(1.0 - ratio, o.speed_gamma) + o.v_min_mps;
}

double turnRate(double theta_steer_rad, const SteeringOptions& o) {
  return std::clamp(o.turn_gain_per_s * theta_steer_rad, -o.omega_max_radps, o.omega_max_radps);
}

}  // namespace mmh::navigation
