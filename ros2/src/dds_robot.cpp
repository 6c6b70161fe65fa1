#include "mmh/ros2/dds_robot.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <optional>
#include <thread>

#include "dds_util.hpp"
#include "mmh/common/error.hpp"
#include "mmh/ros2/publisher.hpp"

namespace mmh::ros2 {

using namespace detail;

namespace {

double wallSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

int64_t nanosOf(const builtin_interfaces_msg_dds__Time_& t) {
  return static_cast<int64_t>(t.sec) * 1000000000LL + t.nanosec;
}

drivers::GripperState gripperStateOf(const char* s) {
  const std::string v = s ? s : "";
  if (v == "open") return drivers::GripperState::kOpen;
  if (v == "closed") return drivers::GripperState::kClosed;
  if (v == "holding") return drivers::GripperState::kHolding;
  return drivers::GripperState::kMoving;
}

}  // namespace

DdsDriverOptions loadDdsDriverOptions(const ConfigNode& node) {
  DdsDriverOptions o;
  o.joint_names = urdfJointNames();
  const std::string kind = node.string("kind");
  if (kind != "ros2_dds") node.fail("kind", "unknown driver kind '" + kind + "' (ros2_dds)");
  o.domain_id = node.integerOr("domain_id", 0, 0, 232);
  o.lockstep = node.booleanOr("lockstep", false);
  o.timeout_s = node.numberOr("timeout_s", 5.0, 0.1, 600.0);
  node.finish();
  return o;
}

namespace {

/// The robot's side of the wire: the DDS entities, what was sent and heard.
struct Wire {
  DdsDriverOptions opt;
  CameraConfig cam;
  drivers::ArmModel model;
  dds_entity_t participant = 0;
  dds_entity_t cmd_vel = 0, joint_cmd = 0, gripper_cmd = 0, zoom_cmd = 0, step = 0;
  dds_entity_t odom_r = 0, joints_r = 0, image_r = 0, info_r = 0, gripper_r = 0, stepped_r = 0;
  uint32_t sent_cmd_vel = 0, sent_joints = 0, sent_gripper = 0, sent_zoom = 0;
  uint32_t got_odom = 0, got_joints = 0, got_images = 0, got_infos = 0, got_gripper = 0;

  std::optional<drivers::Odometry> odom;
  std::optional<drivers::JointState> joints;
  Eigen::VectorXd velocity;
  std::vector<int> joint_index;  ///< per arm joint, its index in joint_states (built once)
  cv::Mat image;
  double image_stamp_s = 0.0;
  int64_t image_ns = 0;
  bool image_new = false;
  std::map<int64_t, double> info_fx;  ///< the recent camera_infos' fx by stamp
  drivers::GripperState gripper = drivers::GripperState::kOpen;
  double gripper_stamp_s = -1e300;
  bool gripper_pending = false;
  double gripper_cmd_s = 0.0;
  bool arm_pending = false;
  double arm_cmd_s = 0.0;
  Eigen::VectorXd q_cmd;
  double zoom = 1.0;
  double now_s = 0.0;  ///< lock-step: the simulator's time
  struct Stepped {
    double now_s;
    uint32_t odom, joints, images, gripper;
  };
  std::optional<Stepped> stepped;

  void pump() {
    takeAll<nav_msgs_msg_dds__Odometry_>(odom_r, [&](const nav_msgs_msg_dds__Odometry_& m) {
      ++got_odom;
      drivers::Odometry o;
      const auto& q = m.pose.pose.orientation;
      o.X_OB =
          Pose2{m.pose.pose.position.x, m.pose.pose.position.y,
                std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))};
      o.v_mps = m.twist.twist.linear.x;
      o.omega_radps = m.twist.twist.angular.z;
      o.stamp_s = secondsOf(m.header.stamp);
      odom = o;
    });
    takeAll<sensor_msgs_msg_dds__JointState_>(joints_r,
                                              [&](const sensor_msgs_msg_dds__JointState_& m) {
                                                ++got_joints;
                                                readJoints(m);
                                              });
    takeAll<sensor_msgs_msg_dds__CameraInfo_>(info_r,
                                              [&](const sensor_msgs_msg_dds__CameraInfo_& m) {
                                                ++got_infos;
                                                info_fx[nanosOf(m.header.stamp)] = m.k[0];
                                                while (info_fx.size() > 8)
                                                  info_fx.erase(info_fx.begin());
                                              });
    takeAll<sensor_msgs_msg_dds__Image_>(image_r, [&](const sensor_msgs_msg_dds__Image_& m) {
      ++got_images;
      if (!readImage(m, &image)) return;
      image_stamp_s = secondsOf(m.header.stamp);
      image_ns = nanosOf(m.header.stamp);
      image_new = true;
    });
    takeAll<mmh_msgs_msg_dds__GripperState_>(gripper_r,
                                             [&](const mmh_msgs_msg_dds__GripperState_& m) {
                                               ++got_gripper;
                                               gripper = gripperStateOf(m.state);
                                               gripper_stamp_s = secondsOf(m.header.stamp);
                                               if (gripper_stamp_s > gripper_cmd_s)
                                                 gripper_pending = false;
                                             });
    takeAll<mmh_msgs_msg_dds__SimStepped_>(stepped_r, [&](const mmh_msgs_msg_dds__SimStepped_& m) {
      stepped = Stepped{secondsOf(m.now), m.odom, m.joint_states, m.images, m.gripper_states};
    });
  }

