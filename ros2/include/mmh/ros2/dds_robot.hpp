#pragma once

#include <memory>
#include <string>
#include <vector>

#include "mmh/common/camera_model.hpp"
#include "mmh/common/config.hpp"
#include "mmh/drivers/arm.hpp"
#include "mmh/drivers/camera.hpp"
#include "mmh/mission/executor.hpp"

namespace mmh::ros2 {

/// How the robot's drivers reach a ROS 2 robot over DDS (`drivers:` of a hardware file).
struct DdsDriverOptions {
  int domain_id = 0;  ///< ROS_DOMAIN_ID
  /// Lock-step with a simulator that waits for the robot (`mmh sim-robot --lockstep`): each
  /// period the clock asks it to step (rt/mmh/sim/step) and waits for its answer and for every
  /// message it published; every topic reliable, keep all. Off: a ROS 2 robot that runs on its
  /// own, on ROS time (readers best effort, so they match reliable and sensor-data publishers).
  bool lockstep = false;
  /// How long a step may take (lock-step) and how long connect() waits for the robot's topics;
  /// not lock-step, a grab waits for a new frame three frame periods at most (and not longer).
  double timeout_s = 5.0;
  /// The arm's joint names as joint_states names them, in the chain's order (config/robot.urdf's).
  std::vector<std::string> joint_names;
};

/// Reads `drivers:` (`kind: ros2_dds`, `domain_id`, `lockstep`, `timeout_s`; the joint names are
/// config/robot.urdf's); InputError naming the key.
DdsDriverOptions loadDdsDriverOptions(const ConfigNode& node);

/// The robot's drivers on a ROS 2 robot's topics (ROS 2's names and types on the wire, Cyclone
/// DDS; REP-103/105):
/// - base: writes rt/cmd_vel (geometry_msgs/Twist), reads rt/odom (nav_msgs/Odometry,
///   odom -> base_link);
/// - arm: reads rt/joint_states (sensor_msgs/JointState, by name), writes
///   rt/forward_position_controller/commands (std_msgs/Float64MultiArray: one position per
///   joint, rad, within the nominal model's limits; the controller moves at its own speed). It
///   is moving while a command has not been answered by a newer joint state, or a joint's
///   velocity is not zero;
/// - camera: reads rt/camera/image_raw (sensor_msgs/Image bgr8, rgb8 or mono8) and
///   rt/camera/camera_info (the zoom a frame was taken at, from its fx), writes rt/camera/zoom
///   (std_msgs/Float64); reports the calibrated intrinsics (camera.yaml) at the zoom, as every
///   camera driver of mmh does;
/// - gripper: writes rt/gripper/command (mmh_msgs/GripperCommand), reads rt/gripper/state
///   (mmh_msgs/GripperState);
/// - clock: lock-step, the simulator's (rt/mmh/sim/step, rt/mmh/sim/stepped); else ROS time
///   (the system clock, as the robot's stamps), sleeping out each period.
class DdsRobot {
 public:
  /// std::runtime_error when DDS cannot start.
  DdsRobot(const DdsDriverOptions& options, const CameraConfig& camera,
           const drivers::ArmModel& arm);
  ~DdsRobot();
  DdsRobot(const DdsRobot&) = delete;
  DdsRobot& operator=(const DdsRobot&) = delete;

  /// Waits until the robot's topics are matched and its first odometry and joint state (and,
  /// lock-step, the simulator's first state) have arrived; false after options.timeout_s.
  bool connect();
  drivers::Camera& camera();
  drivers::MobileBase& base();
  drivers::Manipulator& arm();
  drivers::Gripper& gripper();
  mission::Clock& clock();
  /// Lock-step: tells the simulator the robot is done (it applies the last commands and ends).
  void finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mmh::ros2
