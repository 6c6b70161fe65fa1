// The navigate and leave steps of the robot loop: follow the marks (and the route's branches) to
// the station's stop point with avoidance on the way, and leave a station for the next one.
#include <cmath>

#include "loop_util.hpp"
#include "mmh/mission/robot_loop.hpp"

namespace mmh::mission {

using detail::format;
using detail::toObservation;

void RobotLoop::leave(double t_s) {
  // The arm holds the driving pose (the docking's last request, or the stow's last stage): once
  // it is there and still, the robot goes on along the marks towards the next station.
  if (arm_.moving() || !arm_still_since_s_) return;
  const Step& next = plan_[step_ + 1];  // validateTask: a leave is never last
  approach_ = navigation::StationApproach(config_.navigation.approach, config_.site, next.station);
  tracker_.clearGoalPoint();
  tracker_.clearBranches();
  turn_ = 0;
  avoidance_.reset();
  field_back_ups_ = 0;
  docking_.reset();
  if (gaze_) gaze_.emplace(config_.arm, q_drive_, config_.base, config_.navigation.gaze);
  last_look_s_.reset();
  finishStep(t_s, "the arm in the driving pose; leaving '" + step().station + "'");
}

void RobotLoop::navigate(const drivers::Odometry& odom) {
  const double t = odom.stamp_s;
  const Pose2& X_OB = odom.X_OB;
  const std::string& station = step().station;
  std::vector<navigation::MarkObservation> seen;
  for (const auto& lm : landmarks_) seen.push_back(toObservation(lm));
  const std::vector<navigation::MarkObservation> obs =
      navigation::withoutRingFragments(seen, X_OB_frame_, approach_.rings());
  const bool had_rays = tracker_.acquired();
  const bool had_goal = approach_.goal() != nullptr;
  tracker_.observe(X_OB_frame_, obs);  // the marks are relative to the base at the exposure
  approach_.observe(X_OB_frame_, obs);
  for (const auto& o : obs) {
    if (o.type == navigation::MarkObservation::Type::kRing) tracker_.markSeen();
  }
  if (const navigation::RingTrack* goal = approach_.goal()) tracker_.setGoalPoint(goal->p_OK);
  followRoute(t);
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
      requestDriveMode(
          Mode::kApproach, t,
          "ring of '" + station +
              format("' identified (outer radius %.3f m)", approach_.goal()->outer_radius_m));
    }
  } else if (track.status == navigation::TrackStatus::kTracking && !had_rays) {
    requestDriveMode(Mode::kFollow, t, "first strip mark");
  }
  if (track.status == navigation::TrackStatus::kTracking) avoid(t, X_OB, &track, appr.goal_known);
  if (isTerminal(supervisor_.mode())) return;
  report_.v_mps = appr.goal_known ? approach_.update(X_OB, track.v_mps).v_mps : track.v_mps;
  report_.omega_radps = track.omega_radps;
  report_.on_detour = avoidance_.onDetour();
  protect(odom);
}

void RobotLoop::requestDriveMode(Mode m, double t_s, const std::string& cause) {
  if (supervisor_.mode() == Mode::kProtectiveStop) {
    field_resume_ = m;
    return;
  }
  supervisor_.request(m, t_s, cause);
}

