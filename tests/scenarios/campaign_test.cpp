#include "mmh/scenario/campaign.hpp"

#include <gtest/gtest.h>

namespace mmh::sim {
namespace {

std::string scenarioPath(const std::string& name) {
  return std::string(MMH_CONFIG_DIR) + "/scenarios/" + name + ".yaml";
}

TEST(Campaign, WilsonIntervalAgainstHandValues) {
  // p = 0.5, n = 10: centre 0.5, half-width 1.96 sqrt(0.025 + 1.96^2 / 400) / (1 + 1.96^2 / 10).
  const Interval half = wilson(5, 10);
  EXPECT_NEAR(half.lo, 0.2366, 1e-4);
  EXPECT_NEAR(half.hi, 0.7634, 1e-4);
  const Interval all = wilson(10, 10);  // the classic 10 of 10: [0.722, 1]
  EXPECT_NEAR(all.lo, 0.7225, 1e-4);
  EXPECT_DOUBLE_EQ(all.hi, 1.0);
  const Interval many = wilson(200, 200);
  EXPECT_NEAR(many.lo, 0.9812, 1e-4);
}

TEST(Campaign, PercentilesInterpolateBetweenOrderStatistics) {
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 50), 2.5);
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 25), 1.75);
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 100), 4.0);
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 0), 1.0);
  EXPECT_DOUBLE_EQ(percentile({}, 50), 0.0);
}

TEST(Campaign, VariationsAreDrawnFromTheSeedWithinTheirRanges) {
  const Scenario sc = loadScenario(scenarioPath("straight"));
  const Variations& v = sc.variations;
  ASSERT_GT(v.start_xy_m, 0.0);
  bool differ = false;
  for (uint64_t seed = 1; seed <= 50; ++seed) {
    const Scenario a = varied(sc, seed), b = varied(sc, seed);
    EXPECT_EQ(a.X_WB0.x, b.X_WB0.x);
    EXPECT_EQ(a.world.illumination, b.world.illumination);
    EXPECT_EQ(a.sim.seed, seed);
    EXPECT_LE(std::abs(a.X_WB0.x - sc.X_WB0.x), v.start_xy_m);
    EXPECT_LE(std::abs(rad2deg(a.X_WB0.yaw - sc.X_WB0.yaw)), v.start_yaw_deg + 1e-9);
    EXPECT_GE(a.world.illumination, v.illumination.lo);
    EXPECT_LE(a.world.illumination, v.illumination.hi);
    EXPECT_GE(a.sim.wheel_slip_sigma, v.wheel_slip_sigma.lo);
    EXPECT_LE(a.sim.wheel_slip_sigma, v.wheel_slip_sigma.hi);
    EXPECT_LE(a.sim.hand_eye_error.translation().cwiseAbs().maxCoeff(), v.hand_eye_xyz_m);
    differ = differ || a.X_WB0.y != varied(sc, seed + 1).X_WB0.y;
  }
  EXPECT_TRUE(differ);
}

