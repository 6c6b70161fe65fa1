// The hardware files: the shipped ones load with the values they say; taught views and the first
// node are read and checked against the site.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "mmh/common/error.hpp"
#include "mmh/mission/task_file.hpp"
#include "robot_link.hpp"

namespace mmh::app {
namespace {

namespace fs = std::filesystem;

TEST(HardwareFile, TheShippedFilesNameTheDdsDriversTheySay) {
  const std::string cfg = MMH_CONFIG_DIR;
  const HardwareFile live = loadHardwareFile(cfg + "/hardware/ros2.yaml", cfg);
  EXPECT_EQ(live.drivers.domain_id, 0);
  EXPECT_FALSE(live.drivers.lockstep);
  EXPECT_DOUBLE_EQ(live.drivers.timeout_s, 5.0);
  ASSERT_EQ(live.drivers.joint_names.size(), 6u);
  EXPECT_EQ(live.drivers.joint_names.front(), "waist");
  EXPECT_EQ(live.robot.arm.dof(), 6);
  EXPECT_TRUE(live.pick_views.empty());
  EXPECT_FALSE(live.dock_offset_B);
  const HardwareFile step = loadHardwareFile(cfg + "/hardware/ros2_lockstep.yaml", cfg);
  EXPECT_TRUE(step.drivers.lockstep);
  EXPECT_DOUBLE_EQ(step.drivers.timeout_s, 60.0);
}

TEST(HardwareFile, ReadsTaughtViewsAndTheFirstNodeAndRefusesAStationTheSiteLacks) {
  const std::string cfg = MMH_CONFIG_DIR;
  const fs::path dir = fs::temp_directory_path() / ("mmh_hw_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "dock.yaml") << mission::dockOffsetYaml({0.002, -0.001});
  const auto write = [&](const std::string& extra) {
    std::ofstream(dir / "hw.yaml") << "robot_file: " << cfg << "/robot.yaml\nsite_file: " << cfg
                                   << "/sites/loop.yaml\ndrivers: {kind: ros2_dds, domain_id: 3}\n"
                                   << extra;
    return (dir / "hw.yaml").string();
  };
  const HardwareFile h =
      loadHardwareFile(write("start_before: junction_1\ntaught_views: {dock: dock.yaml}\n"), cfg);
  EXPECT_EQ(h.drivers.domain_id, 3);
  EXPECT_EQ(h.start_before, "junction_1");
  ASSERT_TRUE(h.dock_offset_B);
  EXPECT_DOUBLE_EQ(h.dock_offset_B->x(), 0.002);
  EXPECT_DOUBLE_EQ(h.dock_offset_B->y(), -0.001);
  try {
    loadHardwareFile(write("taught_views: {pick: {station_x: dock.yaml}}\n"), cfg);
    FAIL() << "a view of an unknown station was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("taught_views.pick.station_x: no station 'station_x'"),
              std::string::npos)
        << e.what();
  }
  try {
    loadHardwareFile(write("start_before: nowhere\n"), cfg);
    FAIL() << "an unknown first node was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("start_before: no node 'nowhere'"), std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mmh::app
