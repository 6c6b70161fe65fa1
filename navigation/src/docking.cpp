#include "mmh/navigation/docking.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>

namespace mmh::navigation {

namespace {

std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char buf[200];
  std::snprintf(buf, sizeof(buf), fmt, a, b, c, d);
  return buf;
}

double sign(double x) { return x < 0.0 ? -1.0 : 1.0; }

/// How far X lies along `start`'s heading from it.
double along(const Pose2& start, const Pose2& X) {
  return (X.x - start.x) * std::cos(start.yaw) + (X.y - start.y) * std::sin(start.yaw);
}

}  // namespace

std::string DockingOptions::validate() const {
  if (lateral_tolerance_m > lateral_check_tolerance_m) {
    return "lateral_tolerance_m must not exceed lateral_check_tolerance_m";
  }
  return {};
}

DockingOptions loadDockingOptions(const ConfigNode& n) {
  DockingOptions o;
  o.settle_s = n.number("settle_s", 0.0, 10.0);
  o.frames = n.integer("frames", 1, 100);
  o.lateral_check_tolerance_m = n.number("lateral_check_tolerance_m", 1e-4, 1.0);
  o.lateral_tolerance_m = n.number("lateral_tolerance_m", 1e-4, 1.0);
  o.max_retries = n.integer("max_retries", 0, 20);
  o.back_up_m = n.number("back_up_m", 0.1, 10.0);
  o.fine_back_up_m = n.numberOr("fine_back_up_m", o.fine_back_up_m, 0.1, 10.0);
  o.approach_speed_mps = n.number("approach_speed_mps", 0.01, 1.0);
  o.decel_mps2 = n.number("decel_mps2", 0.01, 10.0);
  o.look_down_height_m = n.number("look_down_height_m", 0.2, 3.0);
  o.look_down_zoom = n.number("look_down_zoom", 1.0, 100.0);
  o.calibration_move_m = n.number("calibration_move_m", 0.0, 1.0);
  o.caster_settle_m = n.numberOr("caster_settle_m", o.caster_settle_m, 0.0, 0.5);
  o.calibration_base_turn = n.booleanOr("calibration_base_turn", o.calibration_base_turn);
  o.yaw_tolerance_rad = deg2rad(n.number("yaw_tolerance_deg", 1e-3, 10.0));
  o.longitudinal_tolerance_m = n.number("longitudinal_tolerance_m", 1e-5, 0.5);
  o.turn_rate_max_radps = deg2rad(n.number("turn_rate_max_deg_s", 0.1, 90.0));
  o.turn_accel_radps2 = deg2rad(n.number("turn_accel_deg_s2", 0.1, 360.0));
  o.align_speed_mps = n.number("align_speed_mps", 0.001, 1.0);
  o.align_accel_mps2 = n.number("align_accel_mps2", 0.001, 10.0);
  o.min_speed_mps = n.number("min_speed_mps", 0.0, 0.5);
  o.min_turn_rate_radps = deg2rad(n.number("min_turn_rate_deg_s", 0.0, 30.0));
  o.stall_s = n.number("stall_s", 0.1, 60.0);
  o.max_alignments = n.integer("max_alignments", 1, 100);
  o.mark_timeout_s = n.number("mark_timeout_s", 0.1, 120.0);
  if (const auto e = o.validate(); !e.empty()) n.fail("lateral_tolerance_m", e);
  return o;
}

const char* toString(DockStage s) {
  switch (s) {
    case DockStage::kCheck:
      return "check";
    case DockStage::kBackUp:
      return "back_up";
    case DockStage::kReapproach:
      return "reapproach";
    case DockStage::kLookDown:
      return "look_down";
    case DockStage::kCalibrate:
      return "calibrate";
    case DockStage::kAngle:
      return "angle";
    case DockStage::kLongitudinal:
      return "longitudinal";
    case DockStage::kDocked:
      return "docked";
    case DockStage::kFailed:
      return "failed";
  }
  return "?";
}

DockingController::DockingController(const DockingOptions& options, const DockingLayout& layout,
                                     const SteeringOptions& steering, double t_s)
    : o_(options), layout_(layout), steering_(steering), waiting_since_s_(t_s) {
  events_.push_back({t_s, DockStage::kCheck, "stopped behind the positioning mark"});
}

