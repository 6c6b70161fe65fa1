// The fault profile (config/faults.yaml): each seed draws the same faults every time, within the
// profile's ranges and at about its probabilities; a person crosses the route perpendicular to it
// at one of its strips, setting off when the robot is as far away as the profile says; a wrong key
// is an InputError naming the file and the key.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "mmh/common/error.hpp"
#include "mmh/scenario/campaign.hpp"
#include "mmh/scenario/faults.hpp"

namespace mmh::sim {
namespace {

std::string configPath(const std::string& name) { return std::string(MMH_CONFIG_DIR) + "/" + name; }

TEST(FaultProfile, EachSeedDrawsTheSameFaultsWithinTheProfilesRangesAtItsRates) {
  const Scenario sc = loadScenario(configPath("scenarios/straight.yaml"));
  const FaultProfile p = loadFaultProfile(configPath("faults.yaml"));
  int stalls = 0, walkers = 0, stuck = 0, joints = 0, bursts = 0;
  const int n = 400;
  for (uint64_t seed = 1; seed <= n; ++seed) {
    const Scenario a = withFaults(sc, p, seed), b = withFaults(sc, p, seed);
    EXPECT_EQ(a.faults_injected, b.faults_injected);
    EXPECT_EQ(a.sim.sensor.stalls.size(), b.sim.sensor.stalls.size());
    EXPECT_GE(a.sim.sensor.frame_drop_rate, p.frame_drop_rate.lo);
    EXPECT_LE(a.sim.sensor.frame_drop_rate, p.frame_drop_rate.hi);
    stalls += static_cast<int>(a.sim.sensor.stalls.size());
    stuck += static_cast<int>(a.sim.stuck_wheels.size());
    joints += static_cast<int>(a.sim.joint_stalls.size());
    bursts += static_cast<int>(a.sim.slip_bursts.size());
    for (const CameraStall& c : a.sim.sensor.stalls) {
      EXPECT_GE(c.at_s, p.camera_stall.at_s.lo);
      EXPECT_LE(c.duration_s, p.camera_stall.duration_s.hi);
    }
    for (const JointStall& j : a.sim.joint_stalls) {
      EXPECT_GE(j.joint, 0);
      EXPECT_LT(j.joint, sc.robot.arm.dof());
    }
    for (const Walker& w : a.world.walkers) {
      ++walkers;
      // Across the straight route (the x axis, strips at y = 0): from one side to the other.
      const Eigen::Vector2d mid = 0.5 * (w.from_W + w.to_W);
      EXPECT_NEAR(mid.y(), 0.0, 1e-9);
      EXPECT_NEAR(w.from_W.x(), w.to_W.x(), 1e-9);
      EXPECT_LT(w.from_W.y() * w.to_W.y(), 0.0);
      const double side = std::abs(w.from_W.y());
      EXPECT_GE(side, p.walker_side_m.lo - 1e-9);
      EXPECT_LE(side, p.walker_side_m.hi + 1e-9);
      ASSERT_TRUE(w.trigger_W.has_value());
      EXPECT_NEAR((*w.trigger_W - mid).norm(), 0.0, 1e-9);
      // The trigger: the robot's drive while they walk to the route, plus the lead.
      const double drive = p.robot_speed_mps * side / w.speed_mps;
      EXPECT_GE(w.trigger_radius_m, std::max(0.3, drive + p.walker_lead_m.lo) - 1e-9);
      EXPECT_LE(w.trigger_radius_m, std::max(0.3, drive + p.walker_lead_m.hi) + 1e-9);
    }
  }
  // At the profile's probabilities: 3 sigma of a binomial of 400.
  const auto near = [&](int k, double prob) {
    return std::abs(k - n * prob) <= 3.0 * std::sqrt(n * prob * (1 - prob));
  };
  EXPECT_TRUE(near(stalls, p.camera_stall.probability)) << stalls;
  EXPECT_TRUE(near(stuck, p.stuck_wheel.probability)) << stuck;
  EXPECT_TRUE(near(joints, p.joint_stall.probability)) << joints;
  EXPECT_TRUE(near(bursts, p.slip_burst.probability)) << bursts;
  EXPECT_TRUE(near(walkers, p.walker_probability)) << walkers;
}

TEST(FaultProfile, TheScenariosOwnVariationsDrawTheSameWithAndWithoutIt) {
  const Scenario sc = loadScenario(configPath("scenarios/obstacle_on_path.yaml"));
  const FaultProfile p = loadFaultProfile(configPath("faults.yaml"));
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const Scenario v = varied(sc, seed), f = withFaults(varied(sc, seed), p, seed);
    EXPECT_EQ(v.X_WB0.x, f.X_WB0.x);
    EXPECT_EQ(v.world.illumination, f.world.illumination);
    EXPECT_EQ(v.world.solids.front().X_WS.x, f.world.solids.front().X_WS.x);
    EXPECT_EQ(v.sim.wheel_slip_sigma, f.sim.wheel_slip_sigma);
  }
}

TEST(FaultProfile, AWrongKeyNamesTheFileAndTheKey) {
  const std::string path = ::testing::TempDir() + "/bad_faults.yaml";
  {
    std::ofstream f(path);
    f << "camera_stall: {probability: 0.3, at_s: [1, 20], duration_s: [0.1, 0.8]}\n"
         "stuck_whele: {probability: 0.2, at_s: [1, 20], duration_s: [0.5, 0.5]}\n";
  }
  try {
    loadFaultProfile(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad_faults.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("stuck_whele"), std::string::npos) << what;
  }
  {
    std::ofstream f(path);
    f << "joint_stall: {probability: 1.5, at_s: [1, 20], duration_s: [0.1, 0.8]}\n";
  }
  try {
    loadFaultProfile(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("probability"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mmh::sim
