#include "mmh/mission/robot_loop.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace mmh::mission {

namespace {

constexpr std::size_t kJointHistory = 64;
constexpr double kRateProbeS = 0.01;  ///< camera turn rate: the rotation over this time

std::string format(const char* fmt, double a, double b = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), fmt, a, b);
  return buf;
}

navigation::MarkObservation toObservation(const perception::Landmark& lm) {
  navigation::MarkObservation o;
  o.type = lm.type == perception::LandmarkType::kRing ? navigation::MarkObservation::Type::kRing
                                                      : navigation::MarkObservation::Type::kStrip;
  o.p_BK = lm.p_BK;
  o.orientation_B_rad = lm.orientation_B_rad;
  o.outer_radius_m = lm.outer_radius_m;
  return o;
}

}  // namespace

void JointHistory::add(const drivers::JointState& s) {
  if (!states_.empty() && s.stamp_s <= states_.back().stamp_s) states_.pop_back();
  states_.push_back(s);
  while (states_.size() > kJointHistory) states_.pop_front();
}

std::optional<Eigen::VectorXd> JointHistory::at(double t_s) const {
  if (states_.empty()) return std::nullopt;
  if (t_s <= states_.front().stamp_s) return states_.front().q;
  for (std::size_t i = 1; i < states_.size(); ++i) {
    const auto& a = states_[i - 1];
    const auto& b = states_[i];
    if (t_s <= b.stamp_s) {
      const double w = (t_s - a.stamp_s) / (b.stamp_s - a.stamp_s);
      return Eigen::VectorXd((1.0 - w) * a.q + w * b.q);
    }
  }
  return states_.back().q;
}

std::optional<Eigen::VectorXd> JointHistory::rateAt(double t_s) const {
  if (states_.size() < 2) return std::nullopt;
  std::size_t i = 1;
  while (i + 1 < states_.size() && states_[i].stamp_s < t_s) ++i;
  const auto& a = states_[i - 1];
  const auto& b = states_[i];
  return Eigen::VectorXd((b.q - a.q) / (b.stamp_s - a.stamp_s));
}

namespace {
/// The task, after validateTask: members built from it may rely on it.
const Task& checkedTask(const Task& task, const RobotConfig& config) {
  if (const std::string e = validateTask(task, config); !e.empty()) {
    throw std::invalid_argument("RobotLoop: " + e);
  }
  return task;
}
}  // namespace

RobotLoop::RobotLoop(const RobotConfig& config, const Task& task, drivers::Camera& camera,
                     drivers::MobileBase& base, drivers::Manipulator& arm)
    : config_(config),
      task_(checkedTask(task, config)),
      camera_(camera),
      base_(base),
      arm_(arm),
      detector_(config.perception.landmarks),
      obstacles_(config.perception.obstacles),
      map_(config.map),
      tracker_(config.navigation.tracking),
      approach_(config.navigation.approach, config.site, task_.goal_station) {
  q_drive_ = config_.arm.namedPose(task_.arm_pose);
  config_.arm.checkSize(arm_.joints(), "RobotLoop: the arm driver's joints");
  if (config_.navigation.gaze.enabled) {
    gaze_.emplace(config_.arm, q_drive_, config_.base, config_.navigation.gaze);
  }
}

double RobotLoop::cameraTurnRate(double t_s) const {
  const auto q = joints_.at(t_s);
  const auto dq = joints_.rateAt(t_s);
  if (!q || !dq) return arm_.moving() ? std::numeric_limits<double>::infinity() : 0.0;
  const Eigen::Matrix3d R0 = config_.arm.cameraPose(*q).linear();
  const Eigen::Matrix3d R1 = config_.arm.cameraPose(*q + kRateProbeS * *dq).linear();
  return Eigen::AngleAxisd(R0.transpose() * R1).angle() / kRateProbeS;
}

