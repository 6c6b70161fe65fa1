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
  Pose2 X_OB;  ///< odometry (exact here but for the casters: slip is the simulator's)
  Pose2 X_WB;  ///< the truth (set from X_OB when a run starts)
  /// After a reversal the casters swivel round and turn the true base by this over the first
  /// caster_swivel_m of travel; odometry does not see it.
  double caster_swivel_rad = 0.0, caster_swivel_m = 0.03;
  double swivel_left_m = 0.0;
  int travel_sign = 1;      ///< the approach came forwards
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
  /// A principal point off its calibration: the floor shift it gives at zoom 1 (turning with
  /// the camera, so reversed by the half turn), divided by the zoom.
  Eigen::Vector2d principal_shift_zoom1_B{0.0, 0.0};
  /// The zoom each frame is taken at (0: not reported): this, or zoom_after_move once the base is
  /// more than 5 cm along from where the run started (the mark near the view's edge).
  double zoom = 0.0, zoom_after_move = 0.0;
  double start_x = 0.0;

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
      const auto integrate = [&](Pose2& X, double turn) {
        const double mid = X.yaw + 0.5 * turn;
        X = {X.x + v * h * std::cos(mid), X.y + v * h * std::sin(mid), wrapAngle(X.yaw + turn)};
      };
      integrate(X_OB, w * h);
      double swivel = 0.0;
      if (std::abs(v) > 1e-4) {
        const int sign = v > 0.0 ? 1 : -1;
        if (sign != travel_sign) swivel_left_m = caster_swivel_m;
        travel_sign = sign;
        const double ds = std::min(std::abs(v) * h, swivel_left_m);
        swivel = caster_swivel_rad * ds / caster_swivel_m;
        swivel_left_m -= ds;
      }
      integrate(X_WB, w * h + swivel);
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
      const Pose2 X_BK = X_WB.inverse() * X_OD_true * Pose2{layout.p_BD.x(), layout.p_BD.y(), 0.0};
      const Eigen::Vector2d r = Eigen::Vector2d(X_BK.x, X_BK.y) - nadir_B;
      const double c = std::cos(twist_rad), s = std::sin(twist_rad);
      const Eigen::Vector2d shift = arm == ArmRequest::kLookDown ? tilt_shift_B : -tilt_shift_B;
      MarkSighting m;
      const double z =
          zoom_after_move > 0.0 && std::abs(X_WB.x - start_x) > 0.05 ? zoom_after_move : zoom;
      const Eigen::Vector2d principal = z > 0.0 ? Eigen::Vector2d(principal_shift_zoom1_B / z)
                                                : Eigen::Vector2d(principal_shift_zoom1_B / 4.0);
      m.p_BD = nadir_B + Eigen::Vector2d(c * r.x() - s * r.y(), s * r.x() + c * r.y()) + shift +
               (arm == ArmRequest::kLookDown ? principal : Eigen::Vector2d(-principal)) +
               arm_shift_B;
      m.zoom = zoom > 0.0 ? z : 0.0;
      m.yaw_B_rad = X_BK.yaw + twist_rad;
      in.mark = m;
    }
    return in;
  }

  /// The true pose of B in the designated docking pose's frame.
  Pose2 error() const { return X_OD_true.inverse() * X_WB; }
};