  void readJoints(const sensor_msgs_msg_dds__JointState_& m) {
    const int dof = model.dof();
    if (joint_index.empty()) {
      for (int i = 0; i < dof; ++i) {
        int found = -1;
        if (opt.joint_names.empty()) {
          found = i < static_cast<int>(m.position._length) ? i : -1;
        } else {
          for (uint32_t k = 0; k < m.name._length; ++k) {
            if (opt.joint_names[static_cast<std::size_t>(i)] == m.name._buffer[k]) found = k;
          }
        }
        if (found < 0) {
          joint_index.clear();
          return;  // not this arm's joint states (or not all of them): ignored
        }
        joint_index.push_back(found);
      }
    }
    drivers::JointState js;
    js.q.resize(dof);
    Eigen::VectorXd v = Eigen::VectorXd::Zero(dof);
    for (int i = 0; i < dof; ++i) {
      const uint32_t k = static_cast<uint32_t>(joint_index[static_cast<std::size_t>(i)]);
      if (k >= m.position._length) return;
      js.q[i] = m.position._buffer[k];
      if (k < m.velocity._length) v[i] = m.velocity._buffer[k];
    }
    js.stamp_s = secondsOf(m.header.stamp);
    joints = js;
    velocity = v;
    if (js.stamp_s > arm_cmd_s) arm_pending = false;
  }

  /// The newest time the robot has heard of (what a command is stamped against).
  double latest_s() const {
    double t = now_s;
    if (odom) t = std::max(t, odom->stamp_s);
    if (joints) t = std::max(t, joints->stamp_s);
    return t;
  }

  [[noreturn]] void timedOut(const std::string& what) const {
    throw std::runtime_error("DDS robot on domain " + std::to_string(opt.domain_id) + ": " + what +
                             " within " + std::to_string(opt.timeout_s) + " s");
  }

  /// Lock-step: waits for the simulator's answer at time ≥ until_s and every message it names.
  void awaitStep(double until_s) {
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(opt.timeout_s);
    for (;;) {
      pump();
      if (stepped && stepped->now_s >= until_s - 1e-9 && got_odom >= stepped->odom &&
          got_joints >= stepped->joints && got_images >= stepped->images &&
          got_infos >= stepped->images && got_gripper >= stepped->gripper) {
        now_s = stepped->now_s;
        return;
      }
      if (std::chrono::steady_clock::now() > deadline) timedOut("the simulator did not step");
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
  }

  void requestStep(double until_s, bool finished) {
    mmh_msgs_msg_dds__SimStep_ s{};
    s.until = stampOf(until_s);
    s.cmd_vel = sent_cmd_vel;
    s.joint_commands = sent_joints;
    s.gripper_commands = sent_gripper;
    s.zoom_commands = sent_zoom;
    s.finished = finished;
    dds_write(step, &s);
  }
};

class DdsCameraDriver final : public drivers::Camera {
 public:
  explicit DdsCameraDriver(Wire& r) : r_(r) {}
  bool grab(drivers::Frame& frame) override {
    r_.pump();
    if (!r_.opt.lockstep) {
      // At most three frame periods (a missing frame is the supervisor's to handle: the loop
      // must not sit on the base's last command), and never past the timeout.
      const double wait_s = std::min(r_.opt.timeout_s, 3.0 / std::max(r_.cam.frame_rate_hz, 1.0));
      const auto deadline =
          std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
      while (!r_.image_new && std::chrono::steady_clock::now() < deadline) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        r_.pump();
      }
    }
    if (!r_.image_new) return false;
    if (!r_.opt.lockstep) {
      // Its camera_info may follow it on another topic: a moment for it.
      for (int i = 0; i < 50 && !r_.info_fx.count(r_.image_ns); ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        r_.pump();
      }
    }
    r_.image_new = false;
    r_.image.copyTo(frame.bgr);
    frame.stamp_s = r_.image_stamp_s;
    frame.zoom = r_.zoom;
    if (const auto it = r_.info_fx.find(r_.image_ns); it != r_.info_fx.end()) {
      const double z = it->second / r_.cam.wide.fx;
      if (std::abs(z - r_.zoom) > 1e-9 * r_.zoom) frame.zoom = z;
    }
    return true;
  }
  CameraIntrinsics intrinsics() const override { return r_.cam.atZoom(r_.zoom); }
  void setZoom(double z) override {
    const double next = std::clamp(z, r_.cam.zoom_min, r_.cam.zoom_max);
    if (next == r_.zoom) return;
    r_.zoom = next;
    std_msgs_msg_dds__Float64_ m{next};
    dds_write(r_.zoom_cmd, &m);
    ++r_.sent_zoom;
  }
  double zoom() const override { return r_.zoom; }

