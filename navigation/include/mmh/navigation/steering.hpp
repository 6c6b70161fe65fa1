#pragma once

#include <string>

#include "mmh/common/config.hpp"
#include "mmh/common/geometry.hpp"

namespace mmh::navigation {

/// Parameters of eqs. (6)-(7).
struct SteeringOptions {
  double d_max_m = 0.30;                 ///< lateral error at which steering saturates
  double steer_max_rad = deg2rad(40.0);  ///< theta_steerMax
  double steer_gamma = 1.0;              ///< gamma of eq. (6)
  double v_max_mps = 0.40;               ///< V_max
  double v_min_mps = 0.05;               ///< V_min: the robot never stalls
  double speed_gamma = 2.0;              ///< gamma of eq. (7)
  double turn_gain_per_s = 2.0;          ///< omega = gain * theta_steer
  double omega_max_radps = 1.0;

  std::string validate() const;
};

SteeringOptions loadSteeringOptions(const ConfigNode& node);

/// Eq. (6): theta_steer = -theta_err - sign(d) theta_steerMax (|d| / d_max)^gamma, saturated at
/// |d| >= d_max. d > 0 when the robot is left of the path (REP-103), so the result turns right.
double steeringAngle(double d_m, double theta_err_rad, const SteeringOptions& o);

/// Eq. (7): V = (V_max - V_min) (1 - |theta_steer / theta_steerMax|)^gamma + V_min, V_min beyond.
double headingSpeed(double theta_steer_rad, const SteeringOptions& o);

/// Turn rate for a steering angle: gain * theta_steer, clamped to omega_max.
double turnRate(double theta_steer_rad, const SteeringOptions& o);

}  // namespace mmh::navigation
