#pragma once

#include "mmh/common/config.hpp"
#include "mmh/common/geometry.hpp"

namespace mmh::drivers {

/// Geometry and limits of the differential-drive base. B sits on the floor midway between the
/// drive wheels, x forward.
struct BaseConfig {
  double wheel_separation_m = 0.50;
  double length_m = 0.80;             ///< footprint along x
  double width_m = 0.60;              ///< footprint along y
  double height_m = 0.80;             ///< deck height
  double footprint_center_x_m = 0.0;  ///< footprint centre along x_B
  double max_wheel_speed_mps = 0.6;
  double max_wheel_accel_mps2 = 1.0;

  /// Distance from B to the front edge of the footprint.
  double frontEdgeX() const { return footprint_center_x_m + 0.5 * length_m; }
};

BaseConfig loadBaseConfig(const ConfigNode& node);

struct Odometry {
  Pose2 X_OB;          ///< pose of B in the odometry frame O
  double v_mps = 0.0;  ///< measured forward speed
  double omega_radps = 0.0;
  double stamp_s = 0.0;
};

/// A mobile base driven by forward speed and turn rate.
class MobileBase {
 public:
  virtual ~MobileBase() = default;
  /// REP-103: v along x_B, omega counter-clockwise about z.
  virtual void command(double v_mps, double omega_radps) = 0;
  virtual Odometry odometry() const = 0;
};

}  // namespace mmh::drivers
