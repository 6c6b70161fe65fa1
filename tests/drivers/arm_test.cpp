#include "mmh/drivers/arm.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "mmh/common/error.hpp"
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

/// The arm as config/robot.yaml stated it before config/robot.urdf (the same numbers, in degrees).
constexpr const char* kYamlArm = R"(arm:
  mount: {xyz: [0.15, 0.0, 0.80], rpy_deg: [0, 0, 0]}
  joints:
    - {name: waist,    axis: z, origin: {xyz: [0, 0, 0.00], rpy_deg: [0, 0, 0]}, limits_deg: [-170, 170], max_speed_deg_s: 60}
    - {name: shoulder, axis: y, origin: {xyz: [0, 0, 0.10], rpy_deg: [0, 0, 0]}, limits_deg: [-110, 110], max_speed_deg_s: 60}
    - {name: elbow,    axis: y, origin: {xyz: [0, 0, 0.55], rpy_deg: [0, 0, 0]}, limits_deg: [-150, 150], max_speed_deg_s: 60}
    - {name: forearm,  axis: z, origin: {xyz: [0, 0, 0.50], rpy_deg: [0, 0, 0]}, limits_deg: [-180, 180], max_speed_deg_s: 90}
    - {name: wrist,    axis: y, origin: {xyz: [0, 0, 0.00], rpy_deg: [0, 0, 0]}, limits_deg: [-150, 150], max_speed_deg_s: 90}
    - {name: flange,   axis: z, origin: {xyz: [0, 0, 0.10], rpy_deg: [0, 0, 0]}, limits_deg: [-350, 350], max_speed_deg_s: 120}
  flange: {xyz: [0, 0, 0], rpy_deg: [0, 0, 0]}
  camera_mount: {xyz: [0, 0, 0.05], rpy_deg: [0, 0, -90]}
  named_poses:
    navigate: [0, 0, 20.790543, 0, 131.209457, 0]
gripper_tcp: {xyz: [0, 0, 0.20], rpy_deg: [0, 0, 0]}
)";

TEST(ArmModel, TheUrdfChainIsTheYamlChainOfBeforeToABillionth) {
  const ConfigNode yaml = ConfigNode::loadString(kYamlArm, "yaml_arm");
  const ArmModel before = ArmModel::load(yaml.child("arm"));
  const RobotDescription now = loadRobotFile(std::string(MMH_CONFIG_DIR) + "/robot.yaml");
  ASSERT_EQ(now.arm.dof(), 6);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd q(6);
    for (int i = 0; i < 6; ++i) q[i] = u(rng);
    EXPECT_TRUE(now.arm.forward(q).isApprox(before.forward(q), 1e-9));
    EXPECT_LT((now.arm.cameraPose(q).matrix() - before.cameraPose(q).matrix()).norm(), 1e-9);
  }
  EXPECT_LT((now.arm.lower() - before.lower()).norm(), 1e-12);
  EXPECT_LT((now.arm.upper() - before.upper()).norm(), 1e-12);
  EXPECT_LT((now.arm.maxSpeed() - before.maxSpeed()).norm(), 1e-12);
  EXPECT_EQ(now.arm.axes(), before.axes());
  EXPECT_LT((now.gripper.X_EG.matrix() - yaml.pose("gripper_tcp").matrix()).norm(), 1e-12);
}

/// A robot file beside a URDF, both in the test's temporary folder.
std::string writeUrdfRobot(const std::string& name, const std::string& urdf_joints,
                           const std::string& tip = "flange") {
  const std::string dir = ::testing::TempDir();
  std::ofstream(dir + name + ".urdf")
      << "<robot name=\"r\"><link name=\"base_link\"/><link name=\"l1\"/><link name=\"flange\"/>"
         "<link name=\"cam\"/>"
      << urdf_joints
      << "<joint name=\"f\" type=\"fixed\"><parent link=\"l1\"/><child link=\"flange\"/></joint>"
         "<joint name=\"c\" type=\"fixed\"><parent link=\"flange\"/><child link=\"cam\"/>"
         "<origin xyz=\"0 0 0.05\"/></joint></robot>\n";
  const std::string yaml = dir + name + ".yaml";
  std::ofstream(yaml) << "arm:\n  urdf: " << name
                      << ".urdf\n  base_link: base_link\n  tip_link: " << tip
                      << "\n  camera_link: cam\n  named_poses: {navigate: [0]}\n";
  return yaml;
}

std::string loadError(const std::string& yaml) {
  try {
    ArmModel::load(ConfigNode::loadFile(yaml).child("arm"));
  } catch (const InputError& e) {
    return e.what();
  }
  return "loaded";
}

TEST(ArmModel, AUsersOwnUrdfLoadsByItsLinksAndABadOneNamesTheKey) {
  const std::string ok = writeUrdfRobot(
      "mmh_urdf_ok",
      "<joint name=\"j1\" type=\"revolute\"><parent link=\"base_link\"/><child link=\"l1\"/>"
      "<origin xyz=\"0 0 0.3\"/><axis xyz=\"0 0 1\"/>"
      "<limit lower=\"-1\" upper=\"1\" velocity=\"2\" effort=\"1\"/></joint>");
  const ArmModel arm = ArmModel::load(ConfigNode::loadFile(ok).child("arm"));
  ASSERT_EQ(arm.dof(), 1);
  Eigen::VectorXd q(1);
  q[0] = 0.5;
  // By hand: up 0.3, turned 0.5 rad about z; the camera 5 cm further up.
  EXPECT_TRUE(arm.forward(q).isApprox(makePose({0, 0, 0.3}, 0, 0, 0.5), 1e-12));
  EXPECT_NEAR(arm.cameraPose(q).translation().z(), 0.35, 1e-12);
  EXPECT_NEAR(arm.upper()[0], 1.0, 1e-12);
  const std::string flipped = writeUrdfRobot(
      "mmh_urdf_flipped",
      "<joint name=\"j1\" type=\"revolute\"><parent link=\"base_link\"/><child link=\"l1\"/>"
      "<axis xyz=\"0 0 -1\"/><limit lower=\"-1\" upper=\"1\" velocity=\"2\" effort=\"1\"/>"
      "</joint>");
  std::string e = loadError(flipped);
  EXPECT_NE(e.find("arm.tip_link"), std::string::npos) << e;
  EXPECT_NE(e.find("joint 'j1': the axis must be +x, +y or +z"), std::string::npos) << e;
  e = loadError(writeUrdfRobot("mmh_urdf_tip",
                               "<joint name=\"j1\" type=\"fixed\"><parent "
                               "link=\"base_link\"/><child link=\"l1\"/></joint>",
                               "hand"));
  EXPECT_NE(e.find("arm.tip_link: no link 'hand' in the URDF"), std::string::npos) << e;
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
