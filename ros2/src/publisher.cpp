#include "mmh/ros2/publisher.hpp"

#include <cmath>
#include <cstring>

#include "dds_util.hpp"

namespace mmh::ros2 {

using detail::stampOf;
using detail::text;

namespace {

geometry_msgs_msg_dds__Quaternion_ quaternionOf(const Eigen::Quaterniond& q) {
  return {q.x(), q.y(), q.z(), q.w()};
}

geometry_msgs_msg_dds__Quaternion_ yawQuaternion(double yaw) {
  return quaternionOf(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())));
}

/// Whether a rate-limited topic is due at t_s (and, if so, marks it sent).
bool due(double hz, double t_s, double* last_s) {
  if (hz <= 0.0) return false;
  if (*last_s > -1e300 && t_s - *last_s < 1.0 / hz - 1e-9) return false;
  *last_s = t_s;
  return true;
}

}  // namespace

const std::vector<std::string>& urdfJointNames() {
  static const std::vector<std::string> names = {"waist",   "shoulder", "elbow",
                                                 "forearm", "wrist",    "flange"};
  return names;
}

CameraInfoFields cameraInfoOf(const CameraIntrinsics& k) {
  CameraInfoFields f{};
  const double K[9] = {k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0};
  const double P[12] = {k.fx, 0.0, k.cx, 0.0, 0.0, k.fy, k.cy, 0.0, 0.0, 0.0, 1.0, 0.0};
  std::memcpy(f.k, K, sizeof K);
  std::memcpy(f.p, P, sizeof P);
  f.d.assign(k.distortion.begin(), k.distortion.end());
  return f;
}

struct Ros2Publisher::Impl {
  PublisherTopics topics;
  dds_entity_t participant = 0;
  dds_entity_t odom = 0, tf = 0, joints = 0, cmd_vel = 0, image = 0, info = 0, map = 0, status = 0;
  double last_camera_s = -1e308, last_map_s = -1e308;
};

Ros2Publisher::Ros2Publisher(int domain_id, const PublisherTopics& topics)
    : impl_(std::make_unique<Impl>()) {
  using namespace detail;
  impl_->topics = topics;
  const dds_entity_t p = impl_->participant = makeParticipant(domain_id);
  if (topics.robot_state) {
    impl_->odom = makeWriter(p, "rt/odom", &nav_msgs_msg_dds__Odometry__desc);
    impl_->tf = makeWriter(p, "rt/tf", &tf2_msgs_msg_dds__TFMessage__desc);
    impl_->joints = makeWriter(p, "rt/joint_states", &sensor_msgs_msg_dds__JointState__desc);
    impl_->cmd_vel = makeWriter(p, "rt/cmd_vel", &geometry_msgs_msg_dds__Twist__desc);
  }
  if (topics.camera_hz > 0.0) {
    impl_->image =
        makeWriter(p, "rt/camera/image_raw", &sensor_msgs_msg_dds__Image__desc, kSensorData);
    impl_->info =
        makeWriter(p, "rt/camera/camera_info", &sensor_msgs_msg_dds__CameraInfo__desc, kSensorData);
  }
  if (topics.map_hz > 0.0) {
    impl_->map = makeWriter(p, "rt/map", &nav_msgs_msg_dds__OccupancyGrid__desc, kLatched);
  }
  impl_->status = makeWriter(p, "rt/mmh/status", &mmh_msgs_msg_dds__RobotStatus__desc);
}

Ros2Publisher::~Ros2Publisher() { dds_delete(impl_->participant); }

void Ros2Publisher::publish(const RobotSnapshot& s) {
  if (!impl_->topics.robot_state) return;
  const builtin_interfaces_msg_dds__Time_ stamp = stampOf(s.stamp_s);
  const nav_msgs_msg_dds__Odometry_ odom =
      detail::odometryMsg(s.X_OB.x, s.X_OB.y, s.X_OB.yaw, s.v_mps, s.omega_radps, s.stamp_s);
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

bool Ros2Publisher::publishCamera(const cv::Mat& bgr, const CameraIntrinsics& k, double stamp_s) {
  if (bgr.empty() || bgr.type() != CV_8UC3 ||
      !due(impl_->topics.camera_hz, stamp_s, &impl_->last_camera_s)) {
    return false;
  }
  detail::writeImage(impl_->image, impl_->info, bgr, k, stamp_s);
  return true;
}

bool Ros2Publisher::publishMap(const mapping::OccupancySlice& slice, double stamp_s) {
  if (slice.width <= 0 || slice.height <= 0 ||
      !due(impl_->topics.map_hz, stamp_s, &impl_->last_map_s)) {
    return false;
  }
  // OccupancyGrid's rows run from the origin (the bottom, smallest y) up; the slice's from the top.
  std::vector<int8_t> data(slice.cells.size());
  const std::size_t w = static_cast<std::size_t>(slice.width);
  for (int r = 0; r < slice.height; ++r) {
    std::memcpy(&data[static_cast<std::size_t>(r) * w],
                &slice.cells[static_cast<std::size_t>(slice.height - 1 - r) * w], w);
  }
  nav_msgs_msg_dds__OccupancyGrid_ g{};
  g.header.stamp = stampOf(stamp_s);
  g.header.frame_id = text("odom");
  g.info.map_load_time = g.header.stamp;
  g.info.resolution = static_cast<float>(slice.resolution_m);
  g.info.width = static_cast<uint32_t>(slice.width);
  g.info.height = static_cast<uint32_t>(slice.height);
  g.info.origin.position = {slice.origin_x_m, slice.origin_y_m, 0.0};
  g.info.origin.orientation = {0.0, 0.0, 0.0, 1.0};
  g.data._maximum = g.data._length = static_cast<uint32_t>(data.size());
  g.data._buffer = data.data();
  dds_write(impl_->map, &g);
  return true;
}

bool Ros2Publisher::mapDue(double stamp_s) const {
  double last = impl_->last_map_s;
  return due(impl_->topics.map_hz, stamp_s, &last);
}

void Ros2Publisher::publishStatus(const StatusSnapshot& s) {
  std::vector<mmh_msgs_msg_dds__Mark_> marks(s.marks.size());
  for (std::size_t i = 0; i < s.marks.size(); ++i) {
    const MarkSeen& m = s.marks[i];
    marks[i] = {text(m.kind.c_str()), m.p_BK.x(), m.p_BK.y(), m.yaw_rad, m.size_m};
  }
  mmh_msgs_msg_dds__RobotStatus_ st{};
  st.header.stamp = stampOf(s.stamp_s);
  st.header.frame_id = text("base_link");
  st.mode = text(s.mode.c_str());
  st.step = text(s.step.c_str());
  st.step_index = s.step_index;
  st.finished = s.finished;
  st.outcome = text(s.outcome.c_str());
  st.marks._maximum = st.marks._length = static_cast<uint32_t>(marks.size());
  st.marks._buffer = marks.data();
  dds_write(impl_->status, &st);
}

}  // namespace mmh::ros2
