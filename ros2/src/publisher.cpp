#include "mmh/ros2/publisher.hpp"

#include <dds/dds.h>

#include <cmath>
#include <stdexcept>

#include "ros2_msgs.h"

namespace mmh::ros2 {

namespace {

builtin_interfaces_msg_dds__Time_ stampOf(double t_s) {
  builtin_interfaces_msg_dds__Time_ t;
  const double sec = std::floor(t_s);
  t.sec = static_cast<int32_t>(sec);
  t.nanosec = static_cast<uint32_t>(std::lround((t_s - sec) * 1e9) % 1000000000L);
  return t;
}

geometry_msgs_msg_dds__Quaternion_ quaternionOf(const Eigen::Quaterniond& q) {
  return {q.x(), q.y(), q.z(), q.w()};
}

geometry_msgs_msg_dds__Quaternion_ yawQuaternion(double yaw) {
  return quaternionOf(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())));
}

char* text(const char* s) { return const_cast<char*>(s); }

}  // namespace

const std::vector<std::string>& urdfJointNames() {
  static const std::vector<std::string> names = {"waist",   "shoulder", "elbow",
                                                 "forearm", "wrist",    "flange"};
  return names;
}

struct Ros2Publisher::Impl {
  dds_entity_t participant = 0;
  dds_entity_t odom = 0, tf = 0, joints = 0, cmd_vel = 0;

  dds_entity_t writer(const char* topic, const dds_topic_descriptor_t* type) {
    const dds_entity_t t = dds_create_topic(participant, type, topic, nullptr, nullptr);
    if (t < 0) throw std::runtime_error(std::string("DDS: cannot create topic ") + topic);
    dds_qos_t* qos = dds_create_qos();
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 10);
    const dds_entity_t w = dds_create_writer(participant, t, qos, nullptr);
    dds_delete_qos(qos);
    if (w < 0) throw std::runtime_error(std::string("DDS: cannot create a writer on ") + topic);
    return w;
  }
};

Ros2Publisher::Ros2Publisher(int domain_id) : impl_(std::make_unique<Impl>()) {
  impl_->participant =
      dds_create_participant(static_cast<dds_domainid_t>(domain_id), nullptr, nullptr);
  if (impl_->participant < 0) {
    throw std::runtime_error("DDS: cannot create a participant on domain " +
                             std::to_string(domain_id) + ": " +
                             dds_strretcode(-impl_->participant));
  }
  impl_->odom = impl_->writer("rt/odom", &nav_msgs_msg_dds__Odometry__desc);
  impl_->tf = impl_->writer("rt/tf", &tf2_msgs_msg_dds__TFMessage__desc);
  impl_->joints = impl_->writer("rt/joint_states", &sensor_msgs_msg_dds__JointState__desc);
  impl_->cmd_vel = impl_->writer("rt/cmd_vel", &geometry_msgs_msg_dds__Twist__desc);
}

Ros2Publisher::~Ros2Publisher() { dds_delete(impl_->participant); }

void Ros2Publisher::publish(const RobotSnapshot& s) {
  const builtin_interfaces_msg_dds__Time_ stamp = stampOf(s.stamp_s);
  nav_msgs_msg_dds__Odometry_ odom{};
  odom.header.stamp = stamp;
  odom.header.frame_id = text("odom");
  odom.child_frame_id = text("base_link");
  odom.pose.pose.position = {s.X_OB.x, s.X_OB.y, 0.0};
  odom.pose.pose.orientation = yawQuaternion(s.X_OB.yaw);
  odom.twist.twist.linear = {s.v_mps, 0.0, 0.0};
  odom.twist.twist.angular = {0.0, 0.0, s.omega_radps};
  dds_write(impl_->odom, &odom);

  geometry_msgs_msg_dds__TransformStamped_ tfs[2]{};
  tfs[0].header.stamp = stamp;
  tfs[0].header.frame_id = text("odom");
  tfs[0].child_frame_id = text("base_link");
  tfs[0].transform.translation = {s.X_OB.x, s.X_OB.y, 0.0};
  tfs[0].transform.rotation = yawQuaternion(s.X_OB.yaw);
  tfs[1].header.stamp = stamp;
  tfs[1].header.frame_id = text("base_link");
  tfs[1].child_frame_id = text("camera_optical");
  tfs[1].transform.translation = {s.X_BC.translation().x(), s.X_BC.translation().y(),
                                  s.X_BC.translation().z()};
  tfs[1].transform.rotation = quaternionOf(Eigen::Quaterniond(s.X_BC.linear()));
  tf2_msgs_msg_dds__TFMessage_ tf{};
  tf.transforms._maximum = tf.transforms._length = 2;
  tf.transforms._buffer = tfs;
  tf.transforms._release = false;
  dds_write(impl_->tf, &tf);

  std::vector<char*> names;
  for (const std::string& n : s.joint_names) names.push_back(const_cast<char*>(n.c_str()));
  std::vector<double> q(s.q.data(), s.q.data() + s.q.size());
  sensor_msgs_msg_dds__JointState_ js{};
  js.header.stamp = stamp;
  js.header.frame_id = text("");
  js.name._maximum = js.name._length = static_cast<uint32_t>(names.size());
  js.name._buffer = names.data();
  js.position._maximum = js.position._length = static_cast<uint32_t>(q.size());
  js.position._buffer = q.data();
  dds_write(impl_->joints, &js);

  geometry_msgs_msg_dds__Twist_ cmd{};
  cmd.linear = {s.cmd_v_mps, 0.0, 0.0};
  cmd.angular = {0.0, 0.0, s.cmd_omega_radps};
  dds_write(impl_->cmd_vel, &cmd);
}

}  // namespace mmh::ros2