void DockingController::to(DockStage s, double t_s, const std::string& cause) {
  sightings_.clear();
  checks_.clear();
  still_since_s_.reset();
  waiting_since_s_ = t_s;
  if (s == DockStage::kFailed) failure_ = cause;
  if (s == stage_) return;
  stage_ = s;
  events_.push_back({t_s, s, cause});
}

bool DockingController::settled(const DockInput& in) {
  if (!in.base_still || !in.arm_ready) {
    still_since_s_.reset();
    return false;
  }
  if (!still_since_s_) still_since_s_ = in.t_s;
  return in.t_s - *still_since_s_ >= o_.settle_s;
}

bool DockingController::collect(const DockInput& in) {
  if (!settled(in)) return false;
  if (stage_ == DockStage::kCheck) {
    if (!in.X_OD_check) return false;
    checks_.push_back(*in.X_OD_check);
    if (static_cast<int>(checks_.size()) < o_.frames) return false;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Vector2d dir = Eigen::Vector2d::Zero();
    for (const Pose2& p : checks_) {
      sum += Eigen::Vector3d(p.x, p.y, 0.0);
      dir += Eigen::Vector2d(std::cos(p.yaw), std::sin(p.yaw));
    }
    sum /= static_cast<double>(checks_.size());
    mean_check_ = {sum.x(), sum.y(), std::atan2(dir.y(), dir.x())};
    checks_.clear();
  } else {
    if (!in.mark) return false;
    if (in.mark->stamp_s && *in.mark->stamp_s < *still_since_s_) return false;  // exposed moving
    if (zoomUnmeasured(*in.mark, in.t_s)) return false;
    sightings_.push_back(*in.mark);
    if (static_cast<int>(sightings_.size()) < o_.frames) return false;
    MarkSighting m;
    double yaw = 0.0;
    for (const MarkSighting& s : sightings_) {
      m.p_BD += s.p_BD;
      yaw += wrapAngle(s.yaw_B_rad - sightings_.front().yaw_B_rad);
    }
    const double n = static_cast<double>(sightings_.size());
    m.zoom = sightings_.front().zoom;
    m.p_BD /= n;
    m.yaw_B_rad = sightings_.front().yaw_B_rad + yaw / n;
    mean_ = m;
    sightings_.clear();
  }
  waiting_since_s_ = in.t_s;
  return true;
}

namespace {
bool sameZoom(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(a, b); }
}  // namespace

Eigen::Vector2d DockingController::shiftAt(double zoom) const {
  for (const auto& [z, shift] : shifts_) {
    if (zoom <= 0.0 || sameZoom(z, zoom)) return shift;
  }
  return shift_B_;
}

bool DockingController::zoomUnmeasured(const MarkSighting& m, double t_s) {
  if (m.zoom <= 0.0) return false;
  // One look averages frames of one zoom.
  if (!sightings_.empty() && !sameZoom(sightings_.front().zoom, m.zoom)) sightings_.clear();
  const bool pair =
      stage_ == DockStage::kCalibrate &&
      (cal_step_ == CalStep::kPairFirst || cal_step_ == CalStep::kPairReversed ||
       cal_step_ == CalStep::kZoomPairFirst || cal_step_ == CalStep::kZoomPairReversed);
  if (pair) {
    // The reversed pair is taken at one zoom: a zoom step between its halves starts it over.
    if (cal_step_ == CalStep::kPairFirst || cal_step_ == CalStep::kZoomPairFirst) {
      if (sightings_.empty()) pair_zoom_ = m.zoom;
      return false;
    }
    if (sameZoom(m.zoom, pair_zoom_)) return false;
    cal_step_ = cal_step_ == CalStep::kPairReversed ? CalStep::kPairFirst : CalStep::kZoomPairFirst;
    arm_ = ArmRequest::kLookDown;
    still_since_s_.reset();
    waiting_since_s_ = t_s;
    return true;
  }
  for (const auto& zs : shifts_) {
    if (sameZoom(zs.first, m.zoom)) return false;
  }
  // A zoom whose shift is not known yet (the camera zoomed out to keep the mark in view): the
  // reversed pair again at this zoom, then on where it was.
  resume_stage_ = stage_;
  resume_step_ = cal_step_;
  stage_ = DockStage::kCalibrate;
  cal_step_ = CalStep::kZoomPairFirst;
  arm_ = ArmRequest::kLookDown;
  sightings_.clear();
  still_since_s_.reset();
  waiting_since_s_ = t_s;
  events_.push_back({t_s, DockStage::kCalibrate,
                     format("the camera zoomed to %.2f: its shift measured again there", m.zoom)});
  return true;
}

