#include "mmh/ros2/robot_server.hpp"

#include <chrono>
#include <thread>

#include "dds_util.hpp"

namespace mmh::ros2 {

using namespace detail;

struct DdsRobotServer::Impl {
  Options opt;
  dds_entity_t participant = 0;
  dds_entity_t odom = 0, joints = 0, image = 0, info = 0, gripper = 0, clock = 0, stepped = 0;
  dds_entity_t cmd_vel_r = 0, joints_r = 0, gripper_r = 0, zoom_r = 0, step_r = 0;
  uint32_t sent_odom = 0, sent_joints = 0, sent_images = 0, sent_gripper = 0;
  uint32_t got_cmd_vel = 0, got_joints = 0, got_gripper = 0, got_zoom = 0;
  Commands pending;
  std::vector<StepRequest> requests;

  void pump() {
    got_cmd_vel += static_cast<uint32_t>(takeAll<geometry_msgs_msg_dds__Twist_>(
        cmd_vel_r, [&](const geometry_msgs_msg_dds__Twist_& m) {
          pending.cmd_vel.emplace_back(m.linear.x, m.angular.z);
        }));
    got_joints += static_cast<uint32_t>(takeAll<std_msgs_msg_dds__Float64MultiArray_>(
        joints_r, [&](const std_msgs_msg_dds__Float64MultiArray_& m) {
          pending.joints.push_back(
              Eigen::Map<const Eigen::VectorXd>(m.data._buffer, m.data._length));
        }));
    got_gripper += static_cast<uint32_t>(takeAll<mmh_msgs_msg_dds__GripperCommand_>(
        gripper_r, [&](const mmh_msgs_msg_dds__GripperCommand_& m) {
          pending.gripper_close.push_back(m.close);
        }));
    got_zoom += static_cast<uint32_t>(takeAll<std_msgs_msg_dds__Float64_>(
        zoom_r, [&](const std_msgs_msg_dds__Float64_& m) { pending.zoom.push_back(m.data); }));
    if (step_r) {
      takeAll<mmh_msgs_msg_dds__SimStep_>(step_r, [&](const mmh_msgs_msg_dds__SimStep_& m) {
        requests.push_back({secondsOf(m.until), m.cmd_vel, m.joint_commands, m.gripper_commands,
                            m.zoom_commands, m.finished});
      });
    }
  }
};

DdsRobotServer::DdsRobotServer(const Options& options) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.opt = options;
  const Qos out = options.lockstep ? kEveryMessage : kRosDefault;
  const Qos sensor = options.lockstep ? kEveryMessage : kSensorData;
  const Qos in = options.lockstep ? kEveryMessage : kRosDefault;
  const dds_entity_t p = s.participant = makeParticipant(options.domain_id);
  s.odom = makeWriter(p, kOdomTopic, &nav_msgs_msg_dds__Odometry__desc, out);
  s.joints = makeWriter(p, kJointStatesTopic, &sensor_msgs_msg_dds__JointState__desc, out);
  s.image = makeWriter(p, kImageTopic, &sensor_msgs_msg_dds__Image__desc, sensor);
  s.info = makeWriter(p, kCameraInfoTopic, &sensor_msgs_msg_dds__CameraInfo__desc, sensor);
  s.gripper = makeWriter(p, kGripperStateTopic, &mmh_msgs_msg_dds__GripperState__desc, out);
  s.clock = makeWriter(p, kClockTopic, &rosgraph_msgs_msg_dds__Clock__desc, Qos{true, 1, false});
  s.cmd_vel_r = makeReader(p, kCmdVelTopic, &geometry_msgs_msg_dds__Twist__desc, in);
  s.joints_r = makeReader(p, kJointCommandsTopic, &std_msgs_msg_dds__Float64MultiArray__desc, in);
  s.gripper_r = makeReader(p, kGripperCommandTopic, &mmh_msgs_msg_dds__GripperCommand__desc, in);
  s.zoom_r = makeReader(p, kZoomTopic, &std_msgs_msg_dds__Float64__desc, in);
  if (options.lockstep) {
    s.stepped = makeWriter(p, kSimSteppedTopic, &mmh_msgs_msg_dds__SimStepped__desc, kEveryMessage);
    s.step_r = makeReader(p, kSimStepTopic, &mmh_msgs_msg_dds__SimStep__desc, kEveryMessage);
  }
}

