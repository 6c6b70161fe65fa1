#include "mmh/navigation/avoidance_controller.hpp"

#include <cmath>
#include <cstdio>

namespace mmh::navigation {

namespace {

/// A detour whose end lies this far off the (refitted) path is replanned back onto it.
constexpr double kRejoinOffPathM = 0.01;
/// On a detour, the rest of it is checked against the grown map every this many cycles.
constexpr int kRecheckCycles = 10;
constexpr double kNoEnd = std::numeric_limits<double>::infinity();
/// A detour rejoins the path at least this far before the goal's stop point.
constexpr double kRejoinBeforeStopM = 0.1;

std::string format(const char* fmt, double a, double b = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), fmt, a, b);
  return buf;
}

std::optional<double> choice(const std::vector<uint8_t>& open, double target_B,
                             std::optional<double> previous, const AvoidanceOptions& o) {
  return chooseDirection(openSectors(open), o.poh.sectors, target_B, 0.0, previous, o.choice);
}

}  // namespace

PohDecision pohAt(const std::vector<Eigen::Vector2d>& cells_B, double cell_m,
                  const AvoidanceOptions& o, double v_max_mps, double target_B_rad) {
  PohDecision d;
  d.free_B = polarFreeDistance(cells_B, cell_m, o.poh);
  d.thresholds = avoidanceThresholds(o, v_max_mps);
  SchmittHistogram schmitt;
  d.open = schmitt.update(d.free_B, d.thresholds.high_m, d.thresholds.low_m);
  d.direction_B_rad = choice(d.open, target_B_rad, std::nullopt, o);
  return d;
}

AvoidanceController::AvoidanceController(const AvoidanceOptions& options,
                                         const PathTrackerOptions& tracking,
                                         const mapping::Footprint& footprint, double cell_m)
    : o_(options),
      tracking_(tracking),
      footprint_(footprint),
      cell_m_(cell_m),
      thresholds_(avoidanceThresholds(options, tracking.steering.v_max_mps)) {}

void AvoidanceController::reset() {
  schmitt_.reset();
  single_.reset();
  detour_.reset();
  last_direction_B_.reset();
  last_vfh_B_.reset();
  last_vfh_single_B_.reset();
  stopped_since_s_.reset();
  backing_from_.reset();
  backups_done_ = 0;
  first_backup_at_.reset();
  free_ahead_m_ = std::numeric_limits<double>::infinity();
}

bool AvoidanceController::curveClear(const mapping::ObstacleMap& map, const PathCurve& curve,
                                     double s0_m, double s1_m, double safety_m) const {
  // Poses half a cell and 2 deg apart at most: the footprint cannot pass a cell between them.
  const auto poses = curve.poses(s0_m, s1_m, 0.5 * cell_m_, deg2rad(2.0));
  const auto check = map.checkFootprint(poses, footprint_, safety_m, false);
  return !check.collision && check.first_too_close < 0;
}

void AvoidanceController::buildPath(const AvoidanceInput& in) {
  // The path as the avoidance sees it: the tracker's curve from 1 m behind the robot and, unless
  // it ends at the goal ring, on past its last mark bending as it did there (a turn whose next
  // marks an obstacle hides goes on turning; the tracker's straight extension would not).
  const PathCurve& tracked = *in.tracked;
  knots_.clear();
  const double s0 = std::max(tracked.firstKnotS(), in.tracked_s_m - 1.0);
  for (double s = s0; s < tracked.lastKnotS() - 0.05; s += 0.3) {
    const CurvePoint c = tracked.at(s);
    knots_.push_back({c.p, c.theta_rad});
  }
  const CurvePoint last = tracked.at(tracked.lastKnotS());
  knots_.push_back({last.p, last.theta_rad});
  if (!in.goal_known) {
    for (double s = tracked.lastKnotS() + 0.3; s <= tracked.lastKnotS() + 2.5; s += 0.3) {
      const CurvePoint c = tracked.extrapolated(s);
      knots_.push_back({c.p, c.theta_rad});
    }
  }
  path_.build(knots_, 0.5, 2.0);
}

