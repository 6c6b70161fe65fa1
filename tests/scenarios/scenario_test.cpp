// Closed-loop scenario tests: every shipped scenario, judged by the simulator's ground truth.
#include "mmh/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "mmh/sim/run.hpp"

namespace mmh::sim {
namespace {

std::string scenarioPath(const std::string& name) {
  return std::string(MMH_CONFIG_DIR) + "/scenarios/" + name + ".yaml";
}

class ShippedScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedScenario, ArrivesWithoutCollisionOnThePathAndStopsAtTheRing) {
  const Scenario sc = loadScenario(scenarioPath(GetParam()));
  const RunResult r = runScenario(sc);
  EXPECT_TRUE(r.success) << r.outcome;
  EXPECT_EQ(r.collisions, 0);
  EXPECT_LE(std::abs(r.scores.stop_error_m), 0.05);
  EXPECT_LE(std::abs(r.scores.stop_lateral_offset_m), 0.05);
  // Lateral error of the true pose from the true path, every sample. offset_start begins 0.2 m off
  // the path, so its acquisition transient is judged separately (below) and its tracking after it.
  if (GetParam() == "offset_start") {
    EXPECT_LE(r.scores.settled_rms_lateral_error_m, 0.03);
  } else {
    EXPECT_LE(r.scores.rms_lateral_error_m, 0.03);
  }
  EXPECT_GT(r.marks_seen, 8);
  RecordProperty("rms_lateral_error_m", std::to_string(r.scores.rms_lateral_error_m));
  RecordProperty("stop_error_m", std::to_string(r.scores.stop_error_m));
}

const std::vector<std::string> kShipped = {"straight",     "turn90",           "offset_start",
                                           "two_stations", "obstacles_beside", "obstacles_light"};

INSTANTIATE_TEST_SUITE_P(All, ShippedScenario, ::testing::ValuesIn(kShipped));

/// The curve scenarios: marks laid along a designated curve (`world.path`), graded against it.
const std::vector<std::string> kCurves = {"curve_s",        "curve_s_tight",    "curve_s_sparse",
                                          "curve_left_r08", "curve_sparse_r08", "curve_right_r15",
                                          "curve_bend45"};

class CurveScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(CurveScenario, FollowsTheDesignatedCurveWithinACentimetreAndSeesEveryMark) {
  const Scenario sc = loadScenario(scenarioPath(GetParam()));
  ASSERT_FALSE(sc.world.path.empty());
  const RunResult r = runScenario(sc);
  EXPECT_TRUE(r.success) << r.outcome;
  EXPECT_EQ(r.collisions, 0);
  EXPECT_EQ(r.strips_unseen, 0);
  // The true base origin's distance from the designated curve, after the first metre.
  EXPECT_LE(r.scores.rms_lateral_error_after_1m_m, 0.010);
  EXPECT_LE(r.scores.max_lateral_error_after_1m_m, 0.030);
  EXPECT_LE(std::abs(r.scores.stop_error_m), 0.05);
  RecordProperty("rms_after_1m_m", std::to_string(r.scores.rms_lateral_error_after_1m_m));
  RecordProperty("max_after_1m_m", std::to_string(r.scores.max_lateral_error_after_1m_m));
}

INSTANTIATE_TEST_SUITE_P(All, CurveScenario, ::testing::ValuesIn(kCurves));

TEST(CurveScenarios, ThePapersRaysAndAFixedCameraCutTheSCurveWhereTheCurveDoesNot) {
  const Scenario sc = loadScenario(scenarioPath("curve_s"));
  const RunResult curve = runScenario(sc);
  const RunResult rays =
      runScenario(withNavigationFile(sc, std::string(MMH_CONFIG_DIR) + "/navigation_paper.yaml"));
  EXPECT_EQ(rays.collisions, 0);
  // Following each mark's ray means following chords: several times the curve's error.
  EXPECT_GT(rays.scores.rms_lateral_error_after_1m_m,
            2.0 * curve.scores.rms_lateral_error_after_1m_m);
  EXPECT_GT(rays.scores.max_lateral_error_after_1m_m, 0.03);
}

TEST(ShippedScenarios, EveryScenarioFileIsUnderTest) {
  std::vector<std::string> found;
  for (const auto& e :
       std::filesystem::directory_iterator(std::string(MMH_CONFIG_DIR) + "/scenarios")) {
    if (e.path().extension() == ".yaml") found.push_back(e.path().stem().string());
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> tested = kShipped;
  tested.insert(tested.end(), kCurves.begin(), kCurves.end());
  std::sort(tested.begin(), tested.end());
  EXPECT_EQ(found, tested);
}

TEST(OffsetStart, ConvergesOntoThePathWithinTwoAndAHalfMetres) {
  const RunResult r = runScenario(loadScenario(scenarioPath("offset_start")));
  ASSERT_TRUE(r.success);
  // From 0.2 m and 15 deg off: within 3 cm of the path after at most 2.5 m of travel.
  double travelled = 0;
  bool converged = false;
  for (std::size_t i = 1; i < r.samples.size(); ++i) {
    const auto& a = r.samples[i - 1].X_WB_true;
    const auto& b = r.samples[i].X_WB_true;
    travelled += std::hypot(b.x - a.x, b.y - a.y);
    if (std::abs(r.samples[i].d_true_m) < 0.03) {
      converged = true;
      break;
    }
  }
  EXPECT_TRUE(converged);
  EXPECT_LT(travelled, 2.5);
}

TEST(Determinism, SameScenarioTwiceGivesTheSameRun) {
  const Scenario sc = loadScenario(scenarioPath("straight"));
  const RunResult a = runScenario(sc), b = runScenario(sc);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  EXPECT_EQ(a.final_pose.x, b.final_pose.x);
  EXPECT_EQ(a.final_pose.y, b.final_pose.y);
  EXPECT_EQ(a.final_pose.yaw, b.final_pose.yaw);
  EXPECT_EQ(a.scores.rms_lateral_error_m, b.scores.rms_lateral_error_m);
}

TEST(Scenario, LoadingIsStrict) { EXPECT_THROW(loadScenario("/nonexistent.yaml"), InputError); }

TEST(TwoStations, PassesTheRingOfAnotherStationAndStopsAtTheNamedOne) {
  const Scenario sc = loadScenario(scenarioPath("two_stations"));
  const RunResult r = runScenario(sc);
  ASSERT_TRUE(r.success) << r.outcome;
  const FloorMark* a = sc.world.findMark("station_a");
  const FloorMark* b = sc.world.findMark("station_b");
  // Ground truth: the robot drove over station A's ring and stopped 60 cm before station B's.
  EXPECT_GT(r.final_pose.x, a->X_WK.x + 1.0);
  EXPECT_NEAR(b->X_WK.x - r.final_pose.x - sc.robot.base.frontEdgeX(), 0.60, 0.05);
  // Both rings were seen and told apart by their size.
  ASSERT_EQ(r.rings.size(), 2u);
  EXPECT_EQ(r.rings[0].station, "station_a");
  EXPECT_NEAR(r.rings[0].outer_radius_m, a->outer_radius_m, 0.01);
  EXPECT_EQ(r.rings[1].station, "station_b");
  EXPECT_NEAR(r.rings[1].outer_radius_m, b->outer_radius_m, 0.01);
}

TEST(TwoStations, SentToTheFirstStationItStopsThere) {
  Scenario sc = loadScenario(scenarioPath("two_stations"));
  sc.task.goal_station = "station_a";
  const RunResult r = runScenario(sc);
  ASSERT_TRUE(r.success) << r.outcome;
  EXPECT_EQ(r.collisions, 0);
  EXPECT_LE(std::abs(r.scores.stop_error_m), 0.05);
  EXPECT_LT(r.final_pose.x, sc.world.findMark("station_a")->X_WK.x);
}

TEST(CameraStall, TriggersTheProtectiveStopThenTheMissionGoesOn) {
  Scenario sc = loadScenario(scenarioPath("straight"));
  sc.sim.sensor.stalls = {{6.0, 1.5}};
  const RunResult r = runScenario(sc);
  EXPECT_TRUE(r.success) << r.outcome;
  bool stalled = false, resumed = false;
  for (const auto& m : r.mode_switches) {
    if (m.to == mission::Mode::kCameraStall) {
      stalled = true;
      EXPECT_NEAR(m.t_s, 6.0 + sc.robot.supervisor.max_blind_s, 0.05);
      EXPECT_NE(m.cause.find("no camera frame"), std::string::npos);
    }
    if (stalled && m.from == mission::Mode::kCameraStall) resumed = true;
  }
  EXPECT_TRUE(stalled);
  EXPECT_TRUE(resumed);
  // Blind driving is bounded: from the stall's start plus max_blind_s, no speed is commanded
  // until frames return, and the true base comes to rest.
  for (const RunSample& s : r.samples) {
    if (s.t_s > 6.0 + sc.robot.supervisor.max_blind_s + 0.04 && s.t_s < 7.45) {
      EXPECT_EQ(s.cycle.v_mps, 0.0) << s.t_s;
    }
  }
}

TEST(Scenario, AGoalRingDrawnWithTheWrongCodeIsRefused) {
  const std::string dir = ::testing::TempDir() + "/mmh_scenario_code";
  std::filesystem::create_directories(dir);
  for (const char* f :
       {"robot", "camera", "perception", "navigation", "site", "mission", "mapping"}) {
    std::filesystem::copy_file(std::string(MMH_CONFIG_DIR) + "/" + f + ".yaml",
                               dir + "/" + f + ".yaml",
                               std::filesystem::copy_options::overwrite_existing);
  }
  std::filesystem::create_directories(dir + "/scenarios");
  std::ifstream in(scenarioPath("straight"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find("outer_radius_m: 0.12"), 20, "outer_radius_m: 0.17");
  std::ofstream(dir + "/scenarios/wrong_code.yaml") << text;
  try {
    loadScenario(dir + "/scenarios/wrong_code.yaml");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(
        std::string(e.what()).find("task.goal_station: the world's ring 'station_b' has outer "
                                   "radius 0.17"),
        std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace mmh::sim

namespace mmh::sim {
namespace {

class SeedSweep : public ::testing::TestWithParam<std::tuple<std::string, int>> {};

TEST_P(SeedSweep, OtherSeedsOfNoiseAndSlipStillArriveAndStopAtTheRing) {
  Scenario sc = loadScenario(scenarioPath(std::get<0>(GetParam())));
  sc.sim.seed = static_cast<uint64_t>(std::get<1>(GetParam()));
  const RunResult r = runScenario(sc);
  EXPECT_TRUE(r.success) << r.outcome;
  EXPECT_EQ(r.collisions, 0);
  EXPECT_LE(std::abs(r.scores.stop_error_m), 0.05);
  EXPECT_LE(r.scores.settled_rms_lateral_error_m, 0.03);
}

INSTANTIATE_TEST_SUITE_P(All, SeedSweep,
                         ::testing::Combine(::testing::Values("straight", "turn90", "offset_start",
                                                              "two_stations"),
                                            ::testing::Values(101, 202)));

}  // namespace
}  // namespace mmh::sim

namespace mmh::sim {
namespace {

TEST(LensDistortion, RenderedAndUndistortedConsistentlyInTheClosedLoop) {
  // The renderer distorts with OpenCV's model, perception undistorts: the mission is unchanged.
  Scenario sc = loadScenario(scenarioPath("turn90"));
  sc.robot.camera.wide.distortion = {-0.15, 0.04, 0.0005, -0.0008, 0.0};
  const RunResult r = runScenario(sc);
  EXPECT_TRUE(r.success) << r.outcome;
  EXPECT_LE(r.scores.rms_lateral_error_m, 0.03);
  EXPECT_LE(std::abs(r.scores.stop_error_m), 0.05);
}

}  // namespace
}  // namespace mmh::sim
