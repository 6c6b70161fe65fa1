#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "mmh/common/camera_model.hpp"
#include "mmh/drivers/arm.hpp"
#include "mmh/drivers/camera.hpp"

namespace mmh::ros2 {

/// The robot's side of the topics DdsRobot reads and writes: what a ROS 2 robot's drivers publish
/// (rt/odom, rt/joint_states with velocities, rt/camera/image_raw + camera_info, rt/gripper/state,
/// rt/clock) and subscribe (rt/cmd_vel, rt/forward_position_controller/commands,
/// rt/gripper/command, rt/camera/zoom). `mmh sim-robot` puts the simulator behind it; a bridge
/// could put a robot's own drivers there.
class DdsRobotServer {
 public:
  struct Options {
    int domain_id = 0;
    bool lockstep = false;  ///< every topic reliable, keep all; answers rt/mmh/sim/step
    std::vector<std::string> joint_names;
  };
  /// std::runtime_error when DDS cannot start.
  explicit DdsRobotServer(const Options& options);
  ~DdsRobotServer();
  DdsRobotServer(const DdsRobotServer&) = delete;
  DdsRobotServer& operator=(const DdsRobotServer&) = delete;

  void publishOdometry(const drivers::Odometry& o);
  /// velocity: rad/s per joint (empty: none sent).
  void publishJoints(const drivers::JointState& js, const Eigen::VectorXd& velocity);
  void publishGripper(drivers::GripperState s, double stamp_s);
  void publishFrame(const drivers::Frame& f, const CameraIntrinsics& k);
  void publishClock(double t_s);

  /// The robot's commands, each topic's in the order sent.
  struct Commands {
    std::vector<std::pair<double, double>> cmd_vel;  ///< (v m/s, omega rad/s)
    std::vector<Eigen::VectorXd> joints;             ///< positions, rad
    std::vector<bool> gripper_close;
    std::vector<double> zoom;
  };
  /// What arrived since the last call (or since the last awaitCommands).
  Commands takeCommands();

  /// Lock-step: the robot asks to advance to until_s once the counts of its commands it names
  /// (since its start) have arrived; `finished` ends the run.
  struct StepRequest {
    double until_s = 0.0;
    uint32_t cmd_vel = 0, joints = 0, gripper = 0, zoom = 0;
    bool finished = false;
  };
  /// The next request, waiting up to timeout_s; nullopt when none came.
  std::optional<StepRequest> nextStep(double timeout_s);
  /// Waits until every command the request names has arrived, and hands them over in order;
  /// false after timeout_s.
  bool awaitCommands(const StepRequest& request, Commands* out, double timeout_s);
  /// Tells the robot the world is at now_s, with the counts of what was published so far.
  void stepped(double now_s);
  /// Whether the state topics' writers have matched a reader within timeout_s.
  bool waitForRobot(double timeout_s);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mmh::ros2