void AvoidanceController::choose(const std::vector<Eigen::Vector2d>& cells_B, const Pose2& X_OB,
                                 double s_robot, AvoidanceCommand* out) {
  // The VFH's own choice every cycle (the direction a pure VFH would steer): logged, and what the
  // Schmitt trigger keeps from flapping between openings.
  if (cells_B.empty()) return;
  const Eigen::Vector2d ahead_B = X_OB.inverse().apply(path_.at(s_robot + o_.look_ahead_m).p);
  const double target_B = std::atan2(ahead_B.y(), ahead_B.x());
  last_vfh_B_ = choice(schmitt_.open(), target_B, last_vfh_B_, o_);
  if (last_vfh_B_) out->vfh_direction_B_rad = *last_vfh_B_;
  last_vfh_single_B_ = choice(single_.open(), target_B, last_vfh_single_B_, o_);
  if (last_vfh_single_B_) out->vfh_direction_single_B_rad = *last_vfh_single_B_;
}

void AvoidanceController::followDetour(const AvoidanceInput& in, const Blockage& block,
                                       const std::vector<Eigen::Vector2d>& corridor_cells_O,
                                       double s_robot, AvoidanceCommand* out) {
  followCurve(detour_->curve, in.X_OB, &detour_s_, tracking_);  // where on it the robot is
  if (detour_s_ >= detour_->s_rejoin_m - 0.05) {
    // Back on the path. Another obstacle on it ahead: a new detour from here.
    detour_.reset();
    if (!block.blocked) {
      out->event = AvoidanceEvent::kRejoined;
      out->cause = format("rejoined the path %.2f m past the obstacle", o_.rejoin_after_m);
    }
    return;
  }
  if (++cycles_on_detour_ % kRecheckCycles != 0) return;
  // The map grows as the robot drives: the rest of the detour is checked again, and replanned
  // from here when the footprint would now come within half the safety distance.
  if (!curveClear(*in.map, detour_->curve, detour_s_, detour_->s_rejoin_m, 0.5 * o_.poh.safety_m)) {
    detour_.reset();
    return;
  }
  // A detour that rejoins past the goal's stop point (planned before the ring was identified)
  // would end beside it: back onto the path as soon as the way back is clear.
  const bool past_stop = s_stop_ && detour_->path_s_rejoin_m > *s_stop_ - kRejoinBeforeStopM;
  if (block.blocked && !past_stop) return;
  // The obstacle gone: no corridor cell from where it was on.
  bool gone = false;
  if (detour_->first_O) {
    const double s_first = path_.project(*detour_->first_O, s_robot, 3.0).at.s_m;
    gone = !corridorBlockage(path_, std::min(s_robot, s_first) - 0.3, corridor_cells_O, o_, s_end_)
                .blocked;
  }
  if (!gone && !past_stop && detour_->past_O &&
      s_robot < path_.project(*detour_->past_O, s_robot, 3.0).at.s_m) {
    return;
  }
  // Past the obstacle (the path's corridor is clear), or the obstacle gone: back onto the path the
  // shortest safe way, if that is shorter than the rest of the detour (the path may have been
  // refitted since the detour was planned, e.g. in a turn whose marks the obstacle hid). So is a
  // detour whose end no longer lies on the path: marks seen past the obstacle moved the path from
  // where odometry had extrapolated it.
  const auto back = returnToPath(path_, in.X_OB, s_robot, o_);
  if (!back) return;
  const Eigen::Vector2d end_O = detour_->curve.at(detour_->s_rejoin_m).p;
  const bool end_off_path = std::abs(path_.project(end_O).d_m) > kRejoinOffPathM;
  const bool shorter = back->s_rejoin_m - back->s_start_m < detour_->s_rejoin_m - detour_s_ - 0.05;
  if ((end_off_path || shorter || gone || past_stop) &&
      curveClear(*in.map, back->curve, back->s_start_m, back->s_rejoin_m, o_.poh.safety_m)) {
    detour_ = *back;
    detour_s_ = back->s_start_m;
  }
}

