// The positioning and docking controller against fake drivers: a base that integrates the
// commands with wheel acceleration limits, an arm that takes a while to reach a requested pose,
// and a camera that reports the marks from the fake's true pose through a camera with a known
// mounting error (tilt shift, twist), as the look-down camera would.
#include "mmh/navigation/docking.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace mmh::navigation {
namespace {

struct FakeRobot {
  Pose2 X_OB;               ///< the truth (odometry is exact here: slip is the simulator's test)
  double v = 0.0, w = 0.0;  ///< achieved speeds
  ArmRequest arm = ArmRequest::kDrive;
  int arm_cycles_left = 0;
  Pose2 X_OD_true{3.0, 0.0, 0.0};  ///< the designated docking pose
  DockingLayout layout;
  Eigen::Vector2d tilt_shift_B{0.0, 0.0};  ///< the camera error's floor shift (pose A)
  double twist_rad = 0.0;                  ///< its turn about the optical axis
  /// The arm's joint and link errors' floor shift: the same in the pose and reversed.
  Eigen::Vector2d arm_shift_B{0.0, 0.0};
  Eigen::Vector2d nadir_B{0.15, -0.50};
  bool mark_visible = true;
  /// The positioning mark's estimate of the docking pose; default: the truth.
  std::function<Pose2(const FakeRobot&)> check = [](const FakeRobot& r) { return r.X_OD_true; };
  int cycles_in_drive_pose_after_look_down = 0;
  bool looked_down = false;
  /// A wheel (0.5 m apart) commanded slower than this does not turn.
  double deadband_mps = 0.0;

  void apply(DockCommand c, double dt) {
    if (deadband_mps > 0.0) {
      double vl = c.v_mps - 0.25 * c.omega_radps, vr = c.v_mps + 0.25 * c.omega_radps;
      if (std::abs(vl) < deadband_mps) vl = 0.0;
      if (std::abs(vr) < deadband_mps) vr = 0.0;
      c.v_mps = 0.5 * (vl + vr);
      c.omega_radps = (vr - vl) / 0.5;
    }
    if (c.arm != arm) {
      arm = c.arm;
      arm_cycles_left = 45;  // 1.5 s at 30 Hz
    } else if (arm_cycles_left > 0) {
      --arm_cycles_left;
    }
    if (arm != ArmRequest::kDrive) looked_down = true;
    if (looked_down && arm == ArmRequest::kDrive) ++cycles_in_drive_pose_after_look_down;
    const int n = 10;
    for (int i = 0; i < n; ++i) {
      const double h = dt / n, a = 1.0 * h, alpha = 4.0 * h;  // wheel acceleration limits
      v += std::clamp(c.v_mps - v, -a, a);
      w += std::clamp(c.omega_radps - w, -alpha, alpha);
      const double mid = X_OB.yaw + 0.5 * w * h;
      X_OB = {X_OB.x + v * h * std::cos(mid), X_OB.y + v * h * std::sin(mid),
              wrapAngle(X_OB.yaw + w * h)};
    }
  }

  DockInput input(double t) const {
    DockInput in;
    in.t_s = t;
    in.X_OB = X_OB;
    in.base_still = std::abs(v) < 1e-4 && std::abs(w) < 1e-4;
    in.arm_ready = arm_cycles_left == 0;
    in.p_B_nadir = nadir_B;
    if (arm == ArmRequest::kDrive && in.arm_ready) in.X_OD_check = check(*this);
    if (arm != ArmRequest::kDrive && in.arm_ready && mark_visible) {
      const Pose2 X_BK = X_OB.inverse() * X_OD_true * Pose2{layout.p_BD.x(), layout.p_BD.y(), 0.0};
      const Eigen::Vector2d r = Eigen::Vector2d(X_BK.x, X_BK.y) - nadir_B;
      const double c = std::cos(twist_rad), s = std::sin(twist_rad);
      const Eigen::Vector2d shift = arm == ArmRequest::kLookDown ? tilt_shift_B : -tilt_shift_B;
      MarkSighting m;
      m.p_BD = nadir_B + Eigen::Vector2d(c * r.x() - s * r.y(), s * r.x() + c * r.y()) + shift +
               arm_shift_B;
      m.yaw_B_rad = X_BK.yaw + twist_rad;
      in.mark = m;
    }
    return in;
  }