 private:
  Wire& r_;
};

class DdsBaseDriver final : public drivers::MobileBase {
 public:
  explicit DdsBaseDriver(Wire& r) : r_(r) {}
  void command(double v, double w) override {
    geometry_msgs_msg_dds__Twist_ m{};
    m.linear = {v, 0.0, 0.0};
    m.angular = {0.0, 0.0, w};
    dds_write(r_.cmd_vel, &m);
    ++r_.sent_cmd_vel;
  }
  drivers::Odometry odometry() const override {
    r_.pump();
    return r_.odom.value_or(drivers::Odometry{});
  }

 private:
  Wire& r_;
};

class DdsArmDriver final : public drivers::Manipulator {
 public:
  explicit DdsArmDriver(Wire& r) : r_(r) {}
  drivers::JointState state() const override {
    r_.pump();
    if (r_.joints) return *r_.joints;
    return {Eigen::VectorXd::Zero(r_.model.dof()), r_.latest_s()};
  }
  void commandJoints(const Eigen::VectorXd& q) override {
    r_.model.checkSize(q, "DdsRobot arm: commandJoints");
    const Eigen::VectorXd target = q.cwiseMax(r_.model.lower()).cwiseMin(r_.model.upper());
    r_.pump();
    if (r_.q_cmd.size() == target.size() && r_.q_cmd == target) return;  // already on its way
    r_.q_cmd = target;
    std::vector<double> data(target.data(), target.data() + target.size());
    std_msgs_msg_dds__Float64MultiArray_ m{};
    m.data._maximum = m.data._length = static_cast<uint32_t>(data.size());
    m.data._buffer = data.data();
    dds_write(r_.joint_cmd, &m);
    ++r_.sent_joints;
    r_.arm_pending = true;
    r_.arm_cmd_s = r_.latest_s();
  }
  bool moving() const override {
    r_.pump();
    if (r_.arm_pending) return true;
    return r_.velocity.size() > 0 && r_.velocity.cwiseAbs().maxCoeff() > 0.0;
  }
  const drivers::ArmModel& model() const override { return r_.model; }

 private:
  Wire& r_;
};

class DdsGripperDriver final : public drivers::Gripper {
 public:
  explicit DdsGripperDriver(Wire& r) : r_(r) {}
  void open() override { command(false); }
  void close() override { command(true); }
  drivers::GripperState state() const override {
    r_.pump();
    return r_.gripper_pending ? drivers::GripperState::kMoving : r_.gripper;
  }

 private:
  void command(bool close) {
    mmh_msgs_msg_dds__GripperCommand_ m{close};
    dds_write(r_.gripper_cmd, &m);
    ++r_.sent_gripper;
    r_.pump();
    r_.gripper_pending = true;
    r_.gripper_cmd_s = r_.latest_s();
  }
  Wire& r_;
};

/// Lock-step: the simulator's time, stepped on request; else ROS time, each period slept out on
/// a fixed schedule (as mission::SteadyClock, on the system clock the robot stamps with).
class DdsClock final : public mission::Clock {
 public:
  explicit DdsClock(Wire& r) : r_(r) {}
  double now_s() const override { return r_.opt.lockstep ? r_.now_s : wallSeconds(); }
  void wait(double dt_s) override {
    if (r_.opt.lockstep) {
      const double until = r_.now_s + dt_s;
      r_.requestStep(until, false);
      r_.awaitStep(secondsOf(stampOf(until)));
      return;
    }
    const double now = wallSeconds();
    next_s_ = (next_s_ < 0.0 || next_s_ + dt_s < now) ? now + dt_s : next_s_ + dt_s;
    std::this_thread::sleep_for(std::chrono::duration<double>(std::max(0.0, next_s_ - now)));
  }

