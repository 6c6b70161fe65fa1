// Repeated closed-loop runs: other seeds of the shipped scenarios and the same run twice (the
// determinism a campaign relies on). They go through the code the single runs do, so they run in
// the main build only (label `campaign`, not in the sanitizer build).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <tuple>

#include "mmh/scenario/campaign.hpp"
#include "mmh/scenario/run.hpp"
#include "mmh/scenario/scenario.hpp"

namespace mmh::sim {
namespace {

std::string scenarioPath(const std::string& name) {
  return std::string(MMH_CONFIG_DIR) + "/scenarios/" + name + ".yaml";
}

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

TEST(Determinism, SameScenarioTwiceGivesTheSameRun) {
  const Scenario sc = loadScenario(scenarioPath("straight"));
  const RunResult a = runScenario(sc), b = runScenario(sc);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  EXPECT_EQ(a.final_pose.x, b.final_pose.x);
  EXPECT_EQ(a.final_pose.y, b.final_pose.y);
  EXPECT_EQ(a.final_pose.yaw, b.final_pose.yaw);
  EXPECT_EQ(a.scores.rms_lateral_error_m, b.scores.rms_lateral_error_m);
}

TEST(DockScenarios, ARunTwiceGivesTheSameDock) {
  const Scenario sc = loadScenario(scenarioPath("dock_offset_approach"));
  const RunResult a = runScenario(sc), b = runScenario(sc);
  EXPECT_EQ(a.dock.longitudinal_error_m, b.dock.longitudinal_error_m);
  EXPECT_EQ(a.dock.lateral_error_m, b.dock.lateral_error_m);
  EXPECT_EQ(a.dock.yaw_error_deg, b.dock.yaw_error_deg);
  EXPECT_EQ(a.dock.events.size(), b.dock.events.size());
}

TEST(Campaign, SameSeedsGiveTheSameTableWhateverTheNumberOfJobs) {
  const std::vector<Scenario> scs = {loadScenario(scenarioPath("straight"))};
  CampaignOptions o;
  o.seeds = 2;
  o.first_seed = 7;
  o.jobs = 1;
  const auto a = summarize(runCampaign(scs, o));
  o.jobs = 2;
  int progress = 0;
  o.on_progress = [&](int done, int total, int) {
    EXPECT_EQ(total, 2);
    progress = done;
  };
  const auto b = summarize(runCampaign(scs, o));
  EXPECT_EQ(progress, 2);
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(a[0].runs, 2);
  EXPECT_EQ(a[0].successes, b[0].successes);
  EXPECT_EQ(a[0].outcomes, b[0].outcomes);
  EXPECT_EQ(a[0].lateral_rms_p95_m, b[0].lateral_rms_p95_m);
  EXPECT_EQ(a[0].stop_error_max_m, b[0].stop_error_max_m);
  EXPECT_EQ(a[0].clearance_p5_m, b[0].clearance_p5_m);
  EXPECT_EQ(a[0].successes, 2);
}

TEST(Campaign, TaughtOnceEverySeedRunsOnTheOneRobotWithItsOwnConditions) {
  // `mmh campaign --teach-once`: the robot of seed 0 (its mount and plant), commissioned once;
  // each seed's light and start on it. The pick is graded against the true grasp pose, so its
  // error holds the one teaching's placing error for every seed.
  const Scenario sc = loadScenario(scenarioPath("pick_workpiece"));
  const Scenario robot = varied(sc, kCommissioningSeed);
  const Commissioning alone = commission(robot);  // the same teaching, done apart
  CampaignOptions o;
  o.seeds = 3;
  o.jobs = 2;
  o.teach_once = true;
  std::vector<Scenario> seen;
  o.on_result = [&](const Scenario& v, const RunResult&) { seen.push_back(v); };
  const auto runs = runCampaign({sc}, o);
  ASSERT_EQ(runs.size(), 3u);
  ASSERT_EQ(seen.size(), 3u);
  for (const Scenario& v : seen) {
    EXPECT_TRUE(v.sim.hand_eye_error.isApprox(robot.sim.hand_eye_error, 1e-12));
    EXPECT_EQ(v.sim.plant.arm.joint_zero_offset_rad, robot.sim.plant.arm.joint_zero_offset_rad);
    EXPECT_EQ(v.sim.plant.camera.focal_error, robot.sim.plant.camera.focal_error);
    const Scenario own = varied(sc, v.sim.seed);  // the seed's conditions, not seed 0's
    EXPECT_EQ(v.world.illumination, own.world.illumination);
    EXPECT_EQ(v.X_WB0.x, own.X_WB0.x);
    EXPECT_NE(v.world.illumination, robot.world.illumination);
  }
  ASSERT_GT(alone.pick_teaching.position_error_m, 0.0);
  for (const CampaignRun& run : runs) {
    const RunResult& r = run.result;
    EXPECT_TRUE(r.success) << run.seed << ": " << r.outcome;
    EXPECT_TRUE(r.grasp.taught_once);
    EXPECT_FALSE(r.grasp.taught_in_run);
    EXPECT_EQ(r.grasp.teaching_position_error_m, alone.pick_teaching.position_error_m);
    EXPECT_EQ(r.grasp.teaching_angle_error_deg, alone.pick_teaching.angle_error_deg);
    // The README's taught-once table: max 1.19 mm, 0.38 deg over 20 seeds (held at 2 mm, 0.75).
    EXPECT_LE(r.grasp.position_error_m, sc.tolerances.grasp_position_m);
    EXPECT_LE(r.grasp.angle_error_deg, 0.75);
  }
  // One teaching's error in every pick: the seeds spread by the servo's repeatability alone
  // (0.07 mm p50 to max over 20 seeds).
  const auto [lo, hi] =
      std::minmax_element(runs.begin(), runs.end(), [](const auto& a, const auto& b) {
        return a.result.grasp.position_error_m < b.result.grasp.position_error_m;
      });
  EXPECT_LT(hi->result.grasp.position_error_m - lo->result.grasp.position_error_m, 0.00015);
}

}  // namespace
}  // namespace mmh::sim

