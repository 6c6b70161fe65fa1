#pragma once

#include <map>
#include <optional>
#include <string>

#include "mmh/manipulation/visual_servo.hpp"
#include "mmh/mission/robot_config.hpp"
#include "mmh/mission/task_file.hpp"
#include "mmh/ros2/dds_robot.hpp"

namespace mmh::app {

/// A hardware file (config/hardware/*.yaml): the robot's system files (`robot_file`,
/// `camera_file`, ..., relative to the file; the config folder's by default), its `drivers:`,
/// and for a robot that takes a fleet manager's orders, what it was taught (`taught_views:
/// {pick: {STATION: FILE}, place: {STATION: FILE}, deck: FILE, check: FILE, dock: FILE}`, files
/// `mmh teach` writes) and where it starts (`start_before`, the first node its marks lead to;
/// `arm_pose`).
struct HardwareFile : mission::TaughtViews {
  mission::RobotConfig robot;
  ros2::DdsDriverOptions drivers;
  std::string start_before, arm_pose = "navigate";
};
/// InputError naming the file, line and key for anything wrong (a view of a station the site does
/// not have, too).
HardwareFile loadHardwareFile(const std::string& path, const std::string& config_dir);

/// `mmh sim-robot`: the built-in simulator as a ROS 2 robot on DDS (mmh::ros2::DdsRobotServer):
/// its drivers' topics published, the robot's commands taken; the commissioning's taught views
/// and the task written for the robot's process (OUT/task.yaml); the world's truth at the end
/// (OUT/truth.json). OUT/hardware.yaml is the hardware file of a robot process on this robot
/// (the scenario's system files, the DDS drivers, the taught views).
struct SimRobotArgs {
  std::string scenario, out = "out/sim_robot";
  long long seed = -1;
  bool varied = false;
  int domain = 0;
  bool lockstep = false;       ///< step only when the robot asks (mmh drive with lockstep: true)
  bool every_station = false;  ///< teach every station with a fixture (for mmh serve --hardware)
  double timeout_s = 60.0;     ///< lock-step: how long to wait for the robot, then end
  double max_time_s = 0.0;     ///< not lock-step: end after this much simulated time (0: SIGTERM)
  bool quiet = false;
};
int simRobotCommand(const SimRobotArgs& a);

/// `mmh drive`: the robot loop on a robot's drivers named by a hardware file (the ROS 2 robot's
/// topics over DDS), running a task file to its end; OUT/summary.json holds the robot's own
/// verdict (a real robot has no ground truth).
struct DriveArgs {
  std::string hardware, task, out = "out/drive";
  bool quiet = false;
};
/// `config_dir`: where the hardware file's system files default to.
int driveCommand(const DriveArgs& a, const std::string& config_dir);

}  // namespace mmh::app