 private:
  Wire& r_;
  double next_s_ = -1.0;
};

}  // namespace

struct DdsRobot::Impl {
  Wire w;
  DdsCameraDriver camera{w};
  DdsBaseDriver base{w};
  DdsArmDriver arm{w};
  DdsGripperDriver gripper{w};
  DdsClock clock{w};
};

DdsRobot::DdsRobot(const DdsDriverOptions& options, const CameraConfig& camera,
                   const drivers::ArmModel& arm)
    : impl_(std::make_unique<Impl>()) {
  Wire& w = impl_->w;
  w.opt = options;
  w.cam = camera;
  w.model = arm;
  w.zoom = camera.zoom_min;
  if (!options.joint_names.empty() && static_cast<int>(options.joint_names.size()) != arm.dof()) {
    throw InputError("drivers.joint_names: " + std::to_string(options.joint_names.size()) +
                     " names for an arm of " + std::to_string(arm.dof()) + " joints");
  }
  const Qos out = options.lockstep ? kEveryMessage : kRosDefault;
  const Qos in = options.lockstep ? kEveryMessage : kSensorData;
  const dds_entity_t p = w.participant = makeParticipant(options.domain_id);
  w.cmd_vel = makeWriter(p, kCmdVelTopic, &geometry_msgs_msg_dds__Twist__desc, out);
  w.joint_cmd = makeWriter(p, kJointCommandsTopic, &std_msgs_msg_dds__Float64MultiArray__desc, out);
  w.gripper_cmd = makeWriter(p, kGripperCommandTopic, &mmh_msgs_msg_dds__GripperCommand__desc, out);
  w.zoom_cmd = makeWriter(p, kZoomTopic, &std_msgs_msg_dds__Float64__desc, out);
  w.odom_r = makeReader(p, kOdomTopic, &nav_msgs_msg_dds__Odometry__desc, in);
  w.joints_r = makeReader(p, kJointStatesTopic, &sensor_msgs_msg_dds__JointState__desc, in);
  w.image_r = makeReader(p, kImageTopic, &sensor_msgs_msg_dds__Image__desc, in);
  w.info_r = makeReader(p, kCameraInfoTopic, &sensor_msgs_msg_dds__CameraInfo__desc, in);
  w.gripper_r = makeReader(p, kGripperStateTopic, &mmh_msgs_msg_dds__GripperState__desc, in);
  if (options.lockstep) {
    w.step = makeWriter(p, kSimStepTopic, &mmh_msgs_msg_dds__SimStep__desc, kEveryMessage);
    w.stepped_r =
        makeReader(p, kSimSteppedTopic, &mmh_msgs_msg_dds__SimStepped__desc, kEveryMessage);
  }
}

DdsRobot::~DdsRobot() { dds_delete(impl_->w.participant); }

bool DdsRobot::connect() {
  Wire& w = impl_->w;
  const double t = w.opt.timeout_s;
  if (w.opt.lockstep) {
    if (!waitMatched(t, w.cmd_vel, w.joint_cmd, w.gripper_cmd, w.zoom_cmd, w.step)) return false;
    w.requestStep(0.0, false);  // not ahead of the simulator: it answers with its state
    try {
      w.awaitStep(0.0);
    } catch (const std::runtime_error&) {
      return false;
    }
    return w.odom && w.joints;
  }
  if (!waitMatched(t, w.cmd_vel)) return false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(t);
  while (!(w.odom && w.joints)) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    w.pump();
  }
  return true;
}

drivers::Camera& DdsRobot::camera() { return impl_->camera; }
drivers::MobileBase& DdsRobot::base() { return impl_->base; }
drivers::Manipulator& DdsRobot::arm() { return impl_->arm; }
drivers::Gripper& DdsRobot::gripper() { return impl_->gripper; }
mission::Clock& DdsRobot::clock() { return impl_->clock; }

void DdsRobot::finish() {
  Wire& w = impl_->w;
  if (!w.opt.lockstep) return;
  w.requestStep(w.now_s, true);
  for (const dds_entity_t e : {w.cmd_vel, w.joint_cmd, w.gripper_cmd, w.zoom_cmd, w.step}) {
    dds_wait_for_acks(e, DDS_SECS(2));
  }
}

}  // namespace mmh::ros2
