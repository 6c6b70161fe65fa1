#include "mmh/drivers/arm.hpp"

#include <gtest/gtest.h>

#include <random>

#include "mmh/common/geometry.hpp"

namespace mmh::drivers {
namespace {

ArmModel robotArm() {
  const auto root = ConfigNode::loadFile(std::string(MMH_CONFIG_DIR) + "/robot.yaml");
  return ArmModel::load(root.child("arm"));
}

TEST(ArmModel, NavigationPoseIsThePapers) {
  // §V.A: the camera 178.5 cm above the floor, its optical axis 62 deg below the horizontal.
  const ArmModel arm = robotArm();
  EXPECT_EQ(arm.dof(), 6);
  const Eigen::Isometry3d X_BC = arm.cameraPose(arm.namedPose("navigate"));
  EXPECT_NEAR(X_BC.translation().z(), 1.785, 1e-4);
  const Eigen::Vector3d axis = X_BC.linear().col(2);
  EXPECT_NEAR(rad2deg(std::asin(-axis.z())), 62.0, 1e-3);
  EXPECT_NEAR(axis.y(), 0.0, 1e-9);  // looking straight ahead
  EXPECT_GT(axis.x(), 0.0);
  // Image x to the robot's right, image rows level (no roll).
  EXPECT_NEAR(X_BC.linear().col(0).y(), -1.0, 1e-9);
}

TEST(ArmModel, KdlForwardKinematicsMatchesHandChainedTransforms) {
  const ArmModel arm = robotArm();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  const double z_offsets[6] = {0.0, 0.10, 0.55, 0.50, 0.0, 0.10};  // config/robot.yaml
  const char axes[6] = {'z', 'y', 'y', 'z', 'y', 'z'};
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q(6);
    for (int i = 0; i < 6; ++i) q[i] = u(rng);
    Eigen::Isometry3d X = makePose({0.15, 0, 0.80}, 0, 0, 0);
    for (int i = 0; i < 6; ++i) {
      X = X * makePose({0, 0, z_offsets[i]}, 0, 0, 0);
      const Eigen::Vector3d a =
          axes[i] == 'z' ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitY();
      Eigen::Isometry3d R = Eigen::Isometry3d::Identity();
      R.linear() = Eigen::AngleAxisd(q[i], a).toRotationMatrix();
      X = X * R;
    }
    const Eigen::Isometry3d fk = arm.forward(q);
    EXPECT_TRUE(fk.matrix().isApprox(X.matrix(), 1e-12)) << fk.matrix() << "\n" << X.matrix();
  }
}

TEST(ArmModel, UnknownNamedPoseIsAnInputError) {
  EXPECT_THROW(robotArm().namedPose("dance"), InputError);
}

}  // namespace
}  // namespace mmh::drivers