/// Runs the controller on the fake until it finishes (or 200 s).
DockingController run(FakeRobot& robot, const DockingOptions& o = {},
                      const Eigen::Vector2d& taught_offset_B = {0, 0}) {
  robot.X_WB = robot.X_OB;
  robot.start_x = robot.X_OB.x;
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

TEST(DockingController, TheTwistIsMeasuredOnAMoveWithTheCastersTrailing) {
  // Stopped 12 mm past the docking pose: the twist's straight move goes backwards, a reversal,
  // and the casters swivel round in its first 3 cm, turning the base by 0.3 deg unseen by
  // odometry. Moved through on odometry's straight line, the mark's apparent motion carries that
  // turn (the mark lies half a metre beside the base's centre) into the twist; with the base's
  // turn read off the mark's own turn in the view, most of it goes (not where on the move the
  // base turned: the chord is taken at half the turn); driven 4 cm back first, the measured
  // move runs with the casters trailing.
  const auto robot = [] {
    FakeRobot r;
    r.X_OB = {3.0 + 0.012, 0.004, deg2rad(1.5)};
    r.twist_rad = deg2rad(0.3);
    r.caster_swivel_rad = deg2rad(0.3);
    return r;
  };
  DockingOptions through;
  through.caster_settle_m = 0.0;
  through.calibration_base_turn = false;
  FakeRobot a = robot();
  EXPECT_GT(std::abs(rad2deg(run(a, through).twist()) - 0.3), 0.3);  // 0.46 deg off
  through.calibration_base_turn = true;
  FakeRobot b = robot();
  EXPECT_NEAR(rad2deg(run(b, through).twist()), 0.3, 0.15);
  FakeRobot c = robot();
  const DockingController settled = run(c);  // casters settled, the base's turn taken out
  ASSERT_EQ(settled.stage(), DockStage::kDocked) << settled.failure();
  EXPECT_NEAR(rad2deg(settled.twist()), 0.3, 0.02);
  EXPECT_LE(std::abs(rad2deg(c.error().yaw)), 0.1);
  EXPECT_LE(std::abs(c.error().x), 0.0015);
}

TEST(DockingController, ASightingAtAnotherZoomIsCorrectedByThatZoomsOwnShift) {
  // A principal point 2 px off shifts the floor by ~4 mm / zoom. The twist's move takes the mark
  // to the view's edge and the camera zooms out from 4 to 3.2: the sighting after the move has
  // another shift than the one before. Told the zoom, the controller takes the reversed pair
  // again at 3.2 and removes each sighting's own shift; not told, the shift's change (0.25 and
  // 0.37 mm across the 0.1 m move) turns the twist.
  const auto robot = [](double zoom) {
    FakeRobot r;
    r.X_OB = {3.0 - 0.012, 0.004, deg2rad(1.5)};
    r.tilt_shift_B = {0.008, -0.006};
    r.twist_rad = deg2rad(0.3);
    r.principal_shift_zoom1_B = {0.004, -0.006};
    r.zoom = zoom;
    r.zoom_after_move = zoom > 0.0 ? 3.2 : 0.0;
    return r;
  };
  FakeRobot told = robot(4.0);
  const DockingController c = run(told);
  ASSERT_EQ(c.stage(), DockStage::kDocked) << c.failure();
  EXPECT_NEAR(rad2deg(c.twist()), 0.3, 0.02);
  EXPECT_LE(std::abs(rad2deg(told.error().yaw)), 0.1);
  EXPECT_LE(std::abs(told.error().x), 0.0015);
  bool measured_again = false;
  for (const DockEvent& e : c.events())
    measured_again = measured_again || e.cause.find("zoom 3.20") != std::string::npos;
  EXPECT_TRUE(measured_again);
  // The same shift change with the zoom unreported (each frame's shift as at 3.2 after the
  // move, as at 4 before): the twist off by the shift's turn.
  FakeRobot blind = robot(0.0);
  blind.zoom_after_move = 0.0;
  const auto shifted = [](FakeRobot& r) {
    DockingController d(DockingOptions{}, r.layout, SteeringOptions{}, 0.0);
    r.X_WB = r.X_OB;
    r.start_x = r.X_OB.x;
    const double dt = 1.0 / 30.0;
    for (double t = 0.0; t < 200.0 && !d.finished(); t += dt) {
      r.principal_shift_zoom1_B = std::abs(r.X_WB.x - r.start_x) > 0.05
                                      ? Eigen::Vector2d(0.005, -0.0075)
                                      : Eigen::Vector2d(0.004, -0.006);
      r.apply(d.update(r.input(t)), dt);
    }
    return d;
  };
  EXPECT_GT(std::abs(rad2deg(shifted(blind).twist()) - 0.3), 0.1);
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
