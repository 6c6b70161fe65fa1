#include "mmh/drivers/base.hpp"

namespace mmh::drivers {

BaseConfig loadBaseConfig(const ConfigNode& node) {
  BaseConfig c;
  c.wheel_separation_m = node.number("wheel_separation_m", 0.05, 5.0);
  c.length_m = node.number("length_m", 0.05, 10.0);
  c.width_m = node.number("width_m", 0.05, 10.0);
  c.height_m = node.number("height_m", 0.05, 5.0);
  c.footprint_center_x_m = node.number("footprint_center_x_m", -5.0, 5.0);
  c.max_wheel_speed_mps = node.number("max_wheel_speed_mps", 0.01, 10.0);
  c.max_wheel_accel_mps2 = node.number("max_wheel_accel_mps2", 0.01, 100.0);
  return c;
}

}  // namespace mmh::drivers
