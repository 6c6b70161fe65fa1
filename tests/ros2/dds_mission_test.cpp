// The default mission across two processes over DDS: `mmh sim-robot` (the simulator as a ROS 2
// robot: its drivers' topics, its commissioning's taught views and task file) and `mmh drive`
// (the robot loop on mmh::ros2::DdsRobot, no simulator in its process), lock-step. Graded by the
// simulator's ground truth (truth.json) and the robot's own verdict (summary.json).
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "dds_test_util.hpp"
#include "ros2_msgs.h"

namespace mmh {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

Json readJson(const fs::path& p) {
  std::ifstream in(p);
  return Json::parse(in, nullptr, false);
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(DdsMission, TheTransferDrivenByARobotProcessOnDdsDriversPlacesTheWorkpiece) {
  const int domain = test::ddsOnLoopback();
  const fs::path dir = fs::temp_directory_path() / ("mmh_dds_mission_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string config = MMH_CONFIG_DIR;
  std::ofstream(dir / "hardware.yaml")
      << "robot_file: " << config << "/robot.yaml\ncamera_file: " << config
      << "/camera.yaml\nperception_file: " << config
      << "/perception.yaml\nnavigation_file: " << config
      << "/navigation.yaml\nsite_file: " << config << "/site.yaml\nmission_file: " << config
      << "/mission.yaml\nmapping_file: " << config << "/mapping.yaml\nmanipulation_file: " << config
      << "/manipulation.yaml\ndrivers: {kind: ros2_dds, domain_id: " << domain
      << ", lockstep: true, timeout_s: 120}\n";
  // A viewer on the robot's own topics (what `mmh drive` adds: the loop's status and its map).
  test::DdsPeer viewer(domain);
  const dds_entity_t status = viewer.reader("rt/mmh/status", &mmh_msgs_msg_dds__RobotStatus__desc);
  const dds_entity_t map = viewer.reader("rt/map", &nav_msgs_msg_dds__OccupancyGrid__desc);
  test::Process sim({MMH_BINARY, "sim-robot", config + "/scenarios/transfer_turn90.yaml", "--out",
                     (dir / "sim").string(), "--domain", std::to_string(domain), "--lockstep",
                     "--timeout", "120", "--quiet"},
                    (dir / "sim.log").string());
  ASSERT_GT(sim.pid, 0);
  // The commissioning writes the robot's task file before the simulator waits for the robot.
  for (int i = 0; i < 1200 && !fs::exists(dir / "sim" / "task.yaml"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(fs::exists(dir / "sim" / "task.yaml")) << slurp(dir / "sim.log");
  test::Process robot(
      {MMH_BINARY, "drive", "--hardware", (dir / "hardware.yaml").string(), "--task",
       (dir / "sim" / "task.yaml").string(), "--out", (dir / "robot").string(), "--quiet"},
      (dir / "robot.log").string());
  ASSERT_GT(robot.pid, 0);
  EXPECT_EQ(robot.wait(), 0) << slurp(dir / "robot.log");
  EXPECT_EQ(sim.wait(), 0) << slurp(dir / "sim.log");

  // The robot's own verdict: the whole plan, completed.
  const Json s = readJson(dir / "robot" / "summary.json");
  ASSERT_TRUE(s.is_object()) << slurp(dir / "robot.log");
  EXPECT_EQ(s["outcome"], "completed");
  EXPECT_EQ(s["plan"],
            "navigate(station_a), dock(station_a), pick(station_a), leave(station_a), "
            "navigate(station_c), dock(station_c), place(station_c)");
  EXPECT_GT(s["frames"].get<int>(), 3000);
  // The world's truth: no collision, the workpiece picked and let go on the deck, then placed on
  // fixture_c within twice the 1.12 mm / 0.12 deg measured (README); the robot said it was done.
  const Json t = readJson(dir / "sim" / "truth.json");
  ASSERT_TRUE(t.is_object()) << slurp(dir / "sim.log");
  EXPECT_EQ(t["ended"], "finished");
  EXPECT_EQ(t["collisions"], 0);
  ASSERT_EQ(t["grasps"].size(), 2u);
  EXPECT_TRUE(t["grasps"][0]["holding"].get<bool>());
  ASSERT_EQ(t["releases"].size(), 2u);
  EXPECT_EQ(t["releases"][0]["support"], "deck");
  const Json& place = t["releases"][1];
  EXPECT_EQ(place["support"], "fixture_c");
  EXPECT_LT(place["position_error_m"].get<double>(), 2.3e-3);
  EXPECT_LT(std::abs(place["yaw_error_deg"].get<double>()), 0.25);
  EXPECT_FALSE(t["holding"].get<bool>());
  // The viewer heard the loop: its last status says the plan completed, its map has the
  // obstacles the transfer drove past and free floor, in the odom frame.
  std::vector<mmh_msgs_msg_dds__RobotStatus_> last;
  mmh_msgs_msg_dds__RobotStatus_ st{};
  while (test::takeOne(status, &st, 1)) last.push_back(st);
  ASSERT_FALSE(last.empty()) << "no rt/mmh/status heard";
  EXPECT_TRUE(last.back().finished);
  EXPECT_STREQ(last.back().outcome, "completed");
  nav_msgs_msg_dds__OccupancyGrid_ g{};
  ASSERT_TRUE(test::takeOne(map, &g, 1)) << "no rt/map heard";
  EXPECT_STREQ(g.header.frame_id, "odom");
  int occupied = 0, free_cells = 0;
  for (uint32_t i = 0; i < g.data._length; ++i) {
    occupied += g.data._buffer[i] == 100;
    free_cells += g.data._buffer[i] == 0;
  }
  EXPECT_GT(occupied, 0);
  EXPECT_GT(free_cells, 1000);
  RecordProperty("place_error_mm", std::to_string(1e3 * place["position_error_m"].get<double>()));
  RecordProperty("robot_time_s", std::to_string(s["robot_time_s"].get<double>()));
  fs::remove_all(dir);
}

// The same two processes on ROS 2's own timing: the simulator runs at real time and takes the
// robot's commands as they come, the robot runs on ROS time with best-effort readers (what it
// does on a real ROS 2 robot). The straight route: arrived at station B's stop, no collision.
TEST(DdsMission, OnRealTimeTheRobotProcessDrivesTheStraightRouteToItsStop) {
  const int domain = test::ddsOnLoopback();
  const fs::path dir = fs::temp_directory_path() / ("mmh_dds_realtime_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string config = MMH_CONFIG_DIR;
  test::Process sim(
      {MMH_BINARY, "sim-robot", config + "/scenarios/straight.yaml", "--out",
       (dir / "sim").string(), "--domain", std::to_string(domain), "--max-time", "60", "--quiet"},
      (dir / "sim.log").string());
  ASSERT_GT(sim.pid, 0);
  for (int i = 0; i < 1200 && !fs::exists(dir / "sim" / "task.yaml"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  // The hardware file mmh sim-robot wrote for it: not lock-step.
  ASSERT_NE(slurp(dir / "sim" / "hardware.yaml").find("lockstep: false"), std::string::npos);
  test::Process robot(
      {MMH_BINARY, "drive", "--hardware", (dir / "sim" / "hardware.yaml").string(), "--task",
       (dir / "sim" / "task.yaml").string(), "--out", (dir / "robot").string(), "--quiet"},
      (dir / "robot.log").string());
  EXPECT_EQ(robot.wait(), 0) << slurp(dir / "robot.log");
  EXPECT_EQ(sim.stop(SIGTERM), 0) << slurp(dir / "sim.log");
  const Json s = readJson(dir / "robot" / "summary.json");
  ASSERT_TRUE(s.is_object()) << slurp(dir / "robot.log");
  EXPECT_EQ(s["outcome"], "arrived");
  const Json t = readJson(dir / "sim" / "truth.json");
  ASSERT_TRUE(t.is_object()) << slurp(dir / "sim.log");
  EXPECT_EQ(t["collisions"], 0);
  // Station B's stop: its ring (x 7.4 m) 0.6 m ahead of the front edge, 0.4 m ahead of B.
  EXPECT_NEAR(t["X_WB"][0].get<double>(), 6.4, 0.05);
  EXPECT_NEAR(t["X_WB"][1].get<double>(), 0.0, 0.05);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mmh