bool AvoidanceController::detourClear(const mapping::ObstacleMap& map, const Detour& d,
                                      const std::vector<Eigen::Vector2d>& corridor_cells_O) const {
  const double safety = o_.poh.safety_m;
  // Its tail, from where it comes within the safety distance of the path, is the path as the
  // robot follows it: held to the path's own corridor rule (no cell centre within the robot's
  // half width and the corridor margin; the map's feet err towards the camera) and to no contact,
  // not to the safety distance a path the robot follows past an obstacle is not held to (a detour
  // rejoining beside a drum the path passes 0.15 m from was refused where the path was not).
  double s_tail = d.s_rejoin_m;
  double path_s_tail = d.path_s_rejoin_m;
  for (double s = d.s_rejoin_m; s >= d.s_start_m; s -= 0.5 * cell_m_) {
    const CurveProjection p = path_.project(d.curve.at(s).p, path_s_tail, 0.5);
    if (std::abs(p.d_m) >= safety) break;
    s_tail = s;
    path_s_tail = p.at.s_m;
  }
  if (s_tail < d.s_rejoin_m) {
    if (!curveClear(map, d.curve, s_tail, d.s_rejoin_m, 0.0)) return false;
    if (corridorBlockage(path_, path_s_tail, corridor_cells_O, o_, d.path_s_rejoin_m).blocked)
      return false;
  }
  if (s_tail <= d.s_start_m) return true;
  if (curveClear(map, d.curve, d.s_start_m, s_tail, safety)) return true;
  // Planned from beside an obstacle (a detour dropped on the way past a box because its end met
  // what the robot sees now): over its first footprint length the detour keeps the half safety
  // distance a detour under way keeps (the one the robot just drove by it), the whole one after.
  const double escape_s = std::min(s_tail, d.s_start_m + footprint_.length_m);
  return curveClear(map, d.curve, d.s_start_m, escape_s, 0.5 * safety) &&
         curveClear(map, d.curve, escape_s, s_tail, safety);
}

bool AvoidanceController::planDetour(const AvoidanceInput& in, const Blockage& block,
                                     const std::vector<double>& free_B,
                                     const std::vector<Eigen::Vector2d>& corridor_cells_O,
                                     AvoidanceCommand* out) {
  const auto candidates =
      planDetours(path_, in.X_OB, block, free_B, schmitt_.open(), last_direction_B_, o_);
  for (const Detour& d : candidates) {
    // Back on the path before the goal's stop point: the approach stops where the robot is, and
    // a detour that rejoined past it ended beside the stop point (a person's cells just before
    // it). Without one the robot stops short of the obstacle and waits for it to go.
    if (s_stop_ && d.path_s_rejoin_m > *s_stop_ - kRejoinBeforeStopM) continue;
    if (!detourClear(*in.map, d, corridor_cells_O)) continue;
    detour_ = d;
    detour_s_ = d.s_start_m;
    last_direction_B_ = d.direction_B_rad;
    cycles_on_detour_ = 0;
    PlannedDetour p;
    p.t_s = in.t_s;
    for (double s = d.s_start_m; s <= d.s_rejoin_m; s += 0.05)
      p.points_O.push_back(d.curve.at(s).p);
    p.direction_B_rad = d.direction_B_rad;
    p.free_B = free_B;
    p.open = schmitt_.open();
    p.tau_high_m = thresholds_.high_m;
    p.tau_low_m = thresholds_.low_m;
    detours_.push_back(std::move(p));
    out->event = AvoidanceEvent::kDetourPlanned;
    out->cause = format("obstacle in the path's corridor %.2f m ahead; detour towards %+.0f deg",
                        (block.first_O - Eigen::Vector2d(in.X_OB.x, in.X_OB.y)).norm(),
                        rad2deg(d.direction_B_rad));
    return true;
  }
  return false;
}

