// The robot loop's pick and place steps: the manipulation tasks' stages on this cycle's looks
// (robot_loop.hpp, manipulation/stages.hpp).
#include <opencv2/imgproc.hpp>

#include "mmh/mission/robot_loop.hpp"

namespace mmh::mission {

namespace {
constexpr int kLookFrames = 4;  ///< frames whose corners a look averages (over both views of a
                                ///< dithered look)
}  // namespace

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
      look_target_ == manipulation::LookTarget::kFixture      ? fixture_detector_
      : look_target_ == manipulation::LookTarget::kCheckPlate ? check_detector_
                                                              : quad_detector_;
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
  quad_fill_ = quad_frames_ == 0 ? q->fill : std::min(quad_fill_, q->fill);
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
    look.fill = quad_fill_;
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

const RobotLoop::ManipulationPoses* RobotLoop::manipulationPoses() {
  if (!manipulation_poses_) {
    const auto pick = pickTopPose(config_), place = placeTopPose(config_);
    const auto deck = deckPoses(config_);
    manipulation_poses_.emplace();
    if (pick && place && deck) *manipulation_poses_ = ManipulationPoses{*pick, *place, *deck};
  }
  return *manipulation_poses_ ? &**manipulation_poses_ : nullptr;
}

std::optional<manipulation::CheckCamera> RobotLoop::cameraCheck() const {
  const manipulation::ServoReference* check = taughtView(TaughtView::kCheck, "");
  if (!check || !config_.carry.check_plate) return std::nullopt;
  return manipulation::CheckCamera{"the camera check", check->corners_px,
                                   config_.carry.check_plate->max_shift_px, 2.0};
}

void RobotLoop::startPick(double t_s, const std::string& cause) {
  supervisor_.request(Mode::kManipulate, t_s, cause);
  if (!gripper_) return failPick(t_s, "no gripper driver");
  const manipulation::ServoReference* ref = taughtView(TaughtView::kPick, step().station);
  if (!ref) return failPick(t_s, "no taught reference view");
  const ManipulationPoses* poses = manipulationPoses();  // validateTask checked them
  if (!poses) return failPick(t_s, "the pick's or the deck's pose is out of the arm's reach");
  const PickOptions& p = config_.pick;
  // The camera checked first: a camera moved since teaching would servo the fingers off the
  // grasp with every feature converged.
  std::vector<manipulation::Stage> stages;
  if (const auto check = cameraCheck()) {
    stages = manipulation::checkCameraStages(poses->deck.q_look, p.top_zoom, check->taught_px,
                                             check->max_shift_px);
  }
  const auto pick = manipulation::pickStages(poses->pick_top, p.top_zoom, *ref, p.max_iterations,
                                             p.target_offset_m, p.lift_m);
  stages.insert(stages.end(), pick.begin(), pick.end());
  if (carry_) {
    // A job: the workpiece onto the deck for the drive (CarryOptions).
    auto stow = manipulation::stowStages(poses->deck.q_above, config_.carry.approach_m, q_drive_,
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
  const ManipulationPoses* poses = manipulationPoses();
  if (!poses) return fail("the place's or the deck's pose is out of the arm's reach");
  const PickOptions& p = config_.pick;
  // The fixture looked at first, the fingers empty: an occupied one is not placed on.
  auto stages =
      manipulation::checkFixtureStages(poses->place_top, p.top_zoom, config_.place.min_free_fill);
  auto unstow =
      manipulation::unstowStages(poses->deck.q_look, p.top_zoom, *deck, p.max_iterations,
                                 p.target_offset_m, p.lift_m, config_.carry.deck_view_tolerance);
  // The camera checked at the deck's look, where the pick-up from the deck goes anyway (the
  // check plate lies beside the workpiece).
  if (const auto check = cameraCheck()) unstow.insert(unstow.begin() + 2, *check);
  stages.insert(stages.end(), unstow.begin(), unstow.end());
  auto place = manipulation::placeStages(poses->place_top, p.top_zoom, *ref, p.max_iterations,
                                         p.target_offset_m, config_.place.retreat_m);
  stages.insert(stages.end(), place.begin(), place.end());
  stages.push_back(
      manipulation::MoveToJoints{"to the driving pose", q_drive_, config_.camera.zoom_min});
  startManipulation("the place", std::move(stages), *deck);
}

void RobotLoop::manipulationFailed(double t_s, const manipulation::StageCommand& cmd,
                                   PickLog& log) {
  // The failure names its stage ("servo onto the deck's view: ..."): a place runs several.
  const std::string why = cmd.stage.empty() ? cmd.cause : cmd.stage + ": " + cmd.cause;
  if (cmd.failure == manipulation::TaskFailure::kCameraMoved) {
    log.failure = why;
    return supervisor_.request(Mode::kCameraMoved, t_s, "camera moved: " + why);
  }
  if (step().kind == StepKind::kPlace) {
    place_log_.failure = why;
    // The pick-up from the deck closing on nothing, or the deck's look not finding the
    // workpiece: it was lost on the way.
    const bool lost = cmd.failure == manipulation::TaskFailure::kClosedOnNothing ||
                      cmd.failure == manipulation::TaskFailure::kWorkpieceMissing;
    if (cmd.failure == manipulation::TaskFailure::kOccupied) {
      return supervisor_.request(Mode::kPlaceBlocked, t_s, "place blocked: " + why);
    }
    return supervisor_.request(lost ? Mode::kWorkpieceLost : Mode::kPlaceFailed, t_s,
                               lost ? "workpiece lost: " + why : why);
  }
  failPick(t_s, why);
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
  if (cmd.camera_check_px) log.camera_check_px = *cmd.camera_check_px;
  if (cmd.servo_converged) {
    log.converged = true;
    log.catch_view = thumb();
  }
  if (cmd.status == manipulation::TaskStatus::kFailed) return manipulationFailed(t_s, cmd, log);
  if (cmd.status == manipulation::TaskStatus::kDone) {
    const int looks = manip_->servo() ? manip_->servo()->iterations() : 0;
    const std::string done = step().kind == StepKind::kPlace ? "workpiece placed"
                             : !carry_                       ? "workpiece held and lifted"
                                       : "workpiece picked and set on the deck";
    finishStep(t_s, done + " after " + std::to_string(looks) + " looks");
  }
}

}  // namespace mmh::mission
