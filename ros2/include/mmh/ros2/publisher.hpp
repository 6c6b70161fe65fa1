#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "mmh/common/geometry.hpp"

namespace mmh::ros2 {

/// What the robot is and does at one cycle, for ROS 2 (REP-103 axes, REP-105 frames).
struct RobotSnapshot {
  double stamp_s = 0.0;                   ///< the odometry's stamp (the robot's monotonic clock)
  Pose2 X_OB;                             ///< odom -> base_link
  double v_mps = 0.0, omega_radps = 0.0;  ///< measured
  double cmd_v_mps = 0.0, cmd_omega_radps = 0.0;           ///< what the loop commanded
  std::vector<std::string> joint_names;                    ///< the arm's, in order
  Eigen::VectorXd q;                                       ///< the arm's joints, rad
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();  ///< base_link -> camera_optical
};

/// The joint names of config/robot.urdf's arm, in the chain's order.
const std::vector<std::string>& urdfJointNames();

/// Publishes the robot on DDS as a ROS 2 robot does (Eclipse Cyclone DDS; ROS 2's names and
/// types on the wire, from idl/ros2_msgs.idl): rt/odom (nav_msgs/Odometry, odom -> base_link),
/// rt/tf (tf2_msgs/TFMessage: odom -> base_link, base_link -> camera_optical), rt/joint_states
/// (sensor_msgs/JointState) and rt/cmd_vel (geometry_msgs/Twist), reliable, keep last 10.
class Ros2Publisher {
 public:
  /// On DDS domain `domain_id` (ROS_DOMAIN_ID); std::runtime_error when DDS cannot start.
  explicit Ros2Publisher(int domain_id = 0);
  ~Ros2Publisher();
  Ros2Publisher(const Ros2Publisher&) = delete;
  Ros2Publisher& operator=(const Ros2Publisher&) = delete;
  void publish(const RobotSnapshot& s);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mmh::ros2