void AvoidanceController::capSpeed(const AvoidanceInput& in, const Blockage& block,
                                   const std::vector<Eigen::Vector2d>& confirmed_O, double s_robot,
                                   AvoidanceCommand* out) {
  // Speed near obstacles: the robot can always stop short of the first cell in the lane of its
  // width along the curve it drives (the detour, or the path up to the goal's stop point).
  const double s_end = s_end_;
  const PathCurve& driven = detour_ ? detour_->curve : path_;
  const double s_driven = detour_ ? detour_s_ : s_robot;
  // On a detour the lane runs on past its end along the path's tangent there, up to the goal's
  // stop point: an obstacle just past the rejoin point is in it.
  const double s_end_driven =
      detour_
          ? (in.goal_known ? detour_->s_rejoin_m + std::max(0.0, s_end - detour_->path_s_rejoin_m)
                           : kNoEnd)
          : s_end;
  const Blockage ahead = corridorBlockage(driven, s_driven, confirmed_O, o_, s_end_driven);
  const double front_x = footprint_.center_x_m + 0.5 * footprint_.length_m;
  const double free_ahead =
      ahead.blocked ? std::max(0.0, ahead.s_first_m - s_driven - front_x - 0.5 * cell_m_)
                    : o_.poh.window_m;
  out->free_ahead_m = free_ahead_m_ = free_ahead;
  TrackCommand& cmd = out->track;
  cmd.v_mps = std::min(cmd.v_mps, stoppingSpeed(free_ahead, o_));
  if (!detour_ && cmd.v_mps < 1e-3) {
    // Stopped in front of an obstacle: turning in place towards the path is allowed only while
    // the footprint swept over the next 0.5 s of the turn stays clear of the map (a corner
    // swings out).
    const double turn = 0.5 * cmd.omega_radps;
    std::vector<Eigen::Vector3d> sweep;
    const Pose2& X = in.X_OB;
    for (double a = 0.0; std::abs(a) <= std::abs(turn); a += std::copysign(deg2rad(2.0), turn)) {
      sweep.emplace_back(X.x, X.y, X.yaw + a);
      if (std::abs(turn) < 1e-9) break;
    }
    const auto check = in.map->checkFootprint(sweep, footprint_, 0.5 * o_.poh.safety_m, false);
    if (check.collision || check.first_too_close >= 0) cmd.omega_radps = 0.0;
  }
  // Stopped by an obstacle, with no detour under way: `blocked` after a while.
  if (cmd.v_mps < 1e-3 && (block.blocked || ahead.blocked) && !detour_) {
    if (!stopped_since_s_) stopped_since_s_ = in.t_s;
    if (in.t_s - *stopped_since_s_ > o_.blocked_after_s) {
      if (free_ahead < in.blind_m && backups_done_ < o_.backups) {
        // What blocks lies on floor the camera cannot see: it may have gone (a person who
        // walked on). Back up until the camera sees that floor again.
        // Backed up once already and no detour opened: far enough for a detour's S too.
        const double see_m = in.blind_m - free_ahead + 2.0 * cell_m_;
        const double want_m = backups_done_ > 0 ? std::max(see_m, o_.backup_room_m) : see_m;
        // Never into what the map holds behind (the camera does not see there).
        const double room_m = clearBehindM(*in.map, in.X_OB, want_m);
        if (room_m >= 2.0 * cell_m_) {
          if (backups_done_ == 0) first_backup_at_ = in.X_OB;
          ++backups_done_;
          backing_from_ = in.X_OB;
          backing_m_ = room_m;
          stopped_since_s_.reset();
          out->event = AvoidanceEvent::kBackUp;
          out->cause = format(
              "the obstacle %.2f m ahead is on floor the camera cannot see; backing "
              "up %.2f m to see it again",
              free_ahead, backing_m_);
          if (backing_m_ > see_m + 1e-6) out->cause += " and to have room for a detour";
          if (backing_m_ < see_m - 1e-6) out->cause += " (as far as the map is clear behind)";
          return;
        }
      }
      out->event = AvoidanceEvent::kBlocked;
      out->cause = format("no open detour for %.1f s; the obstacle %.2f m ahead",
                          in.t_s - *stopped_since_s_, free_ahead);
    }
  } else {
    stopped_since_s_.reset();
    // The back-ups count until the robot has driven on 0.3 m past where they began: just after a
    // long one the corridor may look clear, the obstacle beyond its look-ahead, and the robot
    // would stop there and back up again without end.
    if (backups_done_ > 0 && !block.blocked && !ahead.blocked && first_backup_at_) {
      const Pose2& b = *first_backup_at_;
      const double on = (in.X_OB.x - b.x) * std::cos(b.yaw) + (in.X_OB.y - b.y) * std::sin(b.yaw);
      if (on > 0.3) {
        backups_done_ = 0;
        first_backup_at_.reset();
      }
    }
  }
}

double AvoidanceController::clearBehindM(const mapping::ObstacleMap& map, const Pose2& X_OB,
                                         double distance_m) const {
  // What backing straight sweeps is the floor behind the footprint's rear edge: the footprint's
  // last cell of depth, its width, swept back every half cell, up to the first pose within the
  // safety distance of a mapped cell (what the camera saw of that floor before). Cells ahead or
  // beside (the obstacle the robot backs away from) are not in its way.
  mapping::Footprint strip = footprint_;
  strip.length_m = cell_m_;
  strip.center_x_m = footprint_.center_x_m - 0.5 * footprint_.length_m + 0.5 * cell_m_;
  std::vector<Eigen::Vector3d> poses;
  const double step = 0.5 * cell_m_;
  for (double s = 0.0; s <= distance_m + 1e-9; s += step) {
    poses.emplace_back(X_OB.x - s * std::cos(X_OB.yaw), X_OB.y - s * std::sin(X_OB.yaw), X_OB.yaw);
  }
  const auto check = map.checkFootprint(poses, strip, o_.poh.safety_m, false);
  if (check.first_too_close < 0) return distance_m;
  return std::max(0.0, (check.first_too_close - 1) * step);
}

