#include "mmh/manipulation/camera_motion.hpp"

#include <gtest/gtest.h>

#include <random>

#include "mmh/common/geometry.hpp"

namespace mmh::manipulation {
namespace {

TEST(CameraMotion, EndEffectorTwistMatchesFiniteDifferenceOfTheRigidBody) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d X_WE = makePose({u(rng), u(rng), 1 + u(rng)}, u(rng), u(rng), u(rng));
    const Eigen::Isometry3d X_EC =
        makePose({0.1 * u(rng), 0.1 * u(rng), 0.05 + 0.1 * u(rng)}, u(rng), u(rng), u(rng));
    Twist V_C;
    V_C.v = {u(rng), u(rng), u(rng)};
    V_C.w = {u(rng), u(rng), u(rng)};
    // Move the camera by its body twist for dt, carry the end-effector along rigidly.
    const double dt = 1e-6;
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    step.linear() = Eigen::AngleAxisd(V_C.w.norm() * dt, V_C.w.normalized()).toRotationMatrix();
    step.translation() = V_C.v * dt;
    const Eigen::Isometry3d X_WE1 = X_WE * X_EC * step * X_EC.inverse();
    const Eigen::Isometry3d dX = X_WE.inverse() * X_WE1;  // E's motion in E
    const Eigen::AngleAxisd aa(dX.linear());
    const Eigen::Vector3d w_fd = aa.axis() * aa.angle() / dt;
    const Eigen::Vector3d v_fd = dX.translation() / dt;
    const Twist V_E = cameraTwistToEndEffector(V_C, X_EC);
    EXPECT_LT((V_E.w - w_fd).norm(), 1e-4);
    EXPECT_LT((V_E.v - v_fd).norm(), 1e-4);
  }
}

TEST(CameraMotion, PureTranslationOfACameraWithoutOffsetIsRotatedOnly) {
  // Camera rotated -90 deg about z_E, at the flange: moving along x_C is moving along -y_E.
  const Eigen::Isometry3d X_EC = makePose({0, 0, 0}, 0, 0, deg2rad(-90));
  Twist V_C;
  V_C.v = {0.1, 0, 0};
  const Twist V_E = cameraTwistToEndEffector(V_C, X_EC);
  EXPECT_TRUE(V_E.v.isApprox(Eigen::Vector3d(0, -0.1, 0)));
  EXPECT_TRUE(V_E.w.isZero());
}

}  // namespace
}  // namespace mmh::manipulation
