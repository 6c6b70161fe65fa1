#pragma once
// Cyclone DDS plumbing shared by the publisher, the drivers and the robot's side of the wire
// (internal to mmh_ros2).

#include <dds/dds.h>

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <thread>

#include "mmh/common/camera_model.hpp"
#include "ros2_msgs.h"

namespace cv {
class Mat;
}

namespace mmh::ros2::detail {

// The robot's topics, ROS 2 names on the wire (rt/ + the ROS 2 topic).
inline constexpr const char* kOdomTopic = "rt/odom";
inline constexpr const char* kJointStatesTopic = "rt/joint_states";
inline constexpr const char* kImageTopic = "rt/camera/image_raw";
inline constexpr const char* kCameraInfoTopic = "rt/camera/camera_info";
inline constexpr const char* kCmdVelTopic = "rt/cmd_vel";
/// ros2_controllers' forward_command_controller (a position controller named
/// forward_position_controller): std_msgs/Float64MultiArray, one position per joint.
inline constexpr const char* kJointCommandsTopic = "rt/forward_position_controller/commands";
inline constexpr const char* kGripperCommandTopic = "rt/gripper/command";
inline constexpr const char* kGripperStateTopic = "rt/gripper/state";
inline constexpr const char* kZoomTopic = "rt/camera/zoom";
inline constexpr const char* kClockTopic = "rt/clock";
inline constexpr const char* kSimStepTopic = "rt/mmh/sim/step";
inline constexpr const char* kSimSteppedTopic = "rt/mmh/sim/stepped";

/// How a topic is written or read: reliable or best effort, keep the last `depth` (0: keep all).
struct Qos {
  bool reliable = true;
  int depth = 10;
  bool transient_local = false;  ///< late readers get the last `depth` samples (a latched topic)
};

/// ROS 2's default profile (reliable, keep last 10), and its sensor-data profile (best effort,
/// keep last 5): what a ROS 2 driver publishes with; a best-effort reader matches both.
inline constexpr Qos kRosDefault{true, 10, false};
inline constexpr Qos kSensorData{false, 5, false};
/// Lock-step simulation: every message arrives, none is dropped.
inline constexpr Qos kEveryMessage{true, 0, false};
/// map_server's map: reliable, transient local, keep last 1.
inline constexpr Qos kLatched{true, 1, true};

inline dds_entity_t makeParticipant(int domain_id) {
  const dds_entity_t p =
      dds_create_participant(static_cast<dds_domainid_t>(domain_id), nullptr, nullptr);
  if (p < 0) {
    throw std::runtime_error("DDS: cannot create a participant on domain " +
                             std::to_string(domain_id) + ": " + dds_strretcode(-p));
  }
  return p;
}

inline dds_qos_t* makeQos(const Qos& q) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, q.reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_SECS(1));
  if (q.depth > 0) {
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, q.depth);
  } else {
    dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  }
  if (q.transient_local) dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
  return qos;
}

inline dds_entity_t topicOf(dds_entity_t participant, const char* name,
                            const dds_topic_descriptor_t* type) {
  const dds_entity_t t = dds_create_topic(participant, type, name, nullptr, nullptr);
  if (t < 0) throw std::runtime_error(std::string("DDS: cannot create topic ") + name);
  return t;
}

inline dds_entity_t makeWriter(dds_entity_t participant, const char* name,
                               const dds_topic_descriptor_t* type, const Qos& q = kRosDefault) {
  dds_qos_t* qos = makeQos(q);
  const dds_entity_t w =
      dds_create_writer(participant, topicOf(participant, name, type), qos, nullptr);
  dds_delete_qos(qos);
  if (w < 0) throw std::runtime_error(std::string("DDS: cannot create a writer on ") + name);
  return w;
}

