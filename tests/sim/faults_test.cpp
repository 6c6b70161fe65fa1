// The simulator's injected faults against hand-computed truth: a stuck wheel turns the base about
// it by the other wheel's travel over the separation; a slip burst makes the true path leave the
// odometry only while it lasts; a stalled joint halts the arm's move for the stall and the move
// then completes; a walker walks its line at its speed once the robot trips its trigger, and a
// contact counts against the robot only when the robot closed the gap.
#include <gtest/gtest.h>

#include <cmath>

#include "mmh/sim/simulator.hpp"

namespace mmh::sim {
namespace {

struct Robot {
  drivers::BaseConfig base;
  drivers::ArmModel arm;
  CameraConfig camera;
  Robot() {
    const auto r = drivers::loadRobotFile(std::string(MMH_CONFIG_DIR) + "/robot.yaml");
    base = r.base;
    arm = r.arm;
    camera = loadCameraFile(std::string(MMH_CONFIG_DIR) + "/camera.yaml");
  }
  std::unique_ptr<Simulator> make(World w, SimOptions o, const Pose2& X_WB0 = {}) const {
    o.body.arm = false;  // the base's box alone: the contacts below are the base's
    return std::make_unique<Simulator>(std::move(w), base, arm, camera, o, X_WB0,
                                       arm.namedPose("navigate"));
  }
};

SimOptions noSlip() {
  SimOptions o;
  o.wheel_slip_sigma = 0.0;
  return o;
}

TEST(SimulatorFaults, AStuckWheelTurnsTheBaseAboutItByTheOtherWheelsTravel) {
  const Robot r;
  SimOptions o = noSlip();
  o.stuck_wheels.push_back({2.0, 0.5, true});  // the left wheel, from 2 s for 0.5 s
  auto sim = r.make(World{}, o);
  sim->base().command(0.3, 0.0);
  sim->step(2.0);  // at 0.3 m/s long before (1 m/s^2)
  const double yaw0 = sim->X_WB().yaw;
  sim->step(0.5);
  // The right wheel at 0.3 m/s for 0.5 s, the left standing: 0.15 m / 0.50 m = 0.3 rad left
  // (within one 5 ms physics step: 3 mrad).
  EXPECT_NEAR(wrapAngle(sim->X_WB().yaw - yaw0), 0.3, 0.0031);
  // Its encoder stood too: the odometry turned with it.
  EXPECT_NEAR(wrapAngle(sim->base().odometry().X_OB.yaw - sim->X_WB().yaw), 0.0, 1e-9);
  // Free again, the wheel takes up speed at the acceleration limit: straight on after 0.3 s.
  sim->step(0.5);
  const double yaw1 = sim->X_WB().yaw;
  sim->step(0.5);
  EXPECT_NEAR(wrapAngle(sim->X_WB().yaw - yaw1), 0.0, 1e-9);
}

TEST(SimulatorFaults, ASlipBurstMovesTheBaseOffItsOdometryOnlyWhileItLasts) {
  const Robot r;
  SimOptions o = noSlip();
  o.slip_bursts.push_back({1.0, 1.0, 0.3});
  auto sim = r.make(World{}, o);
  sim->base().command(0.3, 0.0);
  const auto gap = [&] {
    const Pose2 est = sim->X_WO() * sim->base().odometry().X_OB, tru = sim->X_WB();
    return std::hypot(est.x - tru.x, est.y - tru.y) + std::abs(wrapAngle(est.yaw - tru.yaw));
  };
  const auto yawGap = [&] {
    return wrapAngle((sim->X_WO() * sim->base().odometry().X_OB).yaw - sim->X_WB().yaw);
  };
  sim->step(0.99);
  EXPECT_LT(gap(), 1e-9);  // without slip the floor turns the wheels as the encoders count
  sim->step(1.02);         // the burst, and a physics step past it
  EXPECT_GT(gap(), 1e-4);
  // After it the heading error stays what the burst left: truth and odometry turn alike.
  const double yaw_gap = yawGap();
  sim->step(1.0);
  EXPECT_NEAR(yawGap(), yaw_gap, 1e-9);
}

TEST(SimulatorFaults, AStalledJointHaltsTheArmsMoveForTheStallAndTheMoveThenCompletes) {
  const Robot r;
  SimOptions o = noSlip();
  o.joint_stalls.push_back({0.2, 1.0, 0});  // the waist, from 0.2 s for 1 s
  auto sim = r.make(World{}, o);
  Eigen::VectorXd q = r.arm.namedPose("navigate");
  const Eigen::VectorXd q0 = q;
  q[0] += 0.3;  // a turn that takes longer than 0.2 s at the waist's top speed
  sim->arm().commandJoints(q);
  sim->step(0.21);  // a physics step into the stall
  const Eigen::VectorXd q_at_stall = sim->arm().state().q;
  EXPECT_GT(q_at_stall[0], q0[0]);
  EXPECT_LT(q_at_stall[0], q[0]);
  sim->step(0.88);
  EXPECT_NEAR((sim->arm().state().q - q_at_stall).norm(), 0.0, 1e-12);
  EXPECT_TRUE(sim->arm().moving());
  sim->step(2.0);
  EXPECT_FALSE(sim->arm().moving());
  EXPECT_NEAR((sim->arm().state().q - q).norm(), 0.0, 1e-9);
}

World withWalker(const Eigen::Vector2d& from, const Eigen::Vector2d& to, double speed,
                 std::optional<Eigen::Vector2d> trigger, double trigger_radius) {
  World w;
  Walker k;
  k.name = "person";
  k.from_W = from;
  k.to_W = to;
  k.speed_mps = speed;
  k.trigger_W = trigger;
  k.trigger_radius_m = trigger_radius;
  w.walkers.push_back(k);
  return w;
}

TEST(SimulatorFaults, AWalkerSetsOffWhenTheRobotTripsItsTriggerAndWalksItsLineAtItsSpeed) {
  const Robot r;
  // The trigger 1 m ahead of the robot, radius 0.5 m: tripped after 0.5 m of driving.
  auto sim =
      r.make(withWalker({3.0, -2.0}, {3.0, 2.0}, 1.0, Eigen::Vector2d(1.0, 0.0), 0.5), noSlip());
  sim->base().command(0.5, 0.0);
  sim->step(0.5);
  EXPECT_NEAR(sim->walkerPositions()[0].y(), -2.0, 1e-12);  // not yet
  double t_trip = -1.0;
  for (int i = 0; i < 400 && t_trip < 0; ++i) {
    sim->step(0.005);
    if (sim->walkerPositions()[0].y() > -2.0) t_trip = sim->time() - 0.005;
  }
  ASSERT_GT(t_trip, 0.0);
  // The base passed x = 0.5 then (0.5 m/s after the 0.5 s ramp: 0.125 m in the ramp).
  EXPECT_GT(sim->X_WB().x, 0.5 - 1e-6);
  sim->step(1.0);
  EXPECT_NEAR(sim->walkerPositions()[0].y(), -2.0 + (sim->time() - t_trip), 0.006);
  EXPECT_NEAR(sim->walkerPositions()[0].x(), 3.0, 1e-12);
  sim->step(10.0);
  EXPECT_NEAR(sim->walkerPositions()[0].y(), 2.0, 1e-12);  // stands at its end
}

TEST(SimulatorFaults, APersonWalkingIntoAStandingRobotIsNotTheRobotsCollision) {
  const Robot r;
  // The person crosses 0.6 m ahead of B: through the base's front edge (0.40 m) and past it.
  auto sim = r.make(withWalker({0.6, -2.0}, {0.6, 2.0}, 1.0, std::nullopt, 0.0), noSlip());
  sim->step(4.5);
  EXPECT_EQ(sim->collisionCount(), 0);
  EXPECT_EQ(sim->walkedIntoCount(), 1);
  ASSERT_EQ(sim->contacts().size(), 1u);
  EXPECT_FALSE(sim->contacts()[0].by_robot);
  EXPECT_EQ(sim->contacts()[0].solid, "person");
  EXPECT_EQ(sim->walkedIntoMovingCount(), 0);  // the robot stood
}

TEST(SimulatorFaults, APersonWalkingFasterIntoARobotCreepingTowardsThemIsCountedApartAsSuch) {
  const Robot r;
  // The person walks head-on at 1 m/s from 3 m ahead; the robot creeps towards them at 0.1 m/s.
  // They meet near x = 0.6 m after ~2.3 s: the robot closing at 0.1 m/s, the person at 1 m/s.
  auto sim = r.make(withWalker({3.0, 0.0}, {-2.0, 0.0}, 1.0, std::nullopt, 0.0), noSlip());
  sim->base().command(0.1, 0.0);
  sim->step(3.0);
  EXPECT_EQ(sim->collisionCount(), 0);
  EXPECT_EQ(sim->walkedIntoCount(), 1);
  EXPECT_EQ(sim->walkedIntoMovingCount(), 1);
  ASSERT_EQ(sim->contacts().size(), 1u);
  EXPECT_NEAR(sim->contacts()[0].robot_closing_mps, 0.1, 0.01);
  EXPECT_NEAR(sim->contacts()[0].walker_closing_mps, 1.0, 0.01);
}

TEST(SimulatorFaults, ARobotDrivingIntoAStandingPersonIsItsCollision) {
  const Robot r;
  // The person stands (a walk of no length) 1.5 m ahead; the robot drives into them.
  auto sim = r.make(withWalker({1.5, 0.0}, {1.5, 0.0}, 1.0, std::nullopt, 0.0), noSlip());
  sim->base().command(0.3, 0.0);
  sim->step(6.0);
  EXPECT_EQ(sim->collisionCount(), 1);
  EXPECT_EQ(sim->walkedIntoCount(), 0);
  ASSERT_EQ(sim->contacts().size(), 1u);
  EXPECT_TRUE(sim->contacts()[0].by_robot);
  EXPECT_NEAR(sim->contacts()[0].robot_closing_mps, 0.3, 0.01);
}

TEST(SimulatorFaults, ACameraKnockTurnsTheTrueMountFromItsTimeOn) {
  const Robot r;
  SimOptions o = noSlip();
  CameraKnock knock;
  knock.at_s = 1.0;
  knock.error = makePose(Eigen::Vector3d(0.001, 0.0, 0.0), deg2rad(0.5), 0.0, 0.0);
  o.camera_knock = knock;
  auto sim = r.make(World{}, o);
  sim->step(0.5);
  const Eigen::Isometry3d before = sim->X_WC();
  sim->step(1.0);  // nothing moves: only the mount changed, by the knock (in C)
  const Eigen::Isometry3d d = before.inverse() * sim->X_WC();
  EXPECT_NEAR((d.translation() - Eigen::Vector3d(0.001, 0, 0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(Eigen::AngleAxisd(d.linear()).angle(), deg2rad(0.5), 1e-9);
  EXPECT_NEAR(d.linear()(2, 1), std::sin(deg2rad(0.5)), 1e-9);  // about x_C
}

TEST(SimulatorFaults, TheDecksCheckPlateRidesOnTheBaseAndIsDrawnWhereItIs) {
  const Robot r;
  SimOptions o = noSlip();
  DeckPlate plate;
  plate.p_B = {-0.22, 0.09, 0.80};
  plate.size_m = {0.04, 0.04, 0.002};
  o.deck_plate = plate;
  auto sim = r.make(World{}, o, Pose2{1.0, 2.0, 0.5});
  sim->base().command(0.3, 0.2);
  sim->step(2.0);
  ASSERT_EQ(sim->world().on_base.size(), 1u);
  const Workpiece& w = sim->world().on_base.front();
  // Where B carries it: X_WB * p_B, by hand.
  const Pose2 X_WB = sim->X_WB();
  const Eigen::Vector2d p_W = X_WB.apply({-0.22, 0.09});
  EXPECT_NEAR((w.X_WP.translation() - Eigen::Vector3d(p_W.x(), p_W.y(), 0.80)).norm(), 0.0, 1e-9);
  // Drawn: a camera 0.3 m above the plate, looking down, sees the plate at the image centre and
  // the floor (0.8 m lower) 3 cm beyond its edge.
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.translation() = Eigen::Vector3d(p_W.x(), p_W.y(), 0.80 + 0.002 + 0.30);
  X_WC.linear() = Eigen::AngleAxisd(X_WB.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                  Eigen::Vector3d(1, -1, -1).asDiagonal();  // image x along x_B
  CameraIntrinsics k;
  k.fx = k.fy = 600.0;
  k.cx = 320.0;
  k.cy = 240.0;
  Renderer renderer(sim->world());
  cv::Mat bgr, surfaces;
  renderer.render(X_WC, k, 0.0, 1, 0, bgr);
  renderer.surfaces(surfaces);
  EXPECT_EQ(surfaces.at<uint8_t>(240, 320), Renderer::kSolid);
  // 2 cm + 3 cm from the centre along x_B at 0.302 m: 600 * 0.05 / 0.302 = 99 px.
  EXPECT_EQ(surfaces.at<uint8_t>(240, 320 + 99), Renderer::kFloor);
  const cv::Vec3b c = bgr.at<cv::Vec3b>(240, 320);
  EXPECT_GT(c[1], c[0] + 40);  // green (the plate's 60, 160, 80)
  EXPECT_GT(c[1], c[2] + 40);
  // Its edge: 600 * 0.02 / 0.302 = 39.7 px from the centre.
  EXPECT_EQ(surfaces.at<uint8_t>(240, 320 + 37), Renderer::kSolid);
  EXPECT_EQ(surfaces.at<uint8_t>(240, 320 + 43), Renderer::kFloor);
}

}  // namespace
}  // namespace mmh::sim
