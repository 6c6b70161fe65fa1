// Closed-loop docking scenarios: positioning and docking at the station, judged by the designated
// docking pose in the simulator's ground truth.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>

#include "mmh/mission/robot_config.hpp"
#include "mmh/scenario/campaign.hpp"
#include "mmh/scenario/run.hpp"
#include "mmh/scenario/scenario.hpp"
#include "scenario_files.hpp"

namespace mmh::sim {
namespace {

std::string scenarioPath(const std::string& name) {
  return std::string(MMH_CONFIG_DIR) + "/scenarios/" + name + ".yaml";
}

void expectDocked(const RunResult& r) {
  EXPECT_TRUE(r.success) << r.outcome << ": " << r.dock.failure;
  EXPECT_EQ(r.outcome, "docked");
  EXPECT_EQ(r.collisions, 0);
  EXPECT_TRUE(r.dock.attempted);
  EXPECT_TRUE(r.dock.success);
  // Against the designated pose: along at twice the README's campaign max on the plant (2.10
  // mm, stop 37), across at the 10 mm (twice the max, 6.28 mm, would be looser), the yaw
  // at twice the max (0.113 deg).
  EXPECT_LE(std::abs(r.dock.longitudinal_error_m), 0.0042);
  EXPECT_LE(std::abs(r.dock.lateral_error_m), 0.010);
  EXPECT_LE(std::abs(r.dock.yaw_error_deg), 0.22);
  EXPECT_FALSE(r.dock.look_down_image.empty());
}

class DockScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(DockScenario, DocksAtTheDesignatedPoseWithoutCollision) {
  const RunResult r = runScenario(loadScenario(scenarioPath(GetParam())));
  expectDocked(r);
  RecordProperty("longitudinal_error_m", std::to_string(r.dock.longitudinal_error_m));
  RecordProperty("lateral_error_m", std::to_string(r.dock.lateral_error_m));
  RecordProperty("yaw_error_deg", std::to_string(r.dock.yaw_error_deg));
}

INSTANTIATE_TEST_SUITE_P(All, DockScenario,
                         ::testing::Values("dock_straight", "dock_offset_approach", "dock_retry",
                                           "dock_turn90"));

TEST(DockScenarios, TheFirstLateralCheckFailsAndTheRetryDocks) {
  const RunResult r = runScenario(loadScenario(scenarioPath("dock_retry")));
  expectDocked(r);
  ASSERT_GE(r.dock.events.size(), 4u);
  EXPECT_EQ(r.dock.events[0].stage, navigation::DockStage::kCheck);
  EXPECT_EQ(r.dock.events[1].stage, navigation::DockStage::kBackUp);
  EXPECT_EQ(r.dock.events[2].stage, navigation::DockStage::kReapproach);
  EXPECT_EQ(r.dock.events[3].stage, navigation::DockStage::kCheck);
  // The station's axis is the chord from the positioning strip, which lies beside the path (not
  // followed), to the ring: backed up and come again along it, the base is on the axis and the
  // second check passes (with the curve's bend for the axis it took a second back-up).
  ASSERT_GE(r.dock.events.size(), 5u);
  EXPECT_EQ(r.dock.events[4].stage, navigation::DockStage::kLookDown) << r.dock.events[4].cause;
  EXPECT_GE(r.dock.retries, 1);
  // It backed up: the base drove backwards during the retry.
  double v_min = 0.0;
  for (const RunSample& s : r.samples) v_min = std::min(v_min, s.cycle.v_mps);
  EXPECT_LT(v_min, -0.05);
}

/// Where the camera's centre ray meets the floor, for a camera pose in B.
Eigen::Vector2d centreRayOnFloor(const Eigen::Isometry3d& X_BC) {
  const Eigen::Vector3d o = X_BC.translation(), d = X_BC.linear().col(2);
  const double t = -o.z() / d.z();
  return (o + t * d).head<2>();
}

/// Docks `sc` and compares the camera error the docking measured with the one the true mount has.
void expectTheMountingErrorMeasured(const Scenario& sc) {
  const RunResult r = runScenario(sc);
  expectDocked(r);
  // What the error does at the look-down pose, from the true mounting: the nominal centre ray's
  // floor point minus the true one is the shift every mark is seen with; the true camera's turn
  // about the vertical is the twist.
  const auto poses = mission::lookDownPoses(sc.robot);
  ASSERT_TRUE(poses);
  const Eigen::Isometry3d X_BC_true = poses->X_BC * sc.sim.hand_eye_error;
  const Eigen::Vector2d shift = centreRayOnFloor(poses->X_BC) - centreRayOnFloor(X_BC_true);
  EXPECT_NEAR(r.dock.tilt_shift_B_m.x(), shift.x(), 1e-3);
  EXPECT_NEAR(r.dock.tilt_shift_B_m.y(), shift.y(), 1e-3);
  EXPECT_GT(shift.norm(), 0.003);  // the seed's error matters: a few mm on the floor
  // The twist is the whole true camera's turn in B at the look-down pose: the mount's, the arm's
  // joint zeros and the base's tilt under the arm (the plant's camera there).
  const Solid* st = sc.world.findStation(sc.task.goal_station);
  ASSERT_NE(st, nullptr);
  Simulator sim(sc.world, sc.robot.base, sc.robot.arm, sc.robot.camera, sc.sim, st->X_WB_dock,
                poses->q);
  const Eigen::Isometry3d X_BC_plant = st->X_WB_dock.to3d().inverse() * sim.X_WC();
  const Eigen::Vector3d x_true = X_BC_plant.linear().col(0), x_nom = poses->X_BC.linear().col(0);
  const double turn = std::atan2(x_nom.x() * x_true.y() - x_nom.y() * x_true.x(),
                                 x_nom.head<2>().dot(x_true.head<2>()));
  // A camera turned by +a about the vertical sees the floor turned by -a.
  EXPECT_NEAR(r.dock.twist_deg, -rad2deg(turn), 0.1);
}

TEST(DockScenarios, TheCameraMountingErrorIsMeasuredAndDockedAroundOnADrawnSeed) {
  // A seed of the campaign: hand-eye error drawn (+-5 mm, +-0.4 deg), slip and noise drawn.
  expectTheMountingErrorMeasured(varied(loadScenario(scenarioPath("dock_straight")), 4));
}

TEST(DockScenarios, CastersThatSwivelAfterEachReversalLeaveTheTwistMeasurementAsItWas) {
  // The same seed with casters that turn the base by 0.5 deg in the first 3 cm after every
  // reversal (the plant's 0.2 deg, more): the twist's move backs up, so the base first drives
  // 4 cm that way and the measured move runs with the casters trailing (moved through, the
  // swivel put the twist ~0.35 deg off at 0.2 deg).
  Scenario sc = varied(loadScenario(scenarioPath("dock_straight")), 4);
  sc.sim.plant.base.caster_swivel_rad = deg2rad(0.5);
  expectTheMountingErrorMeasured(sc);
}

TEST(DockScenarios, TheTaughtOffsetIsWhatThePlantsArmDoesToTheLookDownMeasurement) {
  // A drawn seed: the plant's joint zeros and links differ from the model's, the hand-eye too.
  Scenario sc = varied(loadScenario(scenarioPath("dock_straight")), 4);
  sc.teaching.dock_placing_error_m = 0.0;
  sc.teaching.dock_placing_error_deg = 0.0;
  const DockTeaching taught = teachDockOffset(sc, sc.task.goal_station);
  ASSERT_TRUE(taught.offset_B) << taught.failure;
  // The truth, from the plant's camera in both poses: the nominal centre ray's floor point minus
  // the true one is the shift the mark (under the nadir) is seen with; their mean is the part
  // the reversal cannot cancel.
  const auto poses = mission::lookDownPoses(sc.robot);
  ASSERT_TRUE(poses);
  const Solid* st = sc.world.findStation(sc.task.goal_station);
  ASSERT_NE(st, nullptr);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::VectorXd& q : {poses->q, poses->q_reversed}) {
    Simulator sim(sc.world, sc.robot.base, sc.robot.arm, sc.robot.camera, sc.sim, st->X_WB_dock, q);
    const Eigen::Isometry3d X_BC_true = st->X_WB_dock.to3d().inverse() * sim.X_WC();
    mean += 0.5 * (centreRayOnFloor(sc.robot.arm.cameraPose(q)) - centreRayOnFloor(X_BC_true));
  }
  EXPECT_GT(mean.norm(), 0.001);  // the seed's arm errors matter: a few mm on the floor
  EXPECT_NEAR(taught.offset_B->x(), mean.x(), 5e-4);
  EXPECT_NEAR(taught.offset_B->y(), mean.y(), 5e-4);
}

/// dock_straight with one text replaced, written beside the shipped scenarios (relative paths).
std::string variant(const std::string& from, const std::string& to) {
  const std::string path = testing::variantOf("dock_straight", from, to);
  EXPECT_FALSE(path.empty()) << from;
  return path;
}

using testing::loadError;

TEST(DockScenarios, AStationWithoutItsDockIsAnInputErrorNamingTheKey) {
  const std::string e = loadError(variant(
      "      dock:\n        pose: {xy: [6.40, 0.00], yaw_deg: 0.0}   # the designated pose of B\n"
      "        mark: {xy: [6.55, -0.50], yaw_deg: 0.0}  # site docking.mark_xy_m from it\n",
      ""));
  EXPECT_NE(e.find("world.stations[0].dock"), std::string::npos) << e;
}

TEST(DockScenarios, AMissingDockingMarkIsAnInputErrorNamingTheKey) {
  const std::string e =
      loadError(variant("        mark: {xy: [6.55, -0.50], yaw_deg: 0.0}  # site docking.mark_xy_m "
                        "from it\n",
                        ""));
  EXPECT_NE(e.find("dock.mark"), std::string::npos) << e;
}

TEST(DockScenarios, ADockingMarkAwayFromTheSitesLayoutIsAnInputErrorNamingTheKey) {
  const std::string e = loadError(variant("mark: {xy: [6.55, -0.50]", "mark: {xy: [6.58, -0.50]"));
  EXPECT_NE(e.find("world.stations[0].dock.mark"), std::string::npos) << e;
  EXPECT_NE(e.find("docking.mark_xy_m"), std::string::npos) << e;
}

TEST(DockScenarios, ADockPoseTheRingDoesNotMatchIsAnInputErrorNamingTheKey) {
  // The pose moved along the axis (and the mark with it): the ring is no longer 1 m ahead.
  std::string path = variant("pose: {xy: [6.40, 0.00]", "pose: {xy: [6.20, 0.00]");
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text = std::regex_replace(text, std::regex("mark: \\{xy: \\[6.55"), "mark: {xy: [6.35");
  std::ofstream(path) << text;
  const std::string e = loadError(path);
  EXPECT_NE(e.find("world.stations[0].dock.pose"), std::string::npos) << e;
  EXPECT_NE(e.find("ring_ahead_m"), std::string::npos) << e;
}

}  // namespace
}  // namespace mmh::sim