Pose2 DockingController::correctedDockPose(const MarkSighting& m,
                                           const Eigen::Vector2d& nadir) const {
  // The tilt's floor shift and the taught offset removed, then the twist about the nadir undone.
  const Eigen::Vector2d r = m.p_BD - shiftAt(m.zoom) - taught_offset_B_ - nadir;
  const double c = std::cos(-twist_rad_), s = std::sin(-twist_rad_);
  const Eigen::Vector2d p = nadir + Eigen::Vector2d(c * r.x() - s * r.y(), s * r.x() + c * r.y());
  const Pose2 X_BK{p.x(), p.y(), wrapAngle(m.yaw_B_rad - twist_rad_)};
  // The mark's pose in the docking frame is the layout's; the docking pose in B follows.
  const Pose2 X_DK{layout_.p_BD.x(), layout_.p_BD.y(), 0.0};
  return X_BK * X_DK.inverse();
}

DockCommand DockingController::lineFollow(const Pose2& X_OB, bool reverse) const {
  // Eqs. (6)-(7) against the station's axis through the docking pose; backing up is the same
  // law for the robot turned about (its lateral error changes sign, its heading error does not).
  const Pose2 X_DB = X_OD_->inverse() * X_OB;
  DockCommand cmd;
  cmd.arm = arm_;
  const double d = reverse ? -X_DB.y : X_DB.y;
  const double steer = steeringAngle(d, X_DB.yaw, steering_);
  cmd.omega_radps = turnRate(steer, steering_);
  const double remaining = reverse ? X_DB.x + back_up_distance_m_ : -X_DB.x;
  const double v = std::clamp(std::sqrt(2.0 * o_.decel_mps2 * std::max(0.0, remaining)), 0.01,
                              o_.approach_speed_mps);
  cmd.v_mps = reverse ? -v : v;
  return cmd;
}

void DockingController::startMove(const Pose2& X_OB, double distance_m, double turn_rad) {
  moving_ = true;
  move_start_ = X_OB;
  move_distance_m_ = distance_m;
  move_turn_rad_ = turn_rad;
  move_least_rem_ = std::abs(turn_rad != 0.0 ? turn_rad : distance_m);
  move_progress_t_s_ = -1.0;
}

bool DockingController::stalled(double rem, double t_s) {
  if (move_progress_t_s_ < 0.0 || std::abs(rem) < move_least_rem_ - 1e-6) {
    move_least_rem_ = std::min(move_least_rem_, std::abs(rem));
    move_progress_t_s_ = t_s;
    return false;
  }
  return t_s - move_progress_t_s_ > o_.stall_s;
}

bool DockingController::moveDone(const DockInput& in, DockCommand* cmd) {
  const Pose2& X = in.X_OB;
  if (move_turn_rad_ != 0.0) {
    const double rem = move_turn_rad_ - wrapAngle(X.yaw - move_start_.yaw);
    if (rem * sign(move_turn_rad_) <= deg2rad(0.003) || stalled(rem, in.t_s)) return true;
    const double w = std::clamp(std::sqrt(2.0 * o_.turn_accel_radps2 * std::abs(rem)),
                                o_.min_turn_rate_radps, o_.turn_rate_max_radps);
    cmd->omega_radps = sign(rem) * w;
    return false;
  }
  const double rem = move_distance_m_ - along(move_start_, X);
  if (rem * sign(move_distance_m_) <= 0.0001 || stalled(rem, in.t_s)) return true;
  const double v = std::clamp(std::sqrt(2.0 * o_.align_accel_mps2 * std::abs(rem)),
                              o_.min_speed_mps, o_.align_speed_mps);
  cmd->v_mps = sign(rem) * v;
  cmd->omega_radps = 2.0 * wrapAngle(move_start_.yaw - X.yaw);  // hold the heading
  return false;
}

