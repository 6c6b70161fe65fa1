// The camera's gaze along the path: the arm's geometry against hand values from config/robot.yaml
// and the forward kinematics, the target against hand geometry.
#include "mmh/mission/gaze.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "mmh/common/error.hpp"

namespace mmh::mission {
namespace {

drivers::ArmModel robotArm() {
  const auto root = ConfigNode::loadFile(std::string(MMH_CONFIG_DIR) + "/robot.yaml");
  return drivers::ArmModel::load(root.child("arm"));
}

struct Rig {
  drivers::ArmModel arm = robotArm();
  Eigen::VectorXd q = arm.namedPose("navigate");
  drivers::BaseConfig base;  // 0.8 x 0.6 m, centred on B
  navigation::GazeOptions o;
};

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

TEST(Gaze, TheDrivingPoseLooksStraightAheadAtTheFloorByHand) {
  // §V.A and config/robot.yaml: the camera 1.785 m up at x_B = 0.3979 m, 62 deg below the
  // horizontal: its axis meets the floor 1.785 / tan(62 deg) further on.
  Rig r;
  const auto v = viewCentre(r.arm, r.q);
  ASSERT_TRUE(v.has_value());
  EXPECT_NEAR(v->x(), 0.397897 + 1.785 / std::tan(deg2rad(62.0)), 1e-4);
  EXPECT_NEAR(v->y(), 0.0, 1e-9);
  // The first joint's axis is the arm's mount, x_B = 0.15 m (robot.yaml arm.mount).
  const WaistGaze g(r.arm, r.q, r.base, r.o);
  EXPECT_NEAR(g.pivot().x(), 0.15, 1e-6);
  EXPECT_NEAR(g.pivot().y(), 0.0, 1e-6);
  EXPECT_NEAR(g.lookRadius(), v->x() - 0.15, 1e-6);
  // Straight ahead: the driving pose.
  EXPECT_NEAR(g.yawFor({2.0, 0.0}), r.q[0], 1e-12);
}

TEST(Gaze, TheJointAngleForAFloorPointPutsTheViewCentreOnItThroughTheKinematics) {
  Rig r;
  const WaistGaze g(r.arm, r.q, r.base, r.o);
  for (const double bearing_deg : {-35.0, -10.0, 5.0, 30.0}) {
    // A point at the look radius on a bearing from the pivot: the view centre lands on it.
    const double b = deg2rad(bearing_deg);
    const Eigen::Vector2d p =
        g.pivot() + g.lookRadius() * Eigen::Vector2d(std::cos(b), std::sin(b));
    Eigen::VectorXd q = r.q;
    q[0] = g.yawFor(p);
    EXPECT_NEAR(q[0], b, 1e-9);  // the joint turns by the bearing
    const auto v = viewCentre(r.arm, q);
    ASSERT_TRUE(v.has_value());
    EXPECT_LE((*v - p).norm(), 1e-3) << bearing_deg;
    // A point farther out on the same bearing: the view centre lies on the line to it.
    const Eigen::Vector2d far = g.pivot() + 2.0 * (p - g.pivot());
    q[0] = g.yawFor(far);
    EXPECT_NEAR(cross(*viewCentre(r.arm, q) - g.pivot(), far - g.pivot()), 0.0, 1e-6);
  }
  // Beyond max_yaw (40 deg): clamped.
  const Eigen::Vector2d side = g.pivot() + Eigen::Vector2d(0.0, 1.0);
  EXPECT_NEAR(g.yawFor(side), r.o.max_yaw_rad, 1e-12);
  EXPECT_NEAR(g.yawFor(g.pivot() + Eigen::Vector2d(0.0, -1.0)), -r.o.max_yaw_rad, 1e-12);
}

TEST(Gaze, TheCommandTurnsNoFasterThanTheRateLimit) {
  Rig r;
  WaistGaze g(r.arm, r.q, r.base, r.o);
  const double rate = r.o.max_rate_radps;
  Eigen::VectorXd q = g.step(deg2rad(30.0), 0.1);
  EXPECT_NEAR(q[0], 0.1 * rate, 1e-12);
  for (int i = 1; i < 100; ++i) q = g.step(deg2rad(30.0), 0.1);
  EXPECT_NEAR(q[0], deg2rad(30.0), 1e-12);  // reached, and held
  // Every other joint stays in the driving pose.
  for (int j = 1; j < r.q.size(); ++j) EXPECT_EQ(q[j], r.q[j]);
  q = g.step(r.q[0], 0.05);
  EXPECT_NEAR(q[0], deg2rad(30.0) - 0.05 * rate, 1e-12);
}

TEST(Gaze, ACameraThatWouldLeaveTheBaseOrAnArmThatCannotSwingIsRefused) {
  Rig r;
  drivers::BaseConfig narrow = r.base;
  narrow.width_m = 0.2;  // at 40 deg the camera is 0.16 m to the side
  EXPECT_THROW(WaistGaze(r.arm, r.q, narrow, r.o), InputError);
  r.o.max_yaw_rad = deg2rad(10.0);  // 0.04 m to the side: fits
  EXPECT_NO_THROW(WaistGaze(r.arm, r.q, narrow, r.o));
  // Faster than the joint can turn (60 deg/s in robot.yaml).
  navigation::GazeOptions fast = r.o;
  fast.max_rate_radps = deg2rad(90.0);
  fast.trust_rate_radps = deg2rad(120.0);
  EXPECT_THROW(WaistGaze(r.arm, r.q, r.base, fast), InputError);
  // The home pose looks straight up: no floor to look at.
  EXPECT_THROW(WaistGaze(r.arm, r.arm.namedPose("home"), r.base, r.o), InputError);
}

TEST(Gaze, TheTargetIsThePathAtTheLookRadiusAlsoPastTheLastMarkOnAnArc) {
  Rig r;
  const WaistGaze g(r.arm, r.q, r.base, r.o);
  const double R = 1.0;
  // The robot at the start of a left arc of radius 1 about (0, 1), marks every 0.3 m up to 0.6.
  std::vector<navigation::PathKnot> knots;
  for (int i = 0; i <= 2; ++i) {
    const double a = 0.3 * i / R;
    knots.push_back({{R * std::sin(a), R - R * std::cos(a)}, a});
  }
  const navigation::PathCurve c(knots, 1.0, 1.0);
  // The curve's end curvature is the arc's; past the last mark the target follows the arc on.
  EXPECT_NEAR(c.endCurvature(), 1.0 / R, 1e-3);
  const Pose2 X_OB{0.0, 0.0, 0.0};
  const auto t = gazeTarget(c, c.firstKnotS(), X_OB, g.pivot(), g.lookRadius(), 2.0);
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR((*t - Eigen::Vector2d(0.0, R)).norm(), R, 2e-3);  // on the circle
  EXPECT_NEAR((*t - g.pivot()).norm(), g.lookRadius(), 0.02);   // at the look radius (2 cm walk)
  EXPECT_GT(t->x(), knots.back().p.x());                        // past the last mark
  // A straight path: straight ahead, the driving pose.
  const navigation::PathCurve line({{{1.0, 0.0}, 0.0}, {{1.6, 0.0}, 0.0}}, 1.0, 1.0);
  const auto s = gazeTarget(line, line.firstKnotS() - 1.0, X_OB, g.pivot(), g.lookRadius(), 0.6);
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->y(), 0.0, 1e-9);
  EXPECT_NEAR(g.yawFor(*s), r.q[0], 1e-9);
  // Seen from a robot turned 90 deg to the left, the same path lies to its right.
  const auto turned = gazeTarget(line, line.firstKnotS() - 1.0, {0.0, 0.0, kPi / 2}, g.pivot(),
                                 g.lookRadius(), 0.6);
  ASSERT_TRUE(turned.has_value());
  EXPECT_LT(turned->y(), -0.5);
}

}  // namespace
}  // namespace mmh::mission