void RobotLoop::look(double t_s) {
  const double dt = last_look_s_ ? t_s - *last_look_s_ : 0.0;
  last_look_s_ = t_s;
  const Mode m = supervisor_.mode();
  double yaw = gaze_->drivingYaw();
  if ((m == Mode::kFollow || m == Mode::kApproach) && !tracker_.curve().empty()) {
    // The tracker projected this very pose onto its curve in this cycle's decide().
    const auto target =
        gazeTarget(tracker_.curve(), tracker_.lastS(), report_.X_OB, gaze_->pivot(),
                   gaze_->lookRadius(), config_.navigation.gaze.ahead_of_last_mark_m);
    if (target) yaw = gaze_->yawFor(*target);
  }
  const double before = gaze_->commanded();
  const Eigen::VectorXd q = gaze_->step(yaw, dt);
  if (gaze_->commanded() != before) arm_.commandJoints(q);
  report_.gaze_yaw_rad = gaze_->commanded() - gaze_->drivingYaw();
}

const perception::GroundProjector& RobotLoop::projectorFor(const Eigen::VectorXd& q) {
  // The camera pose from the arm's nominal kinematics (the truth is never known), rebuilt only
  // when the joints or the zoom changed.
  if (!projector_ || q != projector_q_ || frame_.zoom != projector_zoom_) {
    projector_.emplace(camera_.intrinsics(), config_.arm.cameraPose(q),
                       config_.perception.projection);
    projector_q_ = q;
    projector_zoom_ = frame_.zoom;
  }
  return *projector_;
}

bool RobotLoop::grabFrame(double now_s) {
  bool ok = false;
  try {
    ok = camera_.grab(frame_) && !frame_.bgr.empty() && frame_.bgr.type() == CV_8UC3;
  } catch (const std::exception&) {
    ok = false;  // a driver error is a missing frame; the supervisor decides what follows
  }
  if (ok) {
    ++frames_ok_;
    last_frame_s_ = frame_.stamp_s;
  } else {
    ++frames_failed_;
    if (!last_frame_s_) last_frame_s_ = now_s;  // the blind time counts from the first try
  }
  return ok;
}

void RobotLoop::perceive(const Pose2& X_OB) {
  landmarks_.clear();
  report_.frame_trusted = false;
  const auto q_exposure = joints_.at(frame_.stamp_s);
  if (!q_exposure) return;
  // Frames taken while the arm turns the camera fast are blurred (the gaze turns it slower).
  if (cameraTurnRate(frame_.stamp_s) > config_.navigation.gaze.trust_rate_radps) return;
  const auto& k = camera_.intrinsics();
  if (frame_.bgr.cols != k.width || frame_.bgr.rows != k.height) return;
  const perception::GroundProjector& projector = projectorFor(*q_exposure);
  landmarks_ = detector_.detect(frame_.bgr, projector);
  report_.frame_trusted = true;
  // Obstacles: every pixel that is neither floor nor mark; each column's foot and the free floor
  // before it go into the map in O.
  const auto& columns =
      obstacles_.detect(detector_.filtered(),
                        detector_.markMask(config_.perception.obstacles.mark_margin_px), projector);
  rays_.clear();
  for (const perception::ColumnFoot& c : columns) {
    if (!c.has_floor) continue;
    rays_.push_back({X_OB.apply(c.p_B_near), X_OB.apply(c.p_B_far), c.hasFoot()});
    report_.feet_in_view += c.hasFoot();
  }
  map_.insertFloorRays(rays_);
}