DdsRobotServer::~DdsRobotServer() {
  for (const dds_entity_t w :
       {impl_->odom, impl_->joints, impl_->image, impl_->info, impl_->gripper, impl_->stepped}) {
    if (w) dds_wait_for_acks(w, DDS_SECS(1));
  }
  dds_delete(impl_->participant);
}

void DdsRobotServer::publishOdometry(const drivers::Odometry& o) {
  const nav_msgs_msg_dds__Odometry_ m =
      odometryMsg(o.X_OB.x, o.X_OB.y, o.X_OB.yaw, o.v_mps, o.omega_radps, o.stamp_s);
  dds_write(impl_->odom, &m);
  ++impl_->sent_odom;
}

void DdsRobotServer::publishJoints(const drivers::JointState& js, const Eigen::VectorXd& velocity) {
  std::vector<char*> names;
  for (const std::string& n : impl_->opt.joint_names) names.push_back(text(n.c_str()));
  std::vector<double> q(js.q.data(), js.q.data() + js.q.size());
  std::vector<double> v(velocity.data(), velocity.data() + velocity.size());
  sensor_msgs_msg_dds__JointState_ m{};
  m.header.stamp = stampOf(js.stamp_s);
  m.header.frame_id = text("");
  m.name._maximum = m.name._length = static_cast<uint32_t>(names.size());
  m.name._buffer = names.data();
  m.position._maximum = m.position._length = static_cast<uint32_t>(q.size());
  m.position._buffer = q.data();
  m.velocity._maximum = m.velocity._length = static_cast<uint32_t>(v.size());
  m.velocity._buffer = v.data();
  dds_write(impl_->joints, &m);
  ++impl_->sent_joints;
}

void DdsRobotServer::publishGripper(drivers::GripperState s, double stamp_s) {
  mmh_msgs_msg_dds__GripperState_ m{};
  m.header.stamp = stampOf(stamp_s);
  m.header.frame_id = text("");
  m.state = text(drivers::toString(s));
  dds_write(impl_->gripper, &m);
  ++impl_->sent_gripper;
}

void DdsRobotServer::publishFrame(const drivers::Frame& f, const CameraIntrinsics& k) {
  writeImage(impl_->image, impl_->info, f.bgr, k, f.stamp_s);
  ++impl_->sent_images;
}

void DdsRobotServer::publishClock(double t_s) {
  rosgraph_msgs_msg_dds__Clock_ m{stampOf(t_s)};
  dds_write(impl_->clock, &m);
}

DdsRobotServer::Commands DdsRobotServer::takeCommands() {
  impl_->pump();
  Commands out;
  std::swap(out, impl_->pending);
  return out;
}

std::optional<DdsRobotServer::StepRequest> DdsRobotServer::nextStep(double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    impl_->pump();
    if (!impl_->requests.empty()) {
      const StepRequest r = impl_->requests.front();
      impl_->requests.erase(impl_->requests.begin());
      return r;
    }
    if (std::chrono::steady_clock::now() > deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
}

bool DdsRobotServer::awaitCommands(const StepRequest& r, Commands* out, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  Impl& s = *impl_;
  for (;;) {
    s.pump();
    if (s.got_cmd_vel >= r.cmd_vel && s.got_joints >= r.joints && s.got_gripper >= r.gripper &&
        s.got_zoom >= r.zoom) {
      *out = takeCommands();
      return true;
    }
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
}

void DdsRobotServer::stepped(double now_s) {
  const Impl& s = *impl_;
  mmh_msgs_msg_dds__SimStepped_ m{stampOf(now_s), s.sent_odom, s.sent_joints, s.sent_images,
                                  s.sent_gripper};
  dds_write(impl_->stepped, &m);
}

bool DdsRobotServer::waitForRobot(double timeout_s) {
  const Impl& s = *impl_;
  if (s.opt.lockstep) {
    return waitMatched(timeout_s, s.odom, s.joints, s.image, s.info, s.gripper, s.stepped);
  }
  return waitMatched(timeout_s, s.odom, s.joints);
}

}  // namespace mmh::ros2
