#include "mmh/common/geometry.hpp"

#include <gtest/gtest.h>

#include <random>

namespace mmh {
namespace {

TEST(Geometry, WrapAngle) {
  EXPECT_NEAR(wrapAngle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrapAngle(-kPi), kPi, 1e-12);
  EXPECT_NEAR(wrapAngle(deg2rad(370)), deg2rad(10), 1e-12);
}

TEST(Geometry, Pose2RoundTripIsIdentity) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int i = 0; i < 100; ++i) {
    const Pose2 a{u(rng), u(rng), u(rng)}, b{u(rng), u(rng), u(rng)};
    const Pose2 id = a * a.inverse();
    EXPECT_NEAR(id.x, 0, 1e-12);
    EXPECT_NEAR(id.y, 0, 1e-12);
    EXPECT_NEAR(id.yaw, 0, 1e-12);
    // Agrees with the 3D transform product.
    const Pose2 ab = a * b;
    const Pose2 ab3 = Pose2::from3d(a.to3d() * b.to3d());
    EXPECT_NEAR(ab.x, ab3.x, 1e-12);
    EXPECT_NEAR(ab.y, ab3.y, 1e-12);
    EXPECT_NEAR(wrapAngle(ab.yaw - ab3.yaw), 0, 1e-12);
  }
}

TEST(Geometry, OpticalFrameOfALevelCamera) {
  // A level camera looking along x_B: optical z = x_B, x = -y_B, y = -z_B.
  const Eigen::Matrix3d R = opticalInBody().linear();
  EXPECT_TRUE(R.col(2).isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(R.col(0).isApprox(-Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(R.col(1).isApprox(-Eigen::Vector3d::UnitZ()));
  // Pitch +62 deg looks down: the optical axis has z = -sin(62 deg).
  const Eigen::Isometry3d X = makePose({0, 0, 1}, 0, deg2rad(62), 0) * opticalInBody();
  EXPECT_NEAR(X.linear().col(2).z(), -std::sin(deg2rad(62)), 1e-12);
  const Eigen::Vector3d rpy = rollPitchYaw(makePose({0, 0, 0}, 0.1, -0.2, 0.3).linear());
  EXPECT_NEAR(rpy.x(), 0.1, 1e-12);
  EXPECT_NEAR(rpy.y(), -0.2, 1e-12);
  EXPECT_NEAR(rpy.z(), 0.3, 1e-12);
}

}  // namespace
}  // namespace mmh