TEST(Campaign, ThePlantsDynamicsAreDrawnPerSeedWithoutShiftingTheOtherDraws) {
  const Scenario sc = loadScenario(scenarioPath("turn90"));
  Scenario drawn = sc;
  Variations& v = drawn.variations;
  v.plant_tracking_lag_s = {true, 0.002, 0.012};
  v.plant_ring_deg = {true, 0.0, 0.05};
  v.plant_tilt_deg_per_m = {true, 0.02, 0.1};
  v.plant_caster_swivel_deg = {true, -0.4, 0.4};
  v.plant_response_gamma = {true, 0.8, 1.25};
  bool lag_differs = false, swivel_sign_differs = false;
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    const Scenario a = varied(drawn, seed), plain = varied(sc, seed);
    const Plant& p = a.sim.plant;
    EXPECT_GE(p.arm.tracking_lag_s, 0.002);
    EXPECT_LE(p.arm.tracking_lag_s, 0.012);
    EXPECT_LE(rad2deg(p.arm.ring_rad), 0.05 + 1e-12);
    EXPECT_GE(rad2deg(p.base.tilt_rad_per_m), 0.02 - 1e-12);
    EXPECT_LE(rad2deg(p.base.tilt_rad_per_m), 0.1 + 1e-12);
    EXPECT_LE(std::abs(rad2deg(p.base.caster_swivel_rad)), 0.4 + 1e-12);
    EXPECT_GE(p.camera.response_gamma, 0.8);
    EXPECT_LE(p.camera.response_gamma, 1.25);
    // Everything drawn before them is the scenario's own draw.
    EXPECT_EQ(a.X_WB0.x, plain.X_WB0.x);
    EXPECT_EQ(a.world.illumination, plain.world.illumination);
    EXPECT_EQ(p.arm.joint_zero_offset_rad, plain.sim.plant.arm.joint_zero_offset_rad);
    EXPECT_EQ(p.camera.focal_error, plain.sim.plant.camera.focal_error);
    // Unset, the scenario's plant values (turn90's: 4 ms lag, 0.2 deg swivel) are kept.
    EXPECT_DOUBLE_EQ(plain.sim.plant.arm.tracking_lag_s, 0.004);
    EXPECT_NEAR(rad2deg(plain.sim.plant.base.caster_swivel_rad), 0.2, 1e-12);
    lag_differs |= p.arm.tracking_lag_s != varied(drawn, seed + 1).sim.plant.arm.tracking_lag_s;
    swivel_sign_differs |= (p.base.caster_swivel_rad > 0) !=
                           (varied(drawn, seed + 1).sim.plant.base.caster_swivel_rad > 0);
  }
  EXPECT_TRUE(lag_differs);
  EXPECT_TRUE(swivel_sign_differs);
}

TEST(Campaign, EachJobOfATaskGetsItsOwnPlaceFigures) {
  // Three hand-made runs of a two-job task: job 1 placed in all three (1, 2, 3 mm; 0.1, -0.3,
  // 0.2 deg), job 2 placed in two (0.5, 1.5 mm; the third run never placed it).
  std::vector<CampaignRun> runs(3);
  const double pos1[] = {0.001, 0.002, 0.003}, ang1[] = {0.1, -0.3, 0.2};
  for (std::size_t i = 0; i < 3; ++i) {
    runs[i].scenario = "two";
    runs[i].seed = i + 1;
    JobResult a{"station_a", "station_c", true, pos1[i], ang1[i]};
    JobResult b{"station_c", "station_b", i < 2, i == 0 ? 0.0005 : 0.0015, 0.0};
    runs[i].result.jobs = {a, b};
  }
  const std::vector<ScenarioStats> stats = summarize(runs);
  ASSERT_EQ(stats.size(), 1u);
  ASSERT_EQ(stats[0].jobs.size(), 2u);
  const ScenarioStats::Job& j1 = stats[0].jobs[0];
  EXPECT_EQ(j1.pick_station, "station_a");
  EXPECT_EQ(j1.place_station, "station_c");
  EXPECT_EQ(j1.runs, 3);
  EXPECT_EQ(j1.placed, 3);
  EXPECT_DOUBLE_EQ(j1.pos_p50_m, 0.002);
  EXPECT_DOUBLE_EQ(j1.pos_max_m, 0.003);
  EXPECT_NEAR(j1.pos_p95_m, 0.0029, 1e-12);  // between the 2nd and 3rd order statistic: 0.9
  EXPECT_DOUBLE_EQ(j1.ang_max_deg, 0.3);     // magnitudes
  const ScenarioStats::Job& j2 = stats[0].jobs[1];
  EXPECT_EQ(j2.runs, 3);
  EXPECT_EQ(j2.placed, 2);
  EXPECT_DOUBLE_EQ(j2.pos_p50_m, 0.001);
  EXPECT_DOUBLE_EQ(j2.pos_max_m, 0.0015);
}

}  // namespace
}  // namespace mmh::sim
