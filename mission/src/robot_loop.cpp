#include "mmh/mission/robot_loop.hpp"

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "loop_util.hpp"
#include "mmh/mission/dock_teaching.hpp"

namespace mmh::mission {

using detail::format;

namespace {

constexpr double kRateProbeS = 0.01;     ///< camera turn rate: the rotation over this time
constexpr int kBottomRowsCut = 2;        ///< an obstacle pixel this near the bottom row: cut off
constexpr double kMovingMps = 0.05;      ///< the base drives (for the map's cut-off columns)
constexpr double kCutSpanRadiusM = 1.5;  ///< mapped cells this near the base explain cut columns

std::string firstStation(const std::vector<Step>& plan) {
  return plan.empty() ? std::string() : plan.front().station;
}

bool hasStep(const std::vector<Step>& plan, StepKind k) {
  for (const Step& s : plan) {
    if (s.kind == k) return true;
  }
  return false;
}

/// Whether an obstacle's lowest pixel (u, v) is of the marks' colour (or one of the two above it
/// is): a strip or ring that runs out of the view is not a valid mark, so it stands among the
/// obstacle pixels, but it lies flat on the floor; the protective field leaves it out.
bool markColoured(const cv::Mat& classes, int u, int v) {
  if (classes.empty() || u < 0 || u >= classes.cols) return false;
  for (int r = std::max(0, v - 2); r <= std::min(v, classes.rows - 1); ++r) {
    if (classes.at<uint8_t>(r, u) & perception::kMarkPixel) return true;
  }
  return false;
}

/// The task, after validateTask: members built from it may rely on it.
const Task& checkedTask(const Task& task, const RobotConfig& config) {
  if (const TaskProblem e = validateTask(task, config)) {
    throw std::invalid_argument("RobotLoop: " + e.key + ": " + e.message);
  }
  return task;
}

/// The task of an explicit plan: the driving pose's name (checked), no jobs.
Task planTask(const std::vector<Step>& plan, const RobotConfig& config,
              const std::string& arm_pose) {
  if (!config.arm.hasNamedPose(arm_pose)) {
    throw std::invalid_argument("RobotLoop: arm_pose: no named arm pose '" + arm_pose + "'");
  }
  if (const TaskProblem e = validatePlan(plan, config)) {
    throw std::invalid_argument("RobotLoop: " + e.key + ": " + e.message);
  }
  Task t;
  t.arm_pose = arm_pose;
  t.goal_station = plan.back().station;
  return t;
}
}  // namespace

RobotLoop::RobotLoop(const RobotConfig& config, const Task& task, drivers::Camera& camera,
                     drivers::MobileBase& base, drivers::Manipulator& arm)
    : RobotLoop(config, checkedTask(task, config), planOf(task, config.site), !task.jobs.empty(),
                camera, base, arm) {}

RobotLoop::RobotLoop(const RobotConfig& config, std::vector<Step> plan, drivers::Camera& camera,
                     drivers::MobileBase& base, drivers::Manipulator& arm,
                     const std::string& arm_pose)
    : RobotLoop(config, planTask(plan, config, arm_pose), plan, true, camera, base, arm) {}

TaskProblem RobotLoop::appendSteps(const std::vector<Step>& steps) {
  if (finished()) return {"plan", "the loop has finished its plan"};
  std::vector<Step> longer = plan_;
  longer.insert(longer.end(), steps.begin(), steps.end());
  if (const TaskProblem e = validatePlan(longer, config_)) return e;
  plan_ = std::move(longer);
  if (!look_down_ && hasStep(plan_, StepKind::kDock)) {
    look_down_ = lookDownPoses(config_);
    look_down_zoom_ = config_.navigation.docking.look_down_zoom;
  }
  return {};
}

RobotLoop::RobotLoop(const RobotConfig& config, const Task& task, std::vector<Step> plan,
                     bool carry, drivers::Camera& camera, drivers::MobileBase& base,
                     drivers::Manipulator& arm)
    : config_(config),
      task_(task),
      plan_(std::move(plan)),
      carry_(carry),
      camera_(camera),
      base_(base),
      arm_(arm),
      detector_(config.perception.landmarks),
      obstacles_(config.perception.obstacles),
      self_mask_(config.perception.self_mask),
      map_(config.map),
      tracker_(config.navigation.tracking),
      approach_(config.navigation.approach, config.site, firstStation(plan_)),
      avoidance_(config.navigation.avoidance, config.navigation.tracking, footprintOf(config),
                 config.map.resolution_m),
      field_(config.navigation.protective_field, footprintOf(config)),
      dock_detector_(dockingMarkOptions(config)),
      quad_detector_(perception::QuadrangleOptions{config.pick.face_band, 3, 300}),
      fixture_detector_(perception::QuadrangleOptions{config.place.fixture_band, 3, 300, true}),
      check_detector_(perception::QuadrangleOptions{config.place.fixture_band, 3, 300}) {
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

void RobotLoop::perceive(const Pose2& X_OB, bool base_moving) {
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
  updateSelfMask();
  landmarks_ = detector_.detect(frame_.bgr, projector, &obstacles_.floorModel());
  report_.frame_trusted = true;
  perceiveObstacles(X_OB, projector, base_moving);
  if (learnSelfMask(X_OB)) {
    // The fingers' outline moved in from the search region: the marks beside them count now.
    updateSelfMask();
    landmarks_ = detector_.detect(frame_.bgr, projector, &obstacles_.floorModel());
  }
}

void RobotLoop::updateSelfMask() {
  // The fingers where the robot's model has them: nominal camera mount and tool point, at the
  // opening the gripper reports (open while driving: the load rides on the deck).
  double opening = config_.gripper.max_opening_m;
  if (gripper_ && gripper_->state() == drivers::GripperState::kClosed) opening = 0.0;
  const Eigen::Isometry3d X_CG = config_.arm.X_EC().inverse() * config_.gripper.X_EG;
  std::vector<perception::BodyBox> boxes;
  for (const auto& f : config_.gripper.fingers(opening)) boxes.push_back({X_CG * f.X_GF, f.size_m});
  self_mask_.setGeometry(boxes, camera_.intrinsics());
  detector_.setSelfMask(self_mask_.touching());
  obstacles_.setSelfMask(self_mask_.mask(), self_mask_.revision());
}

bool RobotLoop::learnSelfMask(const Pose2& X_OB) {
  if (self_mask_.learnt() || self_mask_.mask().empty() || obstacles_.floorModel().empty()) {
    return false;
  }
  if (self_learnt_at_O_) {
    const Pose2 d = self_learnt_at_O_->inverse() * X_OB;
    if (std::hypot(d.x, d.y) < 0.03 && std::abs(d.yaw) < 0.02) return false;
  }
  self_learnt_at_O_ = X_OB;
  self_mask_.learn(detector_.filtered(), obstacles_.floorModel(), detector_.classes());
  return true;
}

void RobotLoop::perceiveObstacles(const Pose2& X_OB, const perception::GroundProjector& projector,
                                  bool base_moving) {
  // Obstacles: every pixel that is neither floor nor mark; each column's foot and the free floor
  // before it go into the map in O.
  // The floor model learns from the lane just ahead only while the map shows it free: the robot
  // stopped short of an obstacle has it in that lane.
  const cv::Rect lane = config_.perception.obstacles.reference.rect(frame_.bgr.size());
  const auto lane_far = projector.pixelToGround({lane.x + 0.5 * lane.width, 1.0 * lane.y});
  obstacles_.setLaneKnownFree(!lane_far || avoidance_.freeAheadM() + config_.base.frontEdgeX() >
                                               lane_far->x() + 0.1);
  const auto& columns = obstacles_.detect(
      detector_.filtered(), detector_.markMask(config_.perception.obstacles.mark_margin_px),
      projector, detector_.classes(), detector_.classesFloorRevision());
  rays_.clear();
  feet_B_.clear();
  X_OB_feet_ = X_OB;
  // A column whose obstacle runs out of the image's bottom shows no foot: the obstacle stands on
  // the floor before the view. It goes to the protective field at the outline's front edge (the
  // nearest it can be) and, while the base drives past or towards it, into the map (the floor there
  // is hidden behind or under it). Not while the base stands: a person who stood before the stopped
  // robot would leave cells at the view's near edge that, once the robot drives on, it never sees
  // again (a detour it cannot plan, blocked).
  const int cut_v = base_moving ? frame_.bgr.rows : frame_.bgr.rows - 1 - kBottomRowsCut;
  double near_ahead = -1.0;
  // The mapped cells about the base, in B, for the columns cut off by the image's bottom.
  std::optional<std::vector<Eigen::Vector2d>> mapped_B;
  const Eigen::Vector2d p_B_camera = projector.X_BC().translation().head<2>();
  for (const perception::ColumnFoot& c : columns) {
    if (!c.has_floor) continue;
    if (c.hasFoot() && !markColoured(detector_.classes(), c.u, c.foot_v)) {
      const bool cut = c.foot_v >= frame_.bgr.rows - 1 - kBottomRowsCut;
      navigation::FootSpan f{c.p_B_far, c.p_B_far, std::nullopt};
      if (cut) {
        // Cut off by the image's bottom, the obstacle stands somewhere on the floor before the
        // view: on the column's line of sight, or as near as it can be straight ahead (at the
        // outline's front edge); where a mapped obstacle explains the column, on the line up to
        // it or at its mapped cell (beside the robot, the drum it passes does not hold it).
        const navigation::ProtectiveFieldOptions& o = field_.options();
        if (!mapped_B) {
          mapped_B = standingCellsB(X_OB, kCutSpanRadiusM, o.static_after_s, o.cut_explain_m);
        }
        f = navigation::cutColumnSpan(c.p_B_near, p_B_camera, *mapped_B, o.cut_explain_m);
        if (!f.ahead_B) f.ahead_B = Eigen::Vector2d(field_.frontEdgeX() + 0.01, c.p_B_near.y());
      }
      feet_B_.push_back(f);
    }
    // The farthest the view's near edge lies before the outline, within the robot's width
    // (with the gaze turned, the bottom row meets the floor ahead at a slant).
    if (std::abs(c.p_B_near.y()) <= 0.5 * config_.base.width_m) {
      near_ahead = std::max(near_ahead, c.p_B_near.x() - field_.frontEdgeX());
    }
    if (c.hasFoot() && c.foot_v >= cut_v) continue;
    rays_.push_back({X_OB.apply(c.p_B_near), X_OB.apply(c.p_B_far), c.hasFoot()});
    report_.feet_in_view += c.hasFoot();
  }
  if (near_ahead >= 0.0) blind_m_ = near_ahead;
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

std::vector<Eigen::Vector2d> RobotLoop::standingCellsB(const Pose2& X_OB, double radius_m,
                                                       double static_after_s,
                                                       double joined_m) const {
  // The cells that have stood still, and the newer ones beside them (the same obstacle's side,
  // seen only as the robot comes near it): a person walking leaves their older cells behind them,
  // farther than joined_m after static_after_s.
  const auto updates =
      static_cast<uint64_t>(std::ceil(static_after_s * config_.camera.frame_rate_hz));
  const Eigen::Vector2d p_O(X_OB.x, X_OB.y);
  std::vector<Eigen::Vector2d> cells = map_.occupiedCells(p_O, radius_m, 0.0, updates);
  const std::size_t standing = cells.size();
  for (const Eigen::Vector2d& q : map_.occupiedCells(p_O, radius_m)) {
    for (std::size_t i = 0; i < standing; ++i) {
      if ((cells[i] - q).squaredNorm() <= joined_m * joined_m) {
        cells.push_back(q);  // a standing cell itself is within 0 of itself: included again
        break;
      }
    }
  }
  const Pose2 X_BO = X_OB.inverse();
  for (Eigen::Vector2d& p : cells) p = X_BO.apply(p);
  return cells;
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
      if (dock_offset_B_) docking_->setTaughtOffset(*dock_offset_B_);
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

const CycleReport& RobotLoop::cycle() {
  const drivers::Odometry odom0 = base_.odometry();
  if (!started_) {
    started_ = true;
    arm_.commandJoints(q_drive_);
  }
  report_ = CycleReport{};
  odometry_.add(odom0);
  report_.frame_ok = !finished() && grabFrame(odom0.stamp_s);
  // Joints are read after the grab, so the history brackets the frame's exposure.
  joints_.add(arm_.state());
  if (arm_.moving()) {
    arm_still_since_s_.reset();
  } else if (!arm_still_since_s_) {
    arm_still_since_s_ = odom0.stamp_s;
  }
  if (report_.frame_ok) {
    X_OB_frame_ = odometry_.at(frame_.stamp_s).value_or(odom0.X_OB);
    perceive(X_OB_frame_, std::abs(odom0.v_mps) >= kMovingMps);
  }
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
