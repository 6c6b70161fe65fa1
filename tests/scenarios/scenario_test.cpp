// Closed-loop scenario tests: every shipped scenario, judged by the simulator's ground truth.
#include "scenario.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "mission.hpp"

namespace mmh::app {
namespace {

std::string scenarioPath(const std::string& name) {
  return std::string(MMH_CONFIG_DIR) + "/scenarios/" + name + ".yaml";
}

class ShippedScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedScenario, ArrivesWithoutCollisionOnThePathAndStopsAtTheRing) {
  const Scenario sc = loadScenario(scenarioPath(GetParam()));
  const MissionResult r = runMission(sc);
  EXPECT_TRUE(r.success) << r.outcome;
  EXPECT_EQ(r.collisions, 0);
  EXPECT_LE(std::abs(r.stop_error_m), 0.05);
  EXPECT_LE(std::abs(r.stop_lateral_offset_m), 0.05);
  // Lateral error from ground truth once the first mark is acquired. offset_start begins 0.2 m off
  // the path, so its acquisition transient is judged separately (below) and its tracking after it.
  if (GetParam() == "offset_start") {
    EXPECT_LE(r.settled_rms_lateral_error_m, 0.03);
  } else {
    EXPECT_LE(r.rms_lateral_error_m, 0.03);
  }
  EXPECT_GT(r.marks_seen, 8);
  RecordProperty("rms_lateral_error_m", std::to_string(r.rms_lateral_error_m));
  RecordProperty("stop_error_m", std::to_string(r.stop_error_m));
}

const std::vector<std::string> kShipped = {"straight", "turn90", "offset_start"};

INSTANTIATE_TEST_SUITE_P(All, ShippedScenario, ::testing::ValuesIn(kShipped));

TEST(ShippedScenarios, EveryScenarioFileIsUnderTest) {
  std::vector<std::string> found;
  for (const auto& e :
       std::filesystem::directory_iterator(std::string(MMH_CONFIG_DIR) + "/scenarios")) {
    if (e.path().extension() == ".yaml") found.push_back(e.path().stem().string());
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> tested = kShipped;
  std::sort(tested.begin(), tested.end());
  EXPECT_EQ(found, tested);
}

TEST(OffsetStart, ConvergesOntoThePathWithinTwoAndAHalfMetres) {
  const MissionResult r = runMission(loadScenario(scenarioPath("offset_start")));
  ASSERT_TRUE(r.success);
  // From 0.2 m and 15 deg off: within 3 cm of the path after at most 2.5 m of travel.
  double travelled = 0;
  bool converged = false;
  for (std::size_t i = 1; i < r.samples.size(); ++i) {
    const auto& a = r.samples[i - 1].X_WB_true;
    const auto& b = r.samples[i].X_WB_true;
    travelled += std::hypot(b.x - a.x, b.y - a.y);
    if (r.samples[i].has_truth && std::abs(r.samples[i].d_true_m) < 0.03) {
      converged = true;
      break;
    }
  }
  EXPECT_TRUE(converged);
  EXPECT_LT(travelled, 2.5);
}

TEST(Determinism, SameScenarioTwiceGivesTheSameRun) {
  const Scenario sc = loadScenario(scenarioPath("straight"));
  const MissionResult a = runMission(sc), b = runMission(sc);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  EXPECT_EQ(a.final_pose.x, b.final_pose.x);
  EXPECT_EQ(a.final_pose.y, b.final_pose.y);
  EXPECT_EQ(a.final_pose.yaw, b.final_pose.yaw);
  EXPECT_EQ(a.rms_lateral_error_m, b.rms_lateral_error_m);
}

TEST(Scenario, LoadingIsStrict) { EXPECT_THROW(loadScenario("/nonexistent.yaml"), InputError); }

}  // namespace
}  // namespace mmh::app

namespace mmh::app {
namespace {

class SeedSweep : public ::testing::TestWithParam<std::tuple<std::string, int>> {};

TEST_P(SeedSweep, OtherSeedsOfNoiseAndSlipStillArriveAndStopAtTheRing) {
  Scenario sc = loadScenario(scenarioPath(std::get<0>(GetParam())));
  sc.sim.seed = static_cast<uint64_t>(std::get<1>(GetParam()));
  const MissionResult r = runMission(sc);
  EXPECT_TRUE(r.success) << r.outcome;
  EXPECT_EQ(r.collisions, 0);
  EXPECT_LE(std::abs(r.stop_error_m), 0.05);
  EXPECT_LE(r.settled_rms_lateral_error_m, 0.03);
}

INSTANTIATE_TEST_SUITE_P(All, SeedSweep,
                         ::testing::Combine(::testing::Values("straight", "turn90", "offset_start"),
                                            ::testing::Values(101, 202)));

TEST(ProjectionModel, ThePapersEquationsTrackTheTurnWorseThanTheExactModel) {
  // Eq. (4) is exact only on the centre row: in the turn the marks are seen off-centre and the
  // lateral positions it reports are wrong by centimetres, so the robot tracks the path worse.
  Scenario sc = loadScenario(scenarioPath("turn90"));
  const MissionResult exact = runMission(sc);
  sc.system.projection = perception::ProjectionModel::kPaper;
  const MissionResult paper = runMission(sc);
  EXPECT_TRUE(exact.success);
  EXPECT_LT(exact.rms_lateral_error_m, 0.8 * paper.rms_lateral_error_m);
  EXPECT_LT(exact.max_lateral_error_m, paper.max_lateral_error_m);
  RecordProperty("exact_rms_m", std::to_string(exact.rms_lateral_error_m));
  RecordProperty("paper_rms_m", std::to_string(paper.rms_lateral_error_m));
}

}  // namespace
}  // namespace mmh::app

namespace mmh::app {
namespace {

TEST(LensDistortion, RenderedAndUndistortedConsistentlyInTheClosedLoop) {
  // The renderer distorts with OpenCV's model, perception undistorts: the mission is unchanged.
  Scenario sc = loadScenario(scenarioPath("turn90"));
  sc.system.camera.wide.distortion = {-0.15, 0.04, 0.0005, -0.0008, 0.0};
  const MissionResult r = runMission(sc);
  EXPECT_TRUE(r.success) << r.outcome;
  EXPECT_LE(r.rms_lateral_error_m, 0.03);
  EXPECT_LE(std::abs(r.stop_error_m), 0.05);
}

}  // namespace
}  // namespace mmh::app
