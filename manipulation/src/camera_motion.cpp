#include "mmh/manipulation/camera_motion.hpp"

namespace mmh::manipulation {

Twist cameraTwistToEndEffector(const Twist& V_C, const Eigen::Isometry3d& X_EC) {
  Twist V_E;
  V_E.w = X_EC.linear() * V_C.w;
  V_E.v = X_EC.linear() * V_C.v + X_EC.translation().cross(V_E.w);
  return V_E;
}

}  // namespace mmh::manipulation
