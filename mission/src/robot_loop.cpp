#include "mmh/mission/robot_loop.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace mmh::mission {

namespace {

constexpr std::size_t kJointHistory = 64;
constexpr double kRateProbeS = 0.01;  ///< camera turn rate: the rotation over this time
constexpr int kLookFrames = 4;        ///< frames whose corners a pick's look averages (over both
                                      ///< views of a dithered look)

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
perception::DockingMarkOptions dockingMarkOptions(const RobotConfig& c) {
  perception::DockingMarkOptions o;
  o.band = c.perception.landmarks.band;
  o.morph_kernel_px = c.perception.landmarks.morph_kernel_px;
  o.length_m = c.site.docking.mark_length_m;
  o.width_m = c.site.docking.mark_width_m;
  return o;
}

std::string firstStation(const std::vector<Step>& plan) {
  return plan.empty() ? std::string() : plan.front().station;
}

bool hasStep(const std::vector<Step>& plan, StepKind k) {
  for (const Step& s : plan) {
    if (s.kind == k) return true;
  }
  return false;
}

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
      plan_(planOf(task_)),
      camera_(camera),
      base_(base),
      arm_(arm),
      detector_(config.perception.landmarks),
      obstacles_(config.perception.obstacles),
      map_(config.map),
      tracker_(config.navigation.tracking),
      approach_(config.navigation.approach, config.site, firstStation(plan_)),
      avoidance_(config.navigation.avoidance, config.navigation.tracking, footprintOf(config.base),
                 config.map.resolution_m),
      dock_detector_(dockingMarkOptions(config)),
      quad_detector_(perception::QuadrangleOptions{config.pick.face_band, 3, 300}),
      fixture_detector_(perception::QuadrangleOptions{config.place.fixture_band, 3, 300}) {
  q_drive_ = config_.arm.namedPose(task_.arm_pose);
  if (hasStep(plan_, StepKind::kDock)) {
    look_down_ = lookDownPoses(config_);  // validateTask checked that it exists
    look_down_zoom_ = config_.navigation.docking.look_down_zoom;
  }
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
  const StepKind kind = step().kind;
  if (kind == StepKind::kPick || kind == StepKind::kPlace) {
    report_.frame_trusted = true;
    if (manip_) perceiveFace();
    return;
  }
  const perception::GroundProjector& projector = projectorFor(*q_exposure);
  if (kind == StepKind::kDock && arm_request_ != navigation::ArmRequest::kDrive) {
    perceiveDockingMark(projector);
    return;
  }
  landmarks_ = detector_.detect(frame_.bgr, projector);
  report_.frame_trusted = true;
  // Obstacles: every pixel that is neither floor nor mark; each column's foot and the free floor
  // before it go into the map in O.
  // The floor model learns from the lane just ahead only while the map shows it free: the robot
  // stopped short of an obstacle has it in that lane.
  const cv::Rect lane = config_.perception.obstacles.reference.rect(frame_.bgr.size());
  const auto lane_far = projector.pixelToGround({lane.x + 0.5 * lane.width, 1.0 * lane.y});
  obstacles_.setLaneKnownFree(!lane_far || avoidance_.freeAheadM() + config_.base.frontEdgeX() >
                                               lane_far->x() + 0.1);
  const auto& columns =
      obstacles_.detect(detector_.filtered(),
                        detector_.markMask(config_.perception.obstacles.mark_margin_px), projector);
  rays_.clear();
  for (const perception::ColumnFoot& c : columns) {
    if (!c.has_floor) continue;
    rays_.push_back({X_OB.apply(c.p_B_near), X_OB.apply(c.p_B_far), c.hasFoot()});
    report_.feet_in_view += c.hasFoot();
  }
  // The floor under the robot is free (it stands there): whatever was mapped there (a misplaced
  // foot seen before the robot drove over it) is cleared, so that a detour can start from here.
  const drivers::BaseConfig& b = config_.base;
  const double res = config_.map.resolution_m;
  for (double y = -0.5 * b.width_m; y <= 0.5 * b.width_m + 1e-9; y += 0.5 * res) {
    rays_.push_back({X_OB.apply({b.footprint_center_x_m - 0.5 * b.length_m, y}),
                     X_OB.apply({b.footprint_center_x_m + 0.5 * b.length_m, y}), false});
  }
  map_.insertFloorRays(rays_);
}

void RobotLoop::perceiveDockingMark(const perception::GroundProjector& projector) {
  report_.frame_trusted = true;
  dock_mark_ = dock_detector_.measure(frame_.bgr, projector);
  dock_mark_fresh_ = dock_mark_.found;
  report_.dock_mark_seen = dock_mark_.found;
  if (dock_mark_.found) {
    dock_frame_ = frame_.bgr.clone();
  } else if (dock_mark_.touches_border && dock_still_) {
    // Part of the mark outside the view of the base at rest (not one passing by while it backs
    // up): zoom out a step (applies from the next frame).
    look_down_zoom_ = std::max(config_.camera.zoom_min, 0.8 * look_down_zoom_);
    camera_.setZoom(look_down_zoom_);
  }
}

void RobotLoop::dock(const drivers::Odometry& odom) {
  const double t = odom.stamp_s;
  navigation::DockInput in;
  in.t_s = t;
  in.X_OB = odom.X_OB;
  in.base_still = std::abs(odom.v_mps) < 1e-4 && std::abs(odom.omega_radps) < 1e-4;
  dock_still_ = in.base_still && !arm_.moving();
  in.arm_ready = arm_request_sent_ && !arm_.moving();
  in.p_B_nadir = look_down_->X_BC.translation().head<2>();
  if (docking_->stage() == navigation::DockStage::kCheck && arm_request_sent_ &&
      arm_request_ == navigation::ArmRequest::kDrive && !tracker_.curve().empty()) {
    // The positioning mark in this frame: the ring freshly seen, the strip's axis remembered (the
    // curve's direction at its end through the ring is the chord from the positioning strip).
    for (const auto& lm : landmarks_) {
      if (lm.type != perception::LandmarkType::kRing || lm.p_BK.x() <= 0.0) continue;
      const navigation::Station* s = config_.site.identify(lm.outer_radius_m);
      if (!s || s->name != step().station) continue;
      const Eigen::Vector2d p_OK = odom.X_OB.apply(lm.p_BK);
      double yaw = tracker_.curve().at(tracker_.curve().lastKnotS()).theta_rad;
      // The station's axis: the chord from the positioning strip (ring_ahead_m behind the ring
      // on its centreline) to the ring, once the strip is remembered; marks the path lays on
      // past the ring (a station beside a path that goes on) bend the curve there.
      const Eigen::Vector2d back =
          p_OK - config_.site.docking.ring_ahead_m *
                     Eigen::Vector2d(std::cos(odom.X_OB.yaw), std::sin(odom.X_OB.yaw));
      for (const navigation::PathRay& r : tracker_.rays()) {
        if ((r.p_OK - back).norm() < 0.25)
          yaw = std::atan2((p_OK - r.p_OK).y(), (p_OK - r.p_OK).x());
      }
      const Eigen::Vector2d u(std::cos(yaw), std::sin(yaw));
      const Eigen::Vector2d p_OD = p_OK - config_.site.docking.ring_ahead_m * u;
      in.X_OD_check = Pose2{p_OD.x(), p_OD.y(), yaw};
    }
  }
  if (dock_mark_fresh_) {
    in.mark = navigation::MarkSighting{dock_mark_.p_BD, dock_mark_.yaw_B_rad};
    dock_mark_fresh_ = false;
  }
  const std::size_t events = docking_->events().size();
  const navigation::DockCommand cmd = docking_->update(in);
  if (cmd.arm != arm_request_ || !arm_request_sent_) {
    arm_request_ = cmd.arm;
    arm_request_sent_ = true;
    switch (cmd.arm) {
      case navigation::ArmRequest::kDrive:
        arm_.commandJoints(q_drive_);
        camera_.setZoom(config_.camera.zoom_min);
        break;
      case navigation::ArmRequest::kLookDown:
        arm_.commandJoints(look_down_->q);
        camera_.setZoom(look_down_zoom_);
        break;
      case navigation::ArmRequest::kLookDownReversed:
        arm_.commandJoints(look_down_->q_reversed);
        camera_.setZoom(look_down_zoom_);
        break;
    }
  }
  report_.v_mps = cmd.v_mps;
  report_.omega_radps = cmd.omega_radps;
  const navigation::DockStage st = docking_->stage();
  report_.dock_stage = navigation::toString(st);
  if (docking_->events().size() > events) {
    const std::string& cause = docking_->events().back().cause;
    switch (st) {
      case navigation::DockStage::kDocked:
        finishStep(t, cause);
        break;
      case navigation::DockStage::kFailed:
        supervisor_.request(Mode::kDockFailed, t, cause);
        break;
      case navigation::DockStage::kCheck:
      case navigation::DockStage::kBackUp:
      case navigation::DockStage::kReapproach:
        supervisor_.request(
            arm_request_ == navigation::ArmRequest::kDrive ? Mode::kPosition : Mode::kDock, t,
            cause);
        break;
      default:
        supervisor_.request(Mode::kDock, t, cause);
        break;
    }
  }
}

manipulation::Vector6 servoFeatures(const std::array<Eigen::Vector2d, 4>& c, double hint) {
  std::array<cv::Point2d, 4> p;
  for (int k = 0; k < 4; ++k) p[k] = {c[k].x(), c[k].y()};
  const perception::QuadrangleFeatures f = perception::quadrangleFeatures(p, hint);
  manipulation::Vector6 v;
  v << f.xg_px, f.yg_px, f.size_px, f.ratio_along, f.ratio_across, f.angle_rad;
  return v;
}

void RobotLoop::perceiveFace() {
  // The servo's looks: only frames exposed once the arm had come to rest. A look averages the
  // corners of look_frames_ frames of the resting arm (sensor noise), each frame's matched to
  // the first's.
  if (!manip_wants_looks_ || !arm_still_since_s_ ||
      frame_.stamp_s - *arm_still_since_s_ < config_.pick.settle_s) {
    quad_frames_ = 0;
    return;
  }
  perception::QuadrangleDetector& detector =
      look_target_ == manipulation::LookTarget::kFixture ? fixture_detector_ : quad_detector_;
  const auto q = detector.detect(frame_.bgr);
  if (!q || q->touches_border) {
    manipulation::FaceLook look;
    look.status = q ? manipulation::FaceLook::Status::kCutByBorder
                    : manipulation::FaceLook::Status::kNotInView;
    look.stamp_s = frame_.stamp_s;
    face_look_ = look;
    quad_frames_ = 0;
    return;
  }
  manipulation::Corners now;
  for (int c = 0; c < 4; ++c) now[c] = {q->corners[c].x, q->corners[c].y};
  if (quad_frames_ == 0) {
    quad_sum_ = now;
  } else {
    manipulation::Corners first;
    for (int c = 0; c < 4; ++c) first[c] = quad_sum_[c] / quad_frames_;
    now = manipulation::inOrderOf(first, now);
    for (int c = 0; c < 4; ++c) quad_sum_[c] += now[c];
  }
  if (++quad_frames_ == look_frames_) {
    manipulation::FaceLook look;
    look.status = manipulation::FaceLook::Status::kSeen;
    for (int c = 0; c < 4; ++c) look.corners_px[c] = quad_sum_[c] / look_frames_;
    look.stamp_s = frame_.stamp_s;
    face_look_ = look;
    quad_frames_ = 0;
  }
}

void RobotLoop::failPick(double t_s, const std::string& why) {
  pick_log_.failure = why;
  supervisor_.request(Mode::kGraspFailed, t_s, why);
}

const manipulation::ServoReference* RobotLoop::taughtView(TaughtView v,
                                                          const std::string& station) const {
  const auto& views = taught_[static_cast<int>(v)];
  auto it = views.find(station);
  if (it == views.end()) it = views.find("");
  return it == views.end() ? nullptr : &it->second;
}

void RobotLoop::startManipulation(const char* name, std::vector<manipulation::Stage> stages,
                                  const manipulation::ServoReference& first_view) {
  manip_tasks_.emplace_back(name, std::move(stages), config_.arm, config_.gripper.X_EG,
                            &servoFeatures, config_.servo, arm_.state().q);
  manip_ = &manip_tasks_.back();
  look_target_ = manipulation::LookTarget::kWorkpiece;
  // A dithered look sees the face twice: half the frames each.
  look_frames_ = first_view.dither_roll_rad > 0.0 ? kLookFrames / 2 : kLookFrames;
  face_look_.reset();
  quad_frames_ = 0;
}

void RobotLoop::startPick(double t_s, const std::string& cause) {
  supervisor_.request(Mode::kManipulate, t_s, cause);
  if (!gripper_) return failPick(t_s, "no gripper driver");
  const manipulation::ServoReference* ref = taughtView(TaughtView::kPick, step().station);
  if (!ref) return failPick(t_s, "no taught reference view");
  const auto q_top = pickTopPose(config_);  // validateTask checked it
  const PickOptions& p = config_.pick;
  auto stages = manipulation::pickStages(*q_top, p.top_zoom, *ref, p.max_iterations,
                                         p.target_offset_m, p.lift_m);
  if (!task_.jobs.empty()) {
    // A job: the workpiece onto the deck for the drive (CarryOptions).
    const auto deck = deckPoses(config_);
    auto stow = manipulation::stowStages(deck->q_above, config_.carry.approach_m, q_drive_,
                                         config_.camera.zoom_min);
    stages.insert(stages.end(), stow.begin(), stow.end());
  }
  startManipulation("the pick", std::move(stages), *ref);
}

void RobotLoop::startPlace(double t_s, const std::string& cause) {
  supervisor_.request(Mode::kManipulate, t_s, cause);
  const auto fail = [&](const std::string& why) {
    place_log_.failure = why;
    supervisor_.request(Mode::kPlaceFailed, t_s, why);
  };
  if (!gripper_) return fail("no gripper driver");
  const manipulation::ServoReference* deck = taughtView(TaughtView::kDeck, "");
  const manipulation::ServoReference* ref = taughtView(TaughtView::kPlace, step().station);
  if (!deck) return fail("no taught view of the deck");
  if (!ref) return fail("no taught view of the place fixture");
  const PickOptions& p = config_.pick;
  const auto q_deck = deckPoses(config_);
  auto stages = manipulation::unstowStages(q_deck->q_look, p.top_zoom, *deck, p.max_iterations,
                                           p.target_offset_m, p.lift_m);
  auto place = manipulation::placeStages(*placeTopPose(config_), p.top_zoom, *ref, p.max_iterations,
                                         p.target_offset_m, config_.place.retreat_m);
  stages.insert(stages.end(), place.begin(), place.end());
  stages.push_back(
      manipulation::MoveToJoints{"to the driving pose", q_drive_, config_.camera.zoom_min});
  startManipulation("the place", std::move(stages), *deck);
}

void RobotLoop::manipulate(double t_s) {
  manipulation::StageInput in;
  in.t_s = t_s;
  in.arm_settled = arm_still_since_s_ && t_s - *arm_still_since_s_ >= config_.pick.settle_s;
  in.look = face_look_;
  in.gripper = gripper_->state();
  const manipulation::StageCommand cmd = manip_->update(in);
  manip_wants_looks_ = cmd.wants_looks;
  if (cmd.wants_looks && cmd.look_target != look_target_) {
    // Another servo stage looks at something else: its looks start afresh.
    look_target_ = cmd.look_target;
    look_frames_ = cmd.look_dither_rad > 0.0 ? kLookFrames / 2 : kLookFrames;
    face_look_.reset();
    quad_frames_ = 0;
  }
  PickLog& log = step().kind == StepKind::kPlace ? place_log_ : pick_log_;
  if (cmd.q) {
    arm_.commandJoints(*cmd.q);
    arm_still_since_s_.reset();  // the settle time counts from this command
  }
  if (cmd.zoom) camera_.setZoom(*cmd.zoom);
  if (cmd.gripper == manipulation::GripperRequest::kOpen) gripper_->open();
  if (cmd.gripper == manipulation::GripperRequest::kClose) gripper_->close();
  const auto thumb = [&] {
    cv::Mat small;
    if (!frame_.bgr.empty())
      cv::resize(frame_.bgr, small, cv::Size(160, 120), 0, 0, cv::INTER_AREA);
    return small;
  };
  if (cmd.servo_step) {
    log.steps.push_back(*cmd.servo_step);
    log.views.push_back(thumb());
  }
  if (cmd.servo_converged) {
    log.converged = true;
    log.catch_view = thumb();
  }
  if (cmd.status == manipulation::TaskStatus::kFailed) {
    if (step().kind == StepKind::kPlace) {
      place_log_.failure = cmd.cause;
      return supervisor_.request(Mode::kPlaceFailed, t_s, cmd.cause);
    }
    return failPick(t_s, cmd.cause);
  }
  if (cmd.status == manipulation::TaskStatus::kDone) {
    const int looks = manip_->servo() ? manip_->servo()->iterations() : 0;
    const std::string done = step().kind == StepKind::kPlace ? "workpiece placed"
                             : task_.jobs.empty()            ? "workpiece held and lifted"
                                                  : "workpiece picked and set on the deck";
    finishStep(t_s, done + " after " + std::to_string(looks) + " looks");
  }
}

void RobotLoop::leave(double t_s) {
  // The arm holds the driving pose (the docking's last request, or the stow's last stage): once
  // it is there and still, the robot goes on along the marks towards the next station.
  if (arm_.moving() || !arm_still_since_s_) return;
  const Step& next = plan_[step_ + 1];  // validateTask: a leave is never last
  approach_ = navigation::StationApproach(config_.navigation.approach, config_.site, next.station);
  tracker_.clearGoalPoint();
  avoidance_.reset();
  docking_.reset();
  if (gaze_) gaze_.emplace(config_.arm, q_drive_, config_.base, config_.navigation.gaze);
  last_look_s_.reset();
  finishStep(t_s, "the arm in the driving pose; leaving '" + step().station + "'");
}

const Step& RobotLoop::step() const { return plan_[std::min(step_, plan_.size() - 1)]; }

Mode RobotLoop::doneMode(StepKind last) {
  switch (last) {
    case StepKind::kNavigate:
      return Mode::kArrived;
    case StepKind::kDock:
      return Mode::kDocked;
    case StepKind::kPick:
      return Mode::kGrasped;
    case StepKind::kPlace:
    case StepKind::kLeave:
      return Mode::kCompleted;
  }
  return Mode::kCompleted;
}

void RobotLoop::finishStep(double t_s, const std::string& cause) {
  if (step_ + 1 >= plan_.size()) {
    step_ = plan_.size();
    return supervisor_.request(doneMode(plan_.back().kind), t_s, cause);
  }
  ++step_;
  enterStep(t_s, cause);
}

void RobotLoop::enterStep(double t_s, const std::string& cause) {
  const Step& st = step();
  const std::string why = cause + "; " + toString(st.kind) + " '" + st.station + "'";
  manip_ = nullptr;
  switch (st.kind) {
    case StepKind::kNavigate:
      return supervisor_.request(tracker_.acquired() ? Mode::kFollow : Mode::kSearch, t_s, why);
    case StepKind::kDock:
      docking_.emplace(config_.navigation.docking, config_.site.docking,
                       config_.navigation.tracking.steering, t_s);
      arm_request_sent_ = false;
      arm_request_ = navigation::ArmRequest::kDrive;
      return supervisor_.request(Mode::kPosition, t_s, why);
    case StepKind::kPick:
      return startPick(t_s, why);
    case StepKind::kPlace:
      return startPlace(t_s, why);
    case StepKind::kLeave:
      arm_.commandJoints(q_drive_);
      camera_.setZoom(config_.camera.zoom_min);
      arm_still_since_s_.reset();
      return supervisor_.request(Mode::kLeave, t_s, why);
  }
}

void RobotLoop::decide(const drivers::Odometry& odom, bool camera_ok) {
  const double t = odom.stamp_s;
  if (supervisor_.mode() == Mode::kPrepare) {
    if (arm_.moving()) return;
    const std::string cause = "arm in the '" + task_.arm_pose + "' pose; plan: " + describe(plan_);
    if (step().kind != StepKind::kNavigate) return enterStep(t, cause);
    supervisor_.request(Mode::kSearch, t, cause);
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
  switch (step().kind) {
    case StepKind::kNavigate:
      return navigate(odom);
    case StepKind::kDock:
      return dock(odom);
    case StepKind::kPick:
    case StepKind::kPlace:
      return manipulate(t);
    case StepKind::kLeave:
      return leave(t);
  }
}

void RobotLoop::navigate(const drivers::Odometry& odom) {
  const double t = odom.stamp_s;
  const Pose2& X_OB = odom.X_OB;
  const std::string& station = step().station;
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
  // On a detour the robot drives by its map and odometry: the distance without a mark counts
  // from where it rejoins the path.
  if (avoidance_.onDetour()) tracker_.markSeen();
  navigation::TrackCommand track = tracker_.update(X_OB);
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
    report_.v_mps = report_.omega_radps = 0.0;
    return finishStep(t, "stop point of '" + station + "' reached");
  }
  if (avoidance_.onDetour()) {
    // On a detour: the mode stays until the path is rejoined (avoid() decides).
  } else if (appr.goal_known) {
    if (!had_goal) {
      supervisor_.request(
          Mode::kApproach, t,
          "ring of '" + station +
              format("' identified (outer radius %.3f m)", approach_.goal()->outer_radius_m));
    }
  } else if (track.status == navigation::TrackStatus::kTracking && !had_rays) {
    supervisor_.request(Mode::kFollow, t, "first strip mark");
  }
  if (track.status == navigation::TrackStatus::kTracking) avoid(t, X_OB, &track, appr.goal_known);
  if (isTerminal(supervisor_.mode())) return;
  report_.v_mps = appr.goal_known ? approach_.update(X_OB, track.v_mps).v_mps : track.v_mps;
  report_.omega_radps = track.omega_radps;
  report_.on_detour = avoidance_.onDetour();
}

void RobotLoop::avoid(double t_s, const Pose2& X_OB, navigation::TrackCommand* cmd,
                      bool goal_known) {
  const Mode m = supervisor_.mode();
  if (m != Mode::kFollow && m != Mode::kApproach && m != Mode::kAvoid) return;
  navigation::AvoidanceInput in;
  in.t_s = t_s;
  in.X_OB = X_OB;
  in.tracked = &tracker_.curve();
  in.tracked_s_m = tracker_.lastS();
  in.goal_known = goal_known;
  in.map = &map_;
  in.track = *cmd;
  const navigation::AvoidanceCommand out = avoidance_.update(in);
  *cmd = out.track;
  report_.free_ahead_m = out.free_ahead_m;
  report_.vfh_direction_B_rad = out.vfh_direction_B_rad;
  report_.vfh_direction_single_B_rad = out.vfh_direction_single_B_rad;
  switch (out.event) {
    case navigation::AvoidanceEvent::kNone:
      break;
    case navigation::AvoidanceEvent::kDetourPlanned:
      supervisor_.request(Mode::kAvoid, t_s, out.cause);
      break;
    case navigation::AvoidanceEvent::kRejoined:
      supervisor_.request(goal_known ? Mode::kApproach : Mode::kFollow, t_s, out.cause);
      break;
    case navigation::AvoidanceEvent::kBlocked:
      supervisor_.request(Mode::kBlocked, t_s, out.cause);
      break;
  }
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
  if (arm_.moving()) {
    arm_still_since_s_.reset();
  } else if (!arm_still_since_s_) {
    arm_still_since_s_ = odom0.stamp_s;
  }
  if (report_.frame_ok) perceive(odom0.X_OB);
  const drivers::Odometry odom = base_.odometry();
  if (!finished()) decide(odom, report_.frame_ok);
  const Mode m = supervisor_.mode();
  const bool drive = m == Mode::kSearch || m == Mode::kFollow || m == Mode::kApproach ||
                     m == Mode::kAvoid || m == Mode::kPosition || m == Mode::kDock;
  if (!drive) report_.v_mps = report_.omega_radps = 0.0;
  base_.command(report_.v_mps, report_.omega_radps);
  report_.t_s = odom.stamp_s;
  report_.mode = supervisor_.mode();
  report_.X_OB = odom.X_OB;
  if (gaze_ && supervisor_.mode() != Mode::kPrepare && !finished() &&
      step().kind == StepKind::kNavigate) {
    look(odom.stamp_s);
  }
  report_.marks_in_view = static_cast<int>(landmarks_.size());
  return report_;
}

}  // namespace mmh::mission