void DockingController::afterLook(const DockInput& in, DockCommand* cmd) {
  X_BD_ = correctedDockPose(mean_, in.p_B_nadir);
  X_OD_ = in.X_OB * *X_BD_;
  const Pose2& e = *X_BD_;
  cmd->v_mps = cmd->omega_radps = 0.0;
  if (std::abs(e.y) > o_.lateral_tolerance_m) {
    if (retries_ >= o_.max_retries) {
      to(DockStage::kFailed, in.t_s,
         format("lateral error %.4f m on the docking mark after %.0f retries", e.y, retries_));
      return;
    }
    ++retries_;
    fine_ = true;
    // A few millimetres are corrected on a short way back; more (the positioning mark's check
    // lets a centimetre or two through) take the whole way.
    back_up_distance_m_ =
        std::abs(e.y) > 2.0 * o_.lateral_tolerance_m ? o_.back_up_m : o_.fine_back_up_m;
    to(DockStage::kBackUp, in.t_s,
       format("lateral error %.4f m on the docking mark (tolerance %.4f m): back up", e.y,
              o_.lateral_tolerance_m));
    return;
  }
  if (alignments_ >= o_.max_alignments &&
      (std::abs(e.yaw) > o_.yaw_tolerance_rad || std::abs(e.x) > o_.longitudinal_tolerance_m)) {
    to(DockStage::kFailed, in.t_s,
       format("not aligned after %.0f moves (yaw %.3f deg, longitudinal %.4f m)", alignments_,
              rad2deg(e.yaw), e.x));
    return;
  }
  if (std::abs(e.yaw) > o_.yaw_tolerance_rad) {
    ++alignments_;
    startMove(in.X_OB, 0.0, e.yaw);
    to(DockStage::kAngle, in.t_s, format("angle error %.3f deg: turn in place", rad2deg(e.yaw)));
    return;
  }
  if (std::abs(e.x) > o_.longitudinal_tolerance_m) {
    ++alignments_;
    startMove(in.X_OB, e.x, 0.0);
    to(DockStage::kLongitudinal, in.t_s,
       format("longitudinal error %.4f m: straight along the station", e.x));
    return;
  }
  to(DockStage::kDocked, in.t_s,
     format("docked: longitudinal %.4f m, lateral %.4f m, angle %.3f deg (measured)", e.x, e.y,
            rad2deg(e.yaw)));
}

