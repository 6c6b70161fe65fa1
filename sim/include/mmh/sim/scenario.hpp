#pragma once

#include <string>

#include "mmh/common/geometry.hpp"
#include "mmh/mission/robot_config.hpp"
#include "mmh/sim/simulator.hpp"
#include "mmh/sim/world.hpp"

namespace mmh::sim {

/// A scenario: the robot's system files, the world, the task and the faults to inject.
struct Scenario {
  std::string file;
  std::string name;
  std::string description;
  mission::RobotFiles files;
  mission::RobotConfig robot;  ///< what the onboard software is configured with
  mission::Task task;
  World world;
  SimOptions sim;  ///< seed and faults (slip, camera noise, hand-eye error)
  Pose2 X_WB0;
  std::string start_arm_pose = "navigate";
  double max_time_s = 120.0;
};

/// Reads a scenario and the system files it names (paths relative to the scenario file, defaults
/// ../robot.yaml, ../camera.yaml, ../perception.yaml, ../navigation.yaml, ../site.yaml,
/// ../mission.yaml). Checks that the goal station exists and that its ring in the world carries
/// the station's code. Throws InputError naming file, line and key for anything wrong.
Scenario loadScenario(const std::string& path);

}  // namespace mmh::sim
