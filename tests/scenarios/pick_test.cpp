// Closed-loop pick: docked at the station, the workpiece tilted 6 deg, the camera's true mount
// 2 cm and 5 deg off the nominal one; judged by the simulator's ground truth of the grasp.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "mmh/mission/robot_config.hpp"
#include "mmh/mission/robot_loop.hpp"
#include "mmh/sim/campaign.hpp"
#include "mmh/sim/run.hpp"
#include "mmh/sim/scenario.hpp"

namespace mmh::sim {
namespace {

std::string scenarioPath(const std::string& name) {
  return std::string(MMH_CONFIG_DIR) + "/scenarios/" + name + ".yaml";
}

void expectGrasped(const RunResult& r, int max_iterations) {
  EXPECT_TRUE(r.success) << r.outcome << ": " << r.grasp.failure;
  EXPECT_EQ(r.outcome, "grasped");
  EXPECT_EQ(r.collisions, 0);
  EXPECT_TRUE(r.grasp.success);
  EXPECT_TRUE(r.grasp.converged);
  EXPECT_LE(r.grasp.iterations, max_iterations);
  // The tolerances: the tool point within 2 mm and 1 deg of the true grasp pose.
  EXPECT_LT(r.grasp.position_error_m, 0.002);
  EXPECT_LT(r.grasp.angle_error_deg, 1.0);
  EXPECT_GT(r.grasp.lifted_m, 0.05);
}

TEST(PickScenario, TheFuzzyServoGraspsTheTiltedWorkpieceWithAWrongHandEyePose) {
  const Scenario sc = loadScenario(scenarioPath("pick_workpiece"));
  // The scenario's mount error is the issue's: 2 cm and 5 deg.
  EXPECT_NEAR(sc.sim.hand_eye_error.translation().norm(), 0.02, 1e-3);
  EXPECT_NEAR(Eigen::AngleAxisd(sc.sim.hand_eye_error.linear()).angle() * 180.0 / 3.14159265, 5.0,
              0.2);
  const RunResult r = runScenario(sc);
  expectGrasped(r, 60);
  EXPECT_GT(r.grasp.approach_iterations, 0);
  EXPECT_GT(r.grasp.surround_iterations, 0);
  RecordProperty("iterations", r.grasp.iterations);
  RecordProperty("position_error_mm", std::to_string(1e3 * r.grasp.position_error_m));
  RecordProperty("angle_error_deg", std::to_string(r.grasp.angle_error_deg));
}

TEST(PickScenario, OnADrawnSeedAndWithBothBaselines) {
  // A campaign seed: docking error, mount error in a drawn direction, light and noise drawn.
  expectGrasped(runScenario(varied(loadScenario(scenarioPath("pick_workpiece")), 3)), 60);
  const RunResult fixed = runScenario(loadScenario(scenarioPath("pick_workpiece_fuzzy_fixed")));
  const RunResult ibvs = runScenario(loadScenario(scenarioPath("pick_workpiece_ibvs")));
  EXPECT_EQ(fixed.grasp.method, "fuzzy_fixed");
  EXPECT_EQ(ibvs.grasp.method, "ibvs");
  EXPECT_EQ(fixed.collisions + ibvs.collisions, 0);
  RecordProperty("fuzzy_fixed_iterations", fixed.grasp.iterations);
  RecordProperty("ibvs_iterations", ibvs.grasp.iterations);
}

TEST(PickScenario, TheTaughtViewIsTheFaceSeenFromTheTargetLocationAndRoundTripsThroughItsFile) {
  const Scenario sc = loadScenario(scenarioPath("pick_workpiece"));
  const manipulation::ServoReference r = teachReference(sc);
  // The face 6 x 4 cm at 0.23 m nominal (the true mount moves it): about 0.06 * fx / 0.23 px long.
  const double length_px = std::hypot(r.corners_px[1].x() - r.corners_px[0].x(),
                                      r.corners_px[1].y() - r.corners_px[0].y());
  const double other_px = std::hypot(r.corners_px[2].x() - r.corners_px[1].x(),
                                     r.corners_px[2].y() - r.corners_px[1].y());
  const double expected_long = 0.06 * r.fx / 0.23, expected_short = 0.04 * r.fx / 0.23;
  EXPECT_NEAR(std::max(length_px, other_px), expected_long, 0.15 * expected_long);
  EXPECT_NEAR(std::min(length_px, other_px), expected_short, 0.15 * expected_short);
  EXPECT_NEAR(r.depth_m, 0.23, 1e-9);  // 0.20 + 0.10 - 0.02 - 0.05 of the robot and pick files
  const std::string path =
      (std::filesystem::temp_directory_path() / "mmh_pick_reference.yaml").string();
  std::ofstream(path) << referenceYaml(r);
  const manipulation::ServoReference back = loadReference(path);
  for (int k = 0; k < 4; ++k) EXPECT_LT((back.corners_px[k] - r.corners_px[k]).norm(), 1e-3);
  EXPECT_LT((back.features - r.features).norm(), 1e-3);
  EXPECT_NEAR(back.depth_m, r.depth_m, 1e-6);
}

TEST(PickScenario, AFaceOutOfViewAtTheTopLocationIsGraspFailedWithItsCause) {
  Scenario sc = loadScenario(scenarioPath("pick_workpiece"));
  const manipulation::ServoReference r = teachReference(sc);
  sc.reference = r;
  sc.world.workpieces.front().X_WP.translation().x() += 0.5;  // not where the site says
  const RunResult res = runScenario(sc);
  EXPECT_EQ(res.outcome, "grasp_failed");
  EXPECT_FALSE(res.grasp.success);
  EXPECT_NE(res.grasp.failure.find("not in view"), std::string::npos) << res.grasp.failure;
}

}  // namespace
}  // namespace mmh::sim