  /// The true pose of B in the designated docking pose's frame.
  Pose2 error() const { return X_OD_true.inverse() * X_OB; }
};

/// Runs the controller on the fake until it finishes (or 200 s).
DockingController run(FakeRobot& robot, const DockingOptions& o = {},
                      const Eigen::Vector2d& taught_offset_B = {0, 0}) {
  DockingController c(o, robot.layout, SteeringOptions{}, 0.0);
  c.setTaughtOffset(taught_offset_B);
  const double dt = 1.0 / 30.0;
  for (double t = 0.0; t < 200.0 && !c.finished(); t += dt)
    robot.apply(c.update(robot.input(t)), dt);
  return c;
}

TEST(DockingController, DocksWithinToleranceAndMeasuresTheCameraError) {
  FakeRobot r;
  r.X_OB = {3.0 - 0.012, 0.004, deg2rad(1.5)};
  r.tilt_shift_B = {0.008, -0.006};
  r.twist_rad = deg2rad(0.3);
  const DockingController c = run(r);
  ASSERT_EQ(c.stage(), DockStage::kDocked) << c.failure();
  EXPECT_EQ(c.retries(), 0);
  EXPECT_NEAR(c.tiltShift().x(), 0.008, 1e-6);
  EXPECT_NEAR(c.tiltShift().y(), -0.006, 1e-6);
  EXPECT_NEAR(rad2deg(c.twist()), 0.3, 0.02);  // the base's straight move is exact here
  const Pose2 e = r.error();
  EXPECT_LE(std::abs(e.x), 0.0015);
  EXPECT_LE(std::abs(e.y), 0.006);  // a differential drive cannot slide: what the stop left
  EXPECT_LE(std::abs(rad2deg(e.yaw)), 0.1);
  // Angle first, then the longitudinal position.
  bool angle = false, longitudinal_after_angle = false;
  for (const DockEvent& ev : c.events()) {
    angle = angle || ev.stage == DockStage::kAngle;
    longitudinal_after_angle =
        longitudinal_after_angle || (angle && ev.stage == DockStage::kLongitudinal);
  }
  EXPECT_TRUE(longitudinal_after_angle);
}

TEST(DockingController, TheTaughtOffsetRemovesTheArmsShiftThatTheReversalCannotSee) {
  // The arm's errors move the camera the same way in the look-down pose and reversed: the
  // reversal measures only the camera's own tilt, and the dock ends off by the arm's shift.
  FakeRobot r;
  r.X_OB = {3.0 - 0.012, 0.004, deg2rad(1.5)};
  r.tilt_shift_B = {0.008, -0.006};
  r.arm_shift_B = {0.004, -0.003};
  const DockingController blind = run(r);
  ASSERT_EQ(blind.stage(), DockStage::kDocked) << blind.failure();
  EXPECT_NEAR(blind.tiltShift().x(), 0.008, 1e-6);  // the arm's shift is not in it
  EXPECT_NEAR(r.error().x, 0.004, 0.0015);          // the dock is off by the arm's shift
  // Taught (the mark seen from a docking pose, the tilt removed): the same robot docks.
  FakeRobot t;
  t.X_OB = {3.0 - 0.012, 0.004, deg2rad(1.5)};
  t.tilt_shift_B = r.tilt_shift_B;
  t.arm_shift_B = r.arm_shift_B;
  const DockingController taught = run(t, {}, t.arm_shift_B);
  ASSERT_EQ(taught.stage(), DockStage::kDocked) << taught.failure();
  EXPECT_LE(std::abs(t.error().x), 0.0015);
  EXPECT_LE(std::abs(t.error().y), 0.006);
}

TEST(DockingController, ABaseWithADeadbandBelowItsSlowestMovesDocksWithinTolerance) {
  // The alignment moves never command less than min_speed_mps (4 mm/s) or min_turn_rate (1 deg/s,
  // wheels at 4.4 mm/s): a 3 mm/s deadband never stops them short.
  FakeRobot r;
  r.X_OB = {3.0 - 0.012, 0.004, deg2rad(1.5)};
  r.deadband_mps = 0.003;
  const DockingController c = run(r);
  ASSERT_EQ(c.stage(), DockStage::kDocked) << c.failure();
  const Pose2 e = r.error();
  EXPECT_LE(std::abs(e.x), 0.0015);
  EXPECT_LE(std::abs(rad2deg(e.yaw)), 0.1);
}

TEST(DockingController, AMoveTheBaseDoesNotMakeEndsAfterTheStallTimeNeverHangs) {
  // A deadband above the slowest moves (the robot was not told of it): the last part of each move
  // stalls; the move ends after stall_s and the next look measures what it did.
  FakeRobot r;
  r.X_OB = {3.0 - 0.012, 0.004, deg2rad(1.5)};
  r.deadband_mps = 0.008;
  DockingOptions o;
  const DockingController c = run(r, o);
  ASSERT_TRUE(c.finished());
  if (c.stage() == DockStage::kDocked) {
    EXPECT_LE(std::abs(r.error().x), 0.005);
    EXPECT_LE(std::abs(rad2deg(r.error().yaw)), 0.5);
  } else {
    EXPECT_NE(c.failure().find("not aligned"), std::string::npos) << c.failure();
  }
}

TEST(DockingController, FirstLateralCheckFailsTheRetryBacksUpAndDocks) {
  FakeRobot r;
  r.X_OB = {3.0, 0.035, deg2rad(-3.0)};  // 3.5 cm left of the station's axis at the stop
  const DockingController c = run(r);
  ASSERT_EQ(c.stage(), DockStage::kDocked) << c.failure();
  EXPECT_EQ(c.retries(), 1);
  ASSERT_GE(c.events().size(), 4u);
  EXPECT_EQ(c.events()[1].stage, DockStage::kBackUp);
  EXPECT_EQ(c.events()[2].stage, DockStage::kReapproach);
  EXPECT_EQ(c.events()[3].stage, DockStage::kCheck);
  EXPECT_LE(std::abs(r.error().y), 0.003);  // the re-approach along the axis removed it
  EXPECT_LE(std::abs(r.error().x), 0.0015);
}

TEST(DockingController, ALateralErrorSeenOnlyLookingDownIsRetriedWithTheCameraDown) {
  // Within the positioning mark's tolerance (2 cm), beyond the docking mark's (6 mm).
  FakeRobot r;
  r.X_OB = {3.0, -0.015, 0.0};
  const DockingController c = run(r);
  ASSERT_EQ(c.stage(), DockStage::kDocked) << c.failure();
  EXPECT_EQ(c.retries(), 1);
  EXPECT_EQ(r.cycles_in_drive_pose_after_look_down, 0);  // backed up looking down
  EXPECT_LE(std::abs(r.error().y), 0.003);
}

TEST(DockingController, RetriesUsedUpIsDockFailed) {
  // A positioning mark that always shows the robot 5 cm off (whatever it does).
  FakeRobot r;
  r.X_OB = {3.0, 0.0, 0.0};
  r.check = [](const FakeRobot& f) { return f.X_OB * Pose2{0.0, -0.05, 0.0}; };
  DockingOptions o;
  o.max_retries = 2;
  const DockingController c = run(r, o);
  EXPECT_EQ(c.stage(), DockStage::kFailed);
  EXPECT_EQ(c.retries(), 2);
  EXPECT_NE(c.failure().find("lateral error"), std::string::npos) << c.failure();
}

TEST(DockingController, NoDockingMarkInViewIsDockFailedAfterTheTimeout) {
  FakeRobot r;
  r.X_OB = {3.0, 0.0, 0.0};
  r.mark_visible = false;
  const DockingController c = run(r);
  EXPECT_EQ(c.stage(), DockStage::kFailed);
  EXPECT_NE(c.failure().find("docking mark was not seen"), std::string::npos) << c.failure();
}

}  // namespace
}  // namespace mmh::navigation