DockCommand DockingController::update(const DockInput& in) {
  DockCommand cmd;
  cmd.arm = arm_;
  if (finished()) return cmd;
  const bool waiting = !moving_ && stage_ != DockStage::kBackUp &&
                       stage_ != DockStage::kReapproach && stage_ != DockStage::kLookDown;
  if (waiting && in.t_s - waiting_since_s_ > o_.mark_timeout_s) {
    to(DockStage::kFailed, in.t_s,
       stage_ == DockStage::kCheck
           ? format("the positioning mark was not seen for %.1f s", o_.mark_timeout_s)
           : format("the docking mark was not seen for %.1f s", o_.mark_timeout_s));
    return cmd;
  }
  switch (stage_) {
    case DockStage::kCheck: {
      arm_ = cmd.arm = ArmRequest::kDrive;
      if (!collect(in)) break;
      X_OD_ = mean_check_;
      const Pose2 X_DB = X_OD_->inverse() * in.X_OB;
      if (std::abs(X_DB.y) <= o_.lateral_check_tolerance_m) {
        to(DockStage::kLookDown, in.t_s,
           format("lateral error %.4f m, angle %.2f deg on the positioning mark: look down", X_DB.y,
                  rad2deg(X_DB.yaw)));
      } else if (retries_ < o_.max_retries) {
        ++retries_;
        back_up_distance_m_ = o_.back_up_m;
        to(DockStage::kBackUp, in.t_s,
           format("lateral error %.4f m on the positioning mark (tolerance %.3f m): back up",
                  X_DB.y, o_.lateral_check_tolerance_m));
      } else {
        to(DockStage::kFailed, in.t_s,
           format("lateral error %.4f m on the positioning mark after %.0f retries", X_DB.y,
                  retries_));
      }
      break;
    }
    case DockStage::kBackUp: {
      const Pose2 X_DB = X_OD_->inverse() * in.X_OB;
      if (X_DB.x <= -back_up_distance_m_) {
        to(DockStage::kReapproach, in.t_s,
           format("%.2f m behind the docking location: come again", back_up_distance_m_));
        break;
      }
      cmd = lineFollow(in.X_OB, true);
      break;
    }
    case DockStage::kReapproach: {
      const Pose2 X_DB = X_OD_->inverse() * in.X_OB;
      if (X_DB.x >= -0.0005) {
        if (fine_) {
          // The look-down pose is kept: the next look checks the lateral error again.
          to(DockStage::kAngle, in.t_s, "at the docking location again: look");
        } else {
          to(DockStage::kCheck, in.t_s, "at the docking location again: check");
        }
        break;
      }
      cmd = lineFollow(in.X_OB, false);
      break;
    }
    case DockStage::kLookDown:
      arm_ = cmd.arm = ArmRequest::kLookDown;
      if (settled(in)) {
        to(DockStage::kCalibrate, in.t_s, "camera looking down at the docking mark");
        cal_step_ = CalStep::kPairFirst;
      }
      break;
    case DockStage::kCalibrate:
      if (cal_step_ == CalStep::kPairFirst && collect(in)) {
        cal_a_ = mean_;
        arm_ = ArmRequest::kLookDownReversed;
        cal_step_ = CalStep::kPairReversed;
      } else if (cal_step_ == CalStep::kPairReversed && collect(in)) {
        cal_b_ = mean_;
        shift_B_ = 0.5 * (cal_a_.p_BD - cal_b_.p_BD);
        shifts_.assign(1, {pair_zoom_, shift_B_});
        arm_ = ArmRequest::kLookDown;
        // Square to the station first (to within the twist, still unknown), so that the straight
        // move below runs along it and leaves the lateral position as it is.
        startMove(in.X_OB, 0.0, correctedDockPose(cal_a_, in.p_B_nadir).yaw);
        cal_step_ = CalStep::kSquare;
      } else if (cal_step_ == CalStep::kSquare) {
        if (std::abs(move_turn_rad_) < 1e-9 || moveDone(in, &cmd)) {
          moving_ = false;
          cmd.v_mps = cmd.omega_radps = 0.0;
          cal_step_ = CalStep::kBeforeMove;
          waiting_since_s_ = in.t_s;
          still_since_s_.reset();
        }
      } else if (cal_step_ == CalStep::kBeforeMove && collect(in)) {
        cal_a_ = mean_;  // the reference the move is measured from
        const double x = correctedDockPose(mean_, in.p_B_nadir).x;
        // Towards the docking pose, at least calibration_move_m; once chosen (a caster settling
        // travel below may carry the base past it), the direction stays.
        if (cal_sign_ == 0.0) cal_sign_ = sign(x);
        cal_moved_m_ = sign(x) == cal_sign_ && std::abs(x) > o_.calibration_move_m
                           ? x
                           : cal_sign_ * o_.calibration_move_m;
        if (cal_sign_ != travel_sign_ && o_.caster_settle_m > 0.0) {
          startMove(in.X_OB, cal_sign_ * o_.caster_settle_m, 0.0);
          cal_step_ = CalStep::kCasterSettle;
          events_.push_back(
              {in.t_s, DockStage::kCalibrate,
               format("reversing: %.3f m first, the casters swivel round", o_.caster_settle_m)});
        } else {
          startMove(in.X_OB, cal_moved_m_, 0.0);
          cal_step_ = CalStep::kMove;
        }
      } else if (cal_step_ == CalStep::kCasterSettle) {
        if (moveDone(in, &cmd)) {
          moving_ = false;
          cmd.v_mps = cmd.omega_radps = 0.0;
          cal_step_ = CalStep::kBeforeMove;  // look again, casters trailing
          waiting_since_s_ = in.t_s;
          still_since_s_.reset();
        }
      } else if (cal_step_ == CalStep::kMove) {
        if (moveDone(in, &cmd)) {
          moving_ = false;
          cmd.v_mps = cmd.omega_radps = 0.0;
          cal_moved_m_ = along(move_start_, in.X_OB);
          cal_step_ = CalStep::kAfterMove;
          waiting_since_s_ = in.t_s;
          still_since_s_.reset();
        }
      } else if (cal_step_ == CalStep::kAfterMove && collect(in)) {
        // The floor moved by -cal_moved along x_B; the camera saw it move by `seen`.
        const Eigen::Vector2d seen =
            (mean_.p_BD - shiftAt(mean_.zoom)) - (cal_a_.p_BD - shiftAt(cal_a_.zoom));
        // The base's own turn over the move, which odometry does not see (unequal wheel radii):
        // the mark turned the other way in the view, whatever the twist.
        const double turn =
            o_.calibration_base_turn ? -wrapAngle(mean_.yaw_B_rad - cal_a_.yaw_B_rad) : 0.0;
        if (seen.norm() > 0.01) {
          // The mark's true motion in B: where it was (the twist undone, refined twice), moved
          // by the base's travel (its chord at half the turn) and turned by the turn.
          const Eigen::Vector2d nadir = in.p_B_nadir;
          const Eigen::Vector2d d =
              cal_moved_m_ * Eigen::Vector2d(std::cos(0.5 * turn), std::sin(0.5 * turn));
          const Eigen::Rotation2Dd undo_turn(-turn);
          double twist = 0.0;
          for (int i = 0; i < 3; ++i) {
            const Eigen::Vector2d p_a =
                nadir + Eigen::Rotation2Dd(-twist) *
                            (cal_a_.p_BD - shiftAt(cal_a_.zoom) - taught_offset_B_ - nadir);
            const Eigen::Vector2d truth = undo_turn * (p_a - d) - p_a;
            twist = std::atan2(truth.x() * seen.y() - truth.y() * seen.x(), truth.dot(seen));
          }
          twist_rad_ = twist;
        }
        calibrated_ = true;
        events_.push_back(
            {in.t_s, DockStage::kCalibrate,
             format("camera error measured: tilt shift (%.4f, %.4f) m, twist %.3f deg (the mark "
                    "turned %.3f deg in the view on the move)",
                    shift_B_.x(), shift_B_.y(), rad2deg(twist_rad_),
                    rad2deg(wrapAngle(mean_.yaw_B_rad - cal_a_.yaw_B_rad)))});
        stage_ = DockStage::kAngle;
        events_.push_back({in.t_s, DockStage::kAngle, "aligning"});
        afterLook(in, &cmd);
      } else if (cal_step_ == CalStep::kZoomPairFirst && collect(in)) {
        cal_b_ = mean_;
        arm_ = ArmRequest::kLookDownReversed;
        cal_step_ = CalStep::kZoomPairReversed;
      } else if (cal_step_ == CalStep::kZoomPairReversed && collect(in)) {
        const Eigen::Vector2d shift = 0.5 * (cal_b_.p_BD - mean_.p_BD);
        shifts_.push_back({pair_zoom_, shift});
        events_.push_back(
            {in.t_s, DockStage::kCalibrate,
             format("tilt shift at zoom %.2f: (%.4f, %.4f) m", pair_zoom_, shift.x(), shift.y())});
        arm_ = ArmRequest::kLookDown;
        stage_ = resume_stage_;
        cal_step_ = resume_step_;
        still_since_s_.reset();
        waiting_since_s_ = in.t_s;
      }
      cmd.arm = arm_;
      break;
    case DockStage::kAngle:
    case DockStage::kLongitudinal:
      arm_ = cmd.arm = ArmRequest::kLookDown;
      if (moving_) {
        if (moveDone(in, &cmd)) {
          moving_ = false;
          cmd.v_mps = cmd.omega_radps = 0.0;
          waiting_since_s_ = in.t_s;
          still_since_s_.reset();
        }
        break;
      }
      if (collect(in)) afterLook(in, &cmd);
      break;
    case DockStage::kDocked:
    case DockStage::kFailed:
      break;
  }
  if (cmd.v_mps != 0.0) travel_sign_ = sign(cmd.v_mps);
  return cmd;
}

}  // namespace mmh::navigation