void RobotLoop::protect(const drivers::Odometry& odom) {
  const double t = odom.stamp_s;
  const Mode m = supervisor_.mode();
  const bool stopped = m == Mode::kProtectiveStop;
  if (!stopped && m != Mode::kSearch && m != Mode::kFollow && m != Mode::kApproach &&
      m != Mode::kAvoid) {
    return;
  }
  std::vector<navigation::FootSpan> feet_B;
  feet_B.reserve(feet_B_.size());
  const Pose2 X_BBfeet = odom.X_OB.inverse() * X_OB_feet_;  // the feet's frame in B now
  for (const navigation::FootSpan& f : feet_B_)
    feet_B.push_back(navigation::movedSpan(f, X_BBfeet));
  const navigation::ProtectiveFieldOptions& o = field_.options();
  if (!stopped) {
    // The field of the speed the base has or is sent to, along the arc it is sent on.
    const double v = std::max(odom.v_mps, report_.v_mps);
    const auto foot = field_.intrusion(feet_B, v, report_.omega_radps);
    if (!foot) return;
    field_resume_ = m;
    // Stopped again at once after the field cleared (it is clear at rest, and the foot is in the
    // field of the first crawl forward): the hold goes on, towards blocked_after_s.
    if (!field_resumed_s_ || t - *field_resumed_s_ > o.clear_s) field_stop_s_ = t;
    field_clear_since_s_.reset();
    report_.v_mps = report_.omega_radps = 0.0;
    supervisor_.request(Mode::kProtectiveStop, t,
                        format("an obstacle's foot %.2f m ahead, %+.2f m aside, in the protective "
                               "field (%.2f m at %.2f m/s)",
                               foot->x(), foot->y(), field_.reachM(v), v));
    return;
  }
  // Stopped: clear means the field of the command it would drive on holds no foot.
  const auto foot = field_.intrusion(feet_B, report_.v_mps, report_.omega_radps);
  report_.v_mps = report_.omega_radps = 0.0;
  if (foot) {
    field_clear_since_s_.reset();
  } else if (!field_clear_since_s_) {
    field_clear_since_s_ = t;
  }
  const bool drives = field_resume_ == Mode::kFollow || field_resume_ == Mode::kApproach ||
                      field_resume_ == Mode::kAvoid;
  if (foot && drives && field_back_ups_ < o.back_ups && t - field_stop_s_ > o.back_up_after_s) {
    // Held at a foot the way on passes too close to: back up and plan again from there, with the
    // obstacle mapped now (a detour the corridor check took for open may not be).
    // Not into what the map holds behind: as far as it is clear (none if less than two cells).
    ++field_back_ups_;
    const double backed_m =
        avoidance_.backUp(map_, odom.X_OB, o.back_up_m, 2.0 * config_.map.resolution_m);
    if (backed_m > 0.0) {
      const std::string cause = format(
          "held by the protective field for %.1f s at a foot %.2f m ahead; backing up %.2f m "
          "to plan again",
          t - field_stop_s_, foot->x(), backed_m);
      backups_.push_back({t, cause});
      field_resumed_s_.reset();
      supervisor_.request(field_resume_, t, cause);
    }
  } else if (field_clear_since_s_ && t - *field_clear_since_s_ >= o.clear_s) {
    field_resumed_s_ = t;
    supervisor_.request(field_resume_, t,
                        format("the protective field clear for %.1f s", t - *field_clear_since_s_));
  } else if (t - field_stop_s_ > o.blocked_after_s) {
    supervisor_.request(Mode::kBlocked, t,
                        format("held by the protective field for %.1f s", t - field_stop_s_));
  }
}

void RobotLoop::followRoute(double t_s) {
  const std::vector<navigation::RouteTurn>& turns = step().turns;
  tracker_.setMerging(step().merges);
  const double split = config_.site.branch_split_rad;
  for (const navigation::RingTrack& r : approach_.rings()) {
    if (turn_ > 0 && r.station == turns[turn_ - 1].junction) {
      tracker_.takeBranch(r.p_OK, turns[turn_ - 1].turn, split);  // the ring seen closer
    } else if (turn_ < turns.size() && r.station == turns[turn_].junction) {
      tracker_.takeBranch(r.p_OK, turns[turn_].turn, split);
      branches_.push_back({t_s, step_, turns[turn_], r.p_OK});
      ++turn_;
    }
  }
}

void RobotLoop::avoid(double t_s, const Pose2& X_OB, navigation::TrackCommand* cmd,
                      bool goal_known) {
  // Held by the protective field, the avoidance goes on with the mode it will resume: the map
  // grows while the base stands, and a detour that the foot in the field shows too close is
  // dropped and another planned (the field then checks the command of the new one).
  const Mode m = supervisor_.mode() == Mode::kProtectiveStop ? field_resume_ : supervisor_.mode();
  if (m != Mode::kFollow && m != Mode::kApproach && m != Mode::kAvoid) return;
  navigation::AvoidanceInput in;
  in.t_s = t_s;
  in.X_OB = X_OB;
  in.tracked = &tracker_.curve();
  in.tracked_s_m = tracker_.lastS();
  in.goal_known = goal_known;
  if (const navigation::RingTrack* goal = approach_.goal()) {
    in.goal_O = goal->p_OK;
    in.stop_short_m =
        config_.navigation.approach.front_edge_x_m + config_.navigation.approach.stop_distance_m;
  }
  in.map = &map_;
  in.track = *cmd;
  in.blind_m = blind_m_;
  const navigation::AvoidanceCommand out = avoidance_.update(in);
  *cmd = out.track;
  report_.free_ahead_m = out.free_ahead_m;
  report_.vfh_direction_B_rad = out.vfh_direction_B_rad;
  report_.vfh_direction_single_B_rad = out.vfh_direction_single_B_rad;
  switch (out.event) {
    case navigation::AvoidanceEvent::kNone:
      break;
    case navigation::AvoidanceEvent::kDetourPlanned:
      requestDriveMode(Mode::kAvoid, t_s, out.cause);
      break;
    case navigation::AvoidanceEvent::kRejoined:
      requestDriveMode(goal_known ? Mode::kApproach : Mode::kFollow, t_s, out.cause);
      break;
    case navigation::AvoidanceEvent::kBlocked:
      supervisor_.request(Mode::kBlocked, t_s, out.cause);
      break;
    case navigation::AvoidanceEvent::kBackUp:
      backups_.push_back({t_s, out.cause});  // the mode stays: backing up is part of it
      break;
  }
}

}  // namespace mmh::mission