void RobotLoop::decide(const drivers::Odometry& odom, bool camera_ok) {
  const double t = odom.stamp_s;
  const Pose2& X_OB = odom.X_OB;
  if (supervisor_.mode() == Mode::kPrepare) {
    if (arm_.moving()) return;
    supervisor_.request(Mode::kSearch, t, "arm in the '" + task_.arm_pose + "' pose");
  }
  const double blind_s = t - last_frame_s_.value_or(t);
  if (!camera_ok && blind_s > config_.supervisor.camera_timeout_s) {
    supervisor_.request(Mode::kCameraFault, t, format("no camera frame for %.2f s", blind_s));
    return;
  }
  if (!camera_ok && blind_s > config_.supervisor.max_blind_s) {
    if (supervisor_.mode() != Mode::kCameraStall) resume_mode_ = supervisor_.mode();
    supervisor_.request(Mode::kCameraStall, t,
                        format("no camera frame for %.2f s: protective stop", blind_s));
    return;
  }
  if (supervisor_.mode() == Mode::kCameraStall) {
    supervisor_.request(resume_mode_, t, "camera frames again");
  }
  std::vector<navigation::MarkObservation> obs;
  for (const auto& lm : landmarks_) obs.push_back(toObservation(lm));
  const bool had_rays = tracker_.acquired();
  const bool had_goal = approach_.goal() != nullptr;
  tracker_.observe(X_OB, obs);
  approach_.observe(X_OB, obs);
  for (const auto& o : obs) {
    if (o.type == navigation::MarkObservation::Type::kRing) tracker_.markSeen();
  }
  if (const navigation::RingTrack* goal = approach_.goal()) tracker_.setGoalPoint(goal->p_OK);
  const navigation::TrackCommand track = tracker_.update(X_OB);
  const navigation::ApproachCommand appr = approach_.update(X_OB, track.v_mps);
  report_.has_reference = track.has_reference;
  report_.d_m = track.d_m;
  report_.theta_err_rad = track.theta_err_rad;
  report_.stop_remaining_m = appr.stop_remaining_m;
  if (track.status == navigation::TrackStatus::kLost) {
    supervisor_.request(Mode::kLost, t,
                        format("no mark seen for %.1f m", tracker_.travelledSinceMark()));
    return;
  }
  if (appr.arrived) {
    supervisor_.request(Mode::kArrived, t, "stop point of '" + task_.goal_station + "' reached");
    return;
  }
  if (appr.goal_known) {
    if (!had_goal) {
      supervisor_.request(
          Mode::kApproach, t,
          "ring of '" + task_.goal_station +
              format("' identified (outer radius %.3f m)", approach_.goal()->outer_radius_m));
    }
  } else if (track.status == navigation::TrackStatus::kTracking && !had_rays) {
    supervisor_.request(Mode::kFollow, t, "first strip mark");
  }
  report_.v_mps = appr.goal_known ? appr.v_mps : track.v_mps;
  report_.omega_radps = track.omega_radps;
}

const CycleReport& RobotLoop::cycle() {
  const drivers::Odometry odom0 = base_.odometry();
  if (!started_) {
    started_ = true;
    arm_.commandJoints(q_drive_);
  }
  report_ = CycleReport{};
  report_.frame_ok = !finished() && grabFrame(odom0.stamp_s);
  // Joints are read after the grab, so the history brackets the frame's exposure.
  joints_.add(arm_.state());
  if (report_.frame_ok) perceive(odom0.X_OB);
  const drivers::Odometry odom = base_.odometry();
  if (!finished()) decide(odom, report_.frame_ok);
  const bool drive = supervisor_.mode() == Mode::kSearch || supervisor_.mode() == Mode::kFollow ||
                     supervisor_.mode() == Mode::kApproach;
  if (!drive) report_.v_mps = report_.omega_radps = 0.0;
  base_.command(report_.v_mps, report_.omega_radps);
  report_.t_s = odom.stamp_s;
  report_.mode = supervisor_.mode();
  report_.X_OB = odom.X_OB;
  if (gaze_ && supervisor_.mode() != Mode::kPrepare && !finished()) look(odom.stamp_s);
  report_.marks_in_view = static_cast<int>(landmarks_.size());
  return report_;
}

}  // namespace mmh::mission
