#pragma once

#include <Eigen/Geometry>

namespace mmh::manipulation {

/// A rigid-body velocity: linear (m/s) and angular (rad/s) parts, both expressed in one frame.
struct Twist {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
};

/// §IV: the fuzzy controllers command the camera in its own frame C, the arm takes motions of the
/// end-effector E. Camera and end-effector are one rigid body, so the end-effector's twist (in E)
/// is the adjoint of the camera's: w_E = R_EC w_C, v_E = R_EC v_C + p_EC x w_E. X_EC is only the
/// nominal mounting; the online tuning of the rule consequents absorbs its error.
Twist cameraTwistToEndEffector(const Twist& V_C, const Eigen::Isometry3d& X_EC);

}  // namespace mmh::manipulation