namespace mmh::sim {
namespace {

// The fault campaign in small (the README's table is `mmh campaign ... --faults`): people
// crossing, frame stalls, light steps, slip bursts, a stuck wheel and a stalled joint drawn per
// seed into three shipped scenarios. The robot causes no collision (it stops or waits); every run
// ends with a named outcome.
TEST(FaultCampaign, DrawnFaultsAndPeopleCrossingCauseNoCollisionOfTheRobot) {
  const FaultProfile p = loadFaultProfile(std::string(MMH_CONFIG_DIR) + "/faults.yaml");
  const std::vector<Scenario> scs = {loadScenario(scenarioPath("straight")),
                                     loadScenario(scenarioPath("obstacle_on_path")),
                                     loadScenario(scenarioPath("people_crossing"))};
  CampaignOptions o;
  o.seeds = 6;
  o.first_seed = 1;
  o.faults = &p;
  const auto runs = runCampaign(scs, o);
  ASSERT_EQ(runs.size(), 18u);
  int faulted = 0, walkers = 0;
  for (const CampaignRun& run : runs) {
    const RunResult& r = run.result;
    EXPECT_EQ(r.collisions, 0) << run.scenario << " seed " << run.seed << ": " << r.faults;
    EXPECT_FALSE(r.outcome.empty());
    faulted += !r.faults.empty();
    walkers += r.faults.find("person") != std::string::npos;
  }
  EXPECT_GE(faulted, 12);
  EXPECT_GE(walkers, 4);
}

// A run that refuses its input (here its teaching: the world has no workpiece to teach) is that
// run's named outcome, with what it said. Before, the exception left the campaign's worker and
// ended the whole campaign (std::terminate: the fault campaign's shard 3 after 186 of 245 runs).
TEST(FaultCampaign, ARunThatRefusesItsInputIsItsOutcomeNotTheCampaignsEnd) {
  Scenario sc = loadScenario(scenarioPath("pick_workpiece"));
  sc.world.workpieces.clear();
  CampaignOptions o;
  o.seeds = 2;
  o.jobs = 2;
  const auto runs = runCampaign({sc}, o);
  ASSERT_EQ(runs.size(), 2u);
  for (const CampaignRun& run : runs) {
    EXPECT_EQ(run.result.outcome, "input_refused");
    EXPECT_FALSE(run.result.success);
    EXPECT_NE(run.error.find("teach:"), std::string::npos) << run.error;
  }
  const auto stats = summarize(runs);
  ASSERT_EQ(stats.size(), 1u);
  EXPECT_EQ(stats[0].outcomes.at("input_refused"), 2);
}

// The fault campaign's transfer_junction seed 28 draws a person who stands, until they set off,
// before the place fixture: teaching saw no fixture there and refused. The station is taught as
// the person who teaches it sets it up, with no one walking past.
TEST(FaultCampaign, TeachingDoesNotSeeTheRunsPeople) {
  const FaultProfile p = loadFaultProfile(std::string(MMH_CONFIG_DIR) + "/faults.yaml");
  const Scenario sc =
      withFaults(varied(loadScenario(scenarioPath("transfer_junction")), 28), p, 28);
  ASSERT_FALSE(sc.world.walkers.empty());
  EXPECT_NO_THROW(commission(sc));
}

}  // namespace
}  // namespace mmh::sim
