#include "mmh/manipulation/stages.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "mmh/manipulation/camera_motion.hpp"

namespace mmh::manipulation {

namespace {
template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;
}  // namespace

ManipulationTask::ManipulationTask(std::string name, std::vector<Stage> stages,
                                   const drivers::ArmModel& arm, const Eigen::Isometry3d& X_EG,
                                   VisualServo::FeatureFn features, const ServoOptions& servo,
                                   const Eigen::VectorXd& q_now)
    : name_(std::move(name)),
      stages_(std::move(stages)),
      arm_(arm),
      X_EG_(X_EG),
      features_(features),
      servo_options_(servo),
      q_(q_now) {
  if (stages_.empty()) status_ = TaskStatus::kDone;
}

const std::string& ManipulationTask::stageName() const {
  static const std::string none;
  if (index_ >= stages_.size())
    return stages_.empty() ? none
                           : std::visit([](const auto& s) -> const std::string& { return s.name; },
                                        stages_.back());
  return std::visit([](const auto& s) -> const std::string& { return s.name; }, stages_[index_]);
}

void ManipulationTask::fail(TaskFailure kind, const std::string& why, StageCommand* out) {
  status_ = TaskStatus::kFailed;
  failure_ = kind;
  out->status = status_;
  out->failure = kind;
  out->cause = why;
}

bool ManipulationTask::moveRelative(const Eigen::Isometry3d& dX_E, StageCommand* out) {
  const auto q = arm_.relativeMove(q_, dX_E);
  if (!q) return false;
  q_ = *q;
  out->q = q_;
  return true;
}

bool ManipulationTask::turnForLook(double roll_rad, StageCommand* out) {
  // The look's turn about the optical axis from the servo's pose, which stays commanded.
  const auto q =
      arm_.relativeMove(q_, endEffectorDisplacement(rollAboutOpticalAxis(roll_rad), arm_.X_EC()));
  if (!q) return false;
  out->q = *q;
  return true;
}

void ManipulationTask::enter(const StageInput& in, StageCommand* out) {
  entered_ = true;
  std::visit(Overloaded{
                 [&](const MoveToJoints& s) {
                   q_ = s.q;
                   out->q = q_;
                   if (s.zoom) out->zoom = s.zoom;
                 },
                 [&](const MoveAlongTool& s) {
                   Eigen::Isometry3d d = Eigen::Isometry3d::Identity();
                   d.translation() = X_EG_.linear() * Eigen::Vector3d(0, 0, s.distance_m);
                   if (!moveRelative(d, out))
                     fail(TaskFailure::kOutOfReach, s.name + " is out of the arm's reach", out);
                 },
                 [&](const Gripper& s) {
                   out->gripper = s.close ? GripperRequest::kClose : GripperRequest::kOpen;
                 },
                 [&](const CheckFixtureFree&) { waiting_since_s_ = in.t_s; },
                 [&](const CheckCamera&) { waiting_since_s_ = in.t_s; },
                 [&](const ServoToView& s) {
                   servo_.emplace(servo_options_, s.reference, features_);
                   waiting_since_s_ = in.t_s;
                   look_phase_ = 0;
                   const double roll = s.reference.dither_roll_rad;
                   if (roll > 0.0 && !turnForLook(-roll, out)) {
                     fail(TaskFailure::kOutOfReach, "the look's turn is out of the arm's reach",
                          out);
                   }
                 },
             },
             stages_[index_]);
}

bool ManipulationTask::nearTheView(const ServoToView& s, const Corners& c, StageCommand* out) {
  const Vector6 f = features_(c, s.reference.features[5]);
  const Vector6& r = s.reference.features;
  const double centre_px = std::hypot(f[0] - r[0], f[1] - r[1]), size_px = std::abs(f[2] - r[2]);
  const double bound_px = *s.max_offset_share * r[2];
  if (centre_px <= bound_px && size_px <= bound_px) return true;
  char b[200];
  std::snprintf(b, sizeof(b),
                " is not in view (a face %.0f px from the taught view's centre and %.0f px off "
                "its size, beyond %.0f px, is not it)",
                centre_px, size_px, bound_px);
  fail(s.not_in_view, s.target + b, out);
  return false;
}

bool ManipulationTask::freshLook(const StageInput& in) {
  // A look: the target in frames exposed after the arm settled, each look used once.
  if (!in.arm_settled || !in.look) return false;
  if (last_look_stamp_s_ && in.look->stamp_s <= *last_look_stamp_s_) return false;
  last_look_stamp_s_ = in.look->stamp_s;
  return true;
}

bool ManipulationTask::runServo(const ServoToView& s, const StageInput& in, StageCommand* out) {
  out->wants_looks = true;
  out->look_target = s.look_target;
  out->look_dither_rad = s.reference.dither_roll_rad;
  if (!freshLook(in)) return false;
  if (in.look->status != FaceLook::Status::kSeen) {
    if (in.t_s - waiting_since_s_ > s.face_timeout_s) {
      fail(s.not_in_view,
           s.target + (in.look->status == FaceLook::Status::kCutByBorder
                           ? " is cut by the image border"
                           : " is not in view"),
           out);
    }
    return false;
  }
  waiting_since_s_ = in.t_s;
  Corners c = in.look->corners_px;
  if (s.max_offset_share && !nearTheView(s, c, out)) return false;
  const double roll = s.reference.dither_roll_rad;
  if (roll > 0.0) {
    // A dithered look: the view turned by -roll, then by +roll, both unturned and averaged.
    c = unrollCorners(c, look_phase_ == 0 ? -roll : roll, s.reference);
    if (look_phase_ == 0) {
      look_first_ = c;
      look_phase_ = 1;
      if (!turnForLook(roll, out))
        fail(TaskFailure::kOutOfReach, "the look's turn is out of the arm's reach", out);
      return false;
    }
    c = inOrderOf(look_first_, c);
    for (int k = 0; k < 4; ++k) c[k] = 0.5 * (c[k] + look_first_[k]);
  }
  const ServoStep st = servo_->step(c);
  out->servo_step = st;
  if (st.behaviour == Behaviour::kConverged) {
    out->servo_converged = true;
    return true;
  }
  if (servo_->iterations() >= s.max_iterations) {
    fail(TaskFailure::kNotConverged,
         "the servo did not converge in " + std::to_string(s.max_iterations) + " looks", out);
    return false;
  }
  if (!moveRelative(endEffectorDisplacement(displacement(st), arm_.X_EC()), out)) {
    fail(TaskFailure::kOutOfReach, "the servo's move is out of the arm's reach", out);
    return false;
  }
  look_phase_ = 0;
  if (roll > 0.0 && !turnForLook(-roll, out)) {
    fail(TaskFailure::kOutOfReach, "the look's turn is out of the arm's reach", out);
  }
  return false;
}

bool ManipulationTask::runCheck(const CheckFixtureFree& s, const StageInput& in,
                                StageCommand* out) {
  out->wants_looks = true;
  out->look_target = LookTarget::kFixture;
  if (!freshLook(in)) return false;
  if (in.look->status != FaceLook::Status::kSeen) {
    if (in.t_s - waiting_since_s_ > s.timeout_s) {
      fail(TaskFailure::kNotInView, "the place fixture is not in view", out);
    }
    return false;
  }
  if (in.look->fill < s.min_fill) {
    char b[128];
    std::snprintf(b, sizeof(b),
                  "the place fixture is occupied: %.0f%% of its plate seen (free: at least %.0f%%)",
                  100.0 * in.look->fill, 100.0 * s.min_fill);
    fail(TaskFailure::kOccupied, b, out);
    return false;
  }
  return true;
}

bool ManipulationTask::runCameraCheck(const CheckCamera& s, const StageInput& in,
                                      StageCommand* out) {
  out->wants_looks = true;
  out->look_target = LookTarget::kCheckPlate;
  if (!freshLook(in)) return false;
  if (in.look->status != FaceLook::Status::kSeen) {
    if (in.t_s - waiting_since_s_ > s.timeout_s) {
      fail(TaskFailure::kCameraMoved,
           std::string("the deck's check plate is ") +
               (in.look->status == FaceLook::Status::kCutByBorder ? "cut by the image border"
                                                                  : "not in view") +
               " from the deck's look: the camera has moved on its mount since teaching",
           out);
    }
    return false;
  }
  const Corners c = inOrderOf(s.taught_px, in.look->corners_px);
  double shift_px = 0.0;
  for (int k = 0; k < 4; ++k) shift_px = std::max(shift_px, (c[k] - s.taught_px[k]).norm());
  out->camera_check_px = shift_px;
  if (shift_px > s.max_shift_px) {
    char b[200];
    std::snprintf(b, sizeof(b),
                  "the camera has moved on its mount since teaching: the deck's check plate is "
                  "seen %.1f px from its taught view (at most %.1f px); re-teach",
                  shift_px, s.max_shift_px);
    fail(TaskFailure::kCameraMoved, b, out);
    return false;
  }
  return true;
}

bool ManipulationTask::run(const StageInput& in, StageCommand* out) {
  return std::visit(Overloaded{
                        [&](const MoveToJoints&) { return in.arm_settled; },
                        [&](const MoveAlongTool&) { return in.arm_settled; },
                        [&](const Gripper& s) {
                          if (in.gripper == drivers::GripperState::kMoving) return false;
                          if (s.close && in.gripper != drivers::GripperState::kHolding) {
                            fail(TaskFailure::kClosedOnNothing, "the fingers closed on nothing",
                                 out);
                            return false;
                          }
                          return s.close || in.gripper == drivers::GripperState::kOpen;
                        },
                        [&](const ServoToView& s) { return runServo(s, in, out); },
                        [&](const CheckFixtureFree& s) { return runCheck(s, in, out); },
                        [&](const CheckCamera& s) { return runCameraCheck(s, in, out); },
                    },
                    stages_[index_]);
}

StageCommand ManipulationTask::update(const StageInput& in) {
  StageCommand out;
  out.status = status_;
  if (status_ != TaskStatus::kRunning) {
    out.stage = stageName();
    return out;
  }
  // A stage entered this cycle runs from the next one: its commands go out first. A finished
  // stage hands over to the next one in the same cycle.
  if (!entered_) {
    enter(in, &out);
  } else if (run(in, &out)) {
    if (++index_ == stages_.size()) {
      status_ = TaskStatus::kDone;
      out.cause = name_ + " done";
    } else {
      entered_ = false;
      enter(in, &out);
    }
  }
  out.status = status_;
  out.stage = stageName();
  return out;
}

std::vector<Stage> checkFixtureStages(const Eigen::VectorXd& q_top, double top_zoom,
                                      double min_fill) {
  return {MoveToJoints{"to the place's top location, empty", q_top, top_zoom},
          CheckFixtureFree{"the fixture free", min_fill, 2.0}};
}

std::vector<Stage> checkCameraStages(const Eigen::VectorXd& q_look, double zoom,
                                     const Corners& taught_px, double max_shift_px) {
  return {MoveToJoints{"to the deck's look, for the camera check", q_look, zoom},
          CheckCamera{"the camera check", taught_px, max_shift_px, 2.0}};
}

std::vector<Stage> pickStages(const Eigen::VectorXd& q_top, double top_zoom,
                              const ServoReference& reference, int max_iterations,
                              double target_offset_m, double lift_m) {
  return {
      Gripper{"open", false},
      MoveToJoints{"to the top location", q_top, top_zoom},
      ServoToView{"servo onto the taught view", reference, max_iterations, "the workpiece's face",
                  LookTarget::kWorkpiece, 2.0, TaskFailure::kNotInView, std::nullopt},
      MoveAlongTool{"the catch", target_offset_m},
      Gripper{"close", true},
      MoveAlongTool{"the lift", -lift_m},
  };
}

std::vector<Stage> placeStages(const Eigen::VectorXd& q_top, double top_zoom,
                               const ServoReference& reference, int max_iterations, double lower_m,
                               double retreat_m) {
  return {
      MoveToJoints{"to the top location", q_top, top_zoom},
      ServoToView{"servo onto the taught place view", reference, max_iterations,
                  "the place fixture", LookTarget::kFixture, 2.0, TaskFailure::kNotInView,
                  std::nullopt},
      MoveAlongTool{"the lowering", lower_m},
      Gripper{"open", false},
      MoveAlongTool{"the retreat", -retreat_m},
  };
}

std::vector<Stage> stowStages(const Eigen::VectorXd& q_above, double approach_m,
                              const Eigen::VectorXd& q_drive, double drive_zoom) {
  return {
      MoveToJoints{"over the deck", q_above, std::nullopt},
      MoveAlongTool{"onto the deck", approach_m},
      Gripper{"open on the deck", false},
      MoveAlongTool{"off the deck", -approach_m},
      MoveToJoints{"to the driving pose", q_drive, drive_zoom},
  };
}

std::vector<Stage> unstowStages(const Eigen::VectorXd& q_look, double zoom,
                                const ServoReference& reference, int max_iterations,
                                double target_offset_m, double lift_m, double max_offset_share) {
  return {
      Gripper{"open", false},
      MoveToJoints{"over the deck", q_look, zoom},
      ServoToView{"servo onto the deck's taught view", reference, max_iterations,
                  "the workpiece's face on the deck", LookTarget::kWorkpiece, 2.0,
                  TaskFailure::kWorkpieceMissing, max_offset_share},
      MoveAlongTool{"the catch on the deck", target_offset_m},
      Gripper{"close on the deck", true},
      MoveAlongTool{"the lift off the deck", -lift_m},
  };
}

}  // namespace mmh::manipulation
