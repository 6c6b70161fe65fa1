#pragma once

#include <string>

namespace mmh::app {

/// `mmh sim-robot`: the built-in simulator as a ROS 2 robot on DDS (mmh::ros2::DdsRobotServer):
/// its drivers' topics published, the robot's commands taken; the commissioning's taught views
/// and the task written for the robot's process (OUT/task.yaml); the world's truth at the end
/// (OUT/truth.json).
struct SimRobotArgs {
  std::string scenario, out = "out/sim_robot";
  long long seed = -1;
  bool varied = false;
  int domain = 0;
  bool lockstep = false;    ///< step only when the robot asks (mmh drive with lockstep: true)
  double timeout_s = 60.0;  ///< lock-step: how long to wait for the robot, then end
  double max_time_s = 0.0;  ///< not lock-step: end after this much simulated time (0: SIGTERM)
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