double AvoidanceController::backUp(const mapping::ObstacleMap& map, const Pose2& X_OB,
                                   double distance_m, double min_m) {
  const double room_m = clearBehindM(map, X_OB, distance_m);
  if (room_m < min_m) return 0.0;
  detour_.reset();
  last_direction_B_.reset();
  stopped_since_s_.reset();
  backing_from_ = X_OB;
  backing_m_ = room_m;
  return room_m;
}

AvoidanceCommand AvoidanceController::update(const AvoidanceInput& in) {
  AvoidanceCommand out;
  out.track = in.track;
  if (!o_.enabled || !in.tracked || in.tracked->empty() || !in.map) return out;
  if (backing_from_) {
    // Straight back on odometry over the floor just driven, then look again.
    const double backed = std::hypot(in.X_OB.x - backing_from_->x, in.X_OB.y - backing_from_->y);
    if (backed < backing_m_) {
      out.track.v_mps = -o_.backup_speed_mps;
      out.track.omega_radps = 0.0;
      out.free_ahead_m = free_ahead_m_;
      return out;
    }
    backing_from_.reset();
  }
  const Eigen::Vector2d p_OB(in.X_OB.x, in.X_OB.y);
  const double radius = o_.poh.window_m + o_.poh.robot_radius_m;
  const auto cells_O = in.map->occupiedCells(p_OB, radius);
  if (cells_O.empty() && !detour_) {
    // Nothing mapped within the window (the common case): every sector is free and nothing
    // blocks the path or the speed.
    const std::vector<double> all_free(static_cast<std::size_t>(o_.poh.sectors), o_.poh.window_m);
    schmitt_.update(all_free, 0.0, 0.0);  // all open, as above tau_high
    single_.update(all_free, 0.0, 0.0);
    out.free_ahead_m = free_ahead_m_ = o_.poh.window_m;
    last_vfh_B_.reset();
    last_vfh_single_B_.reset();
    stopped_since_s_.reset();
    return out;
  }
  // The POH from the map around the robot, in B, and its Schmitt-triggered binary state.
  std::vector<Eigen::Vector2d> cells_B;
  const Pose2 X_BO = in.X_OB.inverse();
  for (const auto& c : cells_O) cells_B.push_back(X_BO.apply(c));
  const std::vector<double> free_B = polarFreeDistance(cells_B, cell_m_, o_.poh);
  schmitt_.update(free_B, thresholds_.high_m, thresholds_.low_m);
  single_.update(free_B, thresholds_.tau_m, thresholds_.tau_m);  // the paper's single threshold
  buildPath(in);
  const double s0 = std::max(in.tracked->firstKnotS(), in.tracked_s_m - 1.0);
  const double s_robot =
      path_.project(p_OB, path_.firstKnotS() + (in.tracked_s_m - s0), 1.0).at.s_m;
  choose(cells_B, in.X_OB, s_robot, &out);
  // Only cells seen as occupied more than once count for the path and the speed (a single
  // misplaced foot: a face of floor colour, a shadow's edge), and only those with an occupied
  // neighbour take the robot off its path (an isolated speck of the floor's texture under noise).
  const auto confirmed_O = in.map->occupiedCells(p_OB, radius, 1.5);
  s_stop_.reset();
  s_end_ = in.goal_known ? path_.lastKnotS() : kNoEnd;
  if (in.goal_known && in.goal_O) {
    s_stop_ = path_.project(*in.goal_O).at.s_m - in.stop_short_m;
    const double front_x = footprint_.center_x_m + 0.5 * footprint_.length_m;
    s_end_ = std::min(s_end_, *s_stop_ + front_x + o_.poh.safety_m);
  }
  const std::vector<Eigen::Vector2d> corridor_cells_O = clusteredCells(confirmed_O, cell_m_);
  const Blockage block = corridorBlockage(path_, s_robot, corridor_cells_O, o_, s_end_);
  if (detour_) followDetour(in, block, corridor_cells_O, s_robot, &out);
  // No open detour yet: go on along the path no faster than lets the robot stop short of the
  // obstacle (the cap below), seeing more of it, and plan again every cycle.
  if (!detour_ && block.blocked) planDetour(in, block, free_B, corridor_cells_O, &out);
  if (detour_) out.track = followCurve(detour_->curve, in.X_OB, &detour_s_, tracking_);
  capSpeed(in, block, confirmed_O, s_robot, &out);
  out.on_detour = detour_.has_value();
  return out;
}

}  // namespace mmh::navigation