inline dds_entity_t makeReader(dds_entity_t participant, const char* name,
                               const dds_topic_descriptor_t* type, const Qos& q = kRosDefault) {
  dds_qos_t* qos = makeQos(q);
  const dds_entity_t r =
      dds_create_reader(participant, topicOf(participant, name, type), qos, nullptr);
  dds_delete_qos(qos);
  if (r < 0) throw std::runtime_error(std::string("DDS: cannot create a reader on ") + name);
  return r;
}

/// ROS time (builtin_interfaces/Time) of t seconds, to the nanosecond.
inline builtin_interfaces_msg_dds__Time_ stampOf(double t_s) {
  builtin_interfaces_msg_dds__Time_ t;
  const double sec = std::floor(t_s);
  long ns = std::lround((t_s - sec) * 1e9);
  long s = static_cast<long>(sec);
  if (ns >= 1000000000L) {
    ns -= 1000000000L;
    ++s;
  }
  t.sec = static_cast<int32_t>(s);
  t.nanosec = static_cast<uint32_t>(ns);
  return t;
}

inline double secondsOf(const builtin_interfaces_msg_dds__Time_& t) {
  return static_cast<double>(t.sec) + 1e-9 * static_cast<double>(t.nanosec);
}

/// Takes every sample waiting on `reader` and hands each valid one to f (as const T&); the
/// number of valid samples taken.
template <typename T, typename F>
int takeAll(dds_entity_t reader, F&& f) {
  constexpr int kBatch = 16;
  int taken = 0;
  for (;;) {
    void* samples[kBatch] = {nullptr};
    dds_sample_info_t info[kBatch];
    const int n = dds_take(reader, samples, info, kBatch, kBatch);
    if (n <= 0) return taken;
    for (int i = 0; i < n; ++i) {
      if (!info[i].valid_data) continue;
      f(*static_cast<const T*>(samples[i]));
      ++taken;
    }
    dds_return_loan(reader, samples, n);
    if (n < kBatch) return taken;
  }
}

/// Whether every writer has matched a reader within timeout_s (a reliable writer delivers to
/// the readers it has matched).
template <typename... W>
bool waitMatched(double timeout_s, W... writers) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    bool all = true;
    for (const dds_entity_t w : {writers...}) {
      dds_publication_matched_status_t st;
      if (dds_get_publication_matched_status(w, &st) < 0 || st.current_count == 0) all = false;
    }
    if (all) return true;
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

inline char* text(const char* s) { return const_cast<char*>(s); }

/// nav_msgs/Odometry of odom -> base_link: the pose in the floor plane, the twist in base_link.
inline nav_msgs_msg_dds__Odometry_ odometryMsg(double x_m, double y_m, double yaw_rad, double v_mps,
                                               double omega_radps, double stamp_s) {
  nav_msgs_msg_dds__Odometry_ m{};
  m.header.stamp = stampOf(stamp_s);
  m.header.frame_id = text("odom");
  m.child_frame_id = text("base_link");
  m.pose.pose.position = {x_m, y_m, 0.0};
  m.pose.pose.orientation = {0.0, 0.0, std::sin(0.5 * yaw_rad), std::cos(0.5 * yaw_rad)};
  m.twist.twist.linear = {v_mps, 0.0, 0.0};
  m.twist.twist.angular = {0.0, 0.0, omega_radps};
  return m;
}

/// Writes a frame as sensor_msgs/Image (bgr8) and the intrinsics it was taken with as
/// sensor_msgs/CameraInfo (plumb_bob), both stamped stamp_s, frame camera_optical.
void writeImage(dds_entity_t image_writer, dds_entity_t info_writer, const cv::Mat& bgr,
                const CameraIntrinsics& k, double stamp_s);
/// A sensor_msgs/Image in bgr8, rgb8 or mono8 as a CV_8UC3 BGR image; false for another
/// encoding or a size that does not fit its data.
bool readImage(const sensor_msgs_msg_dds__Image_& m, cv::Mat* bgr);

}  // namespace mmh::ros2::detail
