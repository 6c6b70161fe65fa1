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

/// X_BE by chaining each joint's transforms by hand (config/robot.yaml), independent of KDL.
Eigen::Isometry3d handChained(const Eigen::VectorXd& q) {
  const double z_offsets[6] = {0.0, 0.10, 0.55, 0.50, 0.0, 0.10};
  const char axes[6] = {'z', 'y', 'y', 'z', 'y', 'z'};
  Eigen::Isometry3d X = makePose({0.15, 0, 0.80}, 0, 0, 0);
  for (int i = 0; i < 6; ++i) {
    X = X * makePose({0, 0, z_offsets[i]}, 0, 0, 0);
    Eigen::Isometry3d R = Eigen::Isometry3d::Identity();
    R.linear() = Eigen::AngleAxisd(
                     q[i], axes[i] == 'z' ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitY())
                     .toRotationMatrix();
    X = X * R;
  }
  return X;
}

TEST(ArmModel, KdlInverseKinematicsReachesCameraPosesWithinTheLimits) {
  // Camera poses from hand-chained joint angles, solved back by KDL from another seed: the
  // solution's hand-chained pose is the target (the solution may be another branch).
  const ArmModel arm = robotArm();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd q(6);
    for (int i = 0; i < 6; ++i) q[i] = u(rng);
    const Eigen::Isometry3d X_BC = handChained(q) * arm.X_EC();
    Eigen::VectorXd seed = q;
    for (int i = 0; i < 6; ++i) seed[i] += 0.3 * u(rng);
    const auto sol = arm.cameraInverse(X_BC, seed);
    ASSERT_TRUE(sol) << "trial " << trial;
    for (int i = 0; i < 6; ++i) {
      EXPECT_GE((*sol)[i], arm.lower()[i] - 1e-9);
      EXPECT_LE((*sol)[i], arm.upper()[i] + 1e-9);
    }
    const Eigen::Isometry3d X = handChained(*sol) * arm.X_EC();
    EXPECT_LT((X.translation() - X_BC.translation()).norm(), 1e-4);
    EXPECT_LT(Eigen::AngleAxisd(X.linear().transpose() * X_BC.linear()).angle(), deg2rad(0.01));
  }
}

TEST(ArmModel, ARelativeEndEffectorMoveThroughKdlLandsWhereForwardKinematicsSays) {
  // From the driving pose: 2 cm along, 1 cm across, 3 cm along z_E and 4 deg about an oblique
  // axis, all in E; the solution's hand-chained pose is the old one times the move.
  const ArmModel arm = robotArm();
  const Eigen::VectorXd q = arm.namedPose("navigate");
  Eigen::Isometry3d dX = makePose({0.02, -0.01, 0.03}, 0, 0, 0);
  dX.rotate(Eigen::AngleAxisd(deg2rad(4.0), Eigen::Vector3d(0.3, -0.5, 0.8).normalized()));
  const auto moved = arm.relativeMove(q, dX);
  ASSERT_TRUE(moved);
  const Eigen::Isometry3d want = handChained(q) * dX, got = handChained(*moved);
  EXPECT_LT((got.translation() - want.translation()).norm(), 1e-4);
  EXPECT_LT(Eigen::AngleAxisd(got.linear().transpose() * want.linear()).angle(), deg2rad(0.01));
  EXPECT_LT((*moved - q).cwiseAbs().maxCoeff(), 0.5);  // the same branch, near the old joints
}

TEST(ArmModel, AnUnreachableCameraPoseHasNoSolution) {
  const ArmModel arm = robotArm();
  const Eigen::Isometry3d far = makePose({3.0, 0.0, 1.0}, 0, 0, 0);
  EXPECT_FALSE(arm.cameraInverse(far, arm.namedPose("navigate")));
}

TEST(ArmModel, UnknownNamedPoseIsAnInputError) {
  EXPECT_THROW(robotArm().namedPose("dance"), InputError);
}

}  // namespace
}  // namespace mmh::drivers
