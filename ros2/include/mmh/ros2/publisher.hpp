#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "mmh/common/camera_model.hpp"
#include "mmh/common/geometry.hpp"
#include "mmh/mapping/obstacle_map.hpp"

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

/// A mark the robot sees in a frame (mmh_msgs/Mark): "strip" or "ring", in base_link.
struct MarkSeen {
  std::string kind;
  Eigen::Vector2d p_BK{0, 0};
  double yaw_rad = 0.0;  ///< the strip's direction (a ring's is 0)
  double size_m = 0.0;   ///< a strip's length, a ring's outer radius
};

/// What the loop does (mmh_msgs/RobotStatus on rt/mmh/status).
struct StatusSnapshot {
  double stamp_s = 0.0;
  std::string mode;  ///< the supervisor's mode ("follow", "dock", ...)
  std::string step;  ///< the plan's step ("navigate to station_a", ...)
  unsigned step_index = 0;
  bool finished = false;
  std::string outcome;  ///< once finished: "completed", "lost", ...
  std::vector<MarkSeen> marks;
};

/// The joint names of config/robot.urdf's arm, in the chain's order.
const std::vector<std::string>& urdfJointNames();

/// Which of the robot's topics a publisher writes.
struct PublisherTopics {
  /// rt/odom, rt/tf, rt/joint_states, rt/cmd_vel: the robot's state, as a ROS 2 robot's drivers
  /// and robot_state_publisher give it. Off when those drivers are the ROS 2 robot's own (the loop
  /// then runs on mmh::ros2::DdsRobot and publishes only what it adds).
  bool robot_state = true;
  double camera_hz = 5.0;  ///< rt/camera/image_raw + camera_info at most this often (0: never)
  double map_hz = 1.0;     ///< rt/map at most this often (0: never)
};

/// Publishes the robot on DDS as a ROS 2 robot does (Eclipse Cyclone DDS; ROS 2's names and
/// types on the wire, from idl/ros2_msgs.idl): rt/odom (nav_msgs/Odometry, odom -> base_link),
/// rt/tf (tf2_msgs/TFMessage: odom -> base_link, base_link -> camera_optical), rt/joint_states
/// (sensor_msgs/JointState) and rt/cmd_vel (geometry_msgs/Twist), reliable, keep last 10;
/// rt/camera/image_raw (sensor_msgs/Image, bgr8) and rt/camera/camera_info
/// (sensor_msgs/CameraInfo, plumb_bob) with the sensor-data profile (best effort, keep last 5);
/// rt/map (nav_msgs/OccupancyGrid of the obstacle slice, frame odom, reliable, transient local:
/// as map_server's latched map); rt/mmh/status (mmh_msgs/RobotStatus).
class Ros2Publisher {
 public:
  /// On DDS domain `domain_id` (ROS_DOMAIN_ID); std::runtime_error when DDS cannot start.
  explicit Ros2Publisher(int domain_id = 0, const PublisherTopics& topics = {});
  ~Ros2Publisher();
  Ros2Publisher(const Ros2Publisher&) = delete;
  Ros2Publisher& operator=(const Ros2Publisher&) = delete;
  /// The robot's state (nothing when topics.robot_state is off).
  void publish(const RobotSnapshot& s);
  /// The frame and the intrinsics it was taken with, unless one went out less than
  /// 1/camera_hz before stamp_s; true when it was published.
  bool publishCamera(const cv::Mat& bgr, const CameraIntrinsics& k, double stamp_s);
  /// The slice (map_server's rows, top first) as an OccupancyGrid (rows from the bottom), unless
  /// one went out less than 1/map_hz before stamp_s; true when it was published.
  bool publishMap(const mapping::OccupancySlice& slice, double stamp_s);
  void publishStatus(const StatusSnapshot& s);
  /// Whether a map would go out at stamp_s (to skip building the slice when not).
  bool mapDue(double stamp_s) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Fills a CameraInfo-shaped record: k (row-major 3x3), p (3x4, no stereo baseline), the
/// plumb_bob distortion (k1 k2 p1 p2 k3), for the drivers and the publisher alike.
struct CameraInfoFields {
  double k[9], p[12];
  std::vector<double> d;
};
CameraInfoFields cameraInfoOf(const CameraIntrinsics& k);

}  // namespace mmh::ros2
