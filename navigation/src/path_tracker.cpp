#include "mmh/navigation/path_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mmh::navigation {

namespace {
constexpr double kBackExtensionM = 5.0;   ///< the curve's line behind the first mark
constexpr double kAheadExtensionM = 4.0;  ///< and ahead along the last one
constexpr double kProjectionWindowM = 0.5;
constexpr double kSightingFade = 0.9;
constexpr std::size_t kKnotsBehind = 2;  ///< the curve starts this many marks behind the nearest
/// A mark (or the goal ring) that moved less than this since the fit leaves the curve as it is.
constexpr double kRefitMoveM = 2e-4;
/// A junction's corner is driven as an arc of this tangent length (0.12 m radius at 45 deg, 10 mm
/// inside the corner): slow, but on the tape.
constexpr double kCornerTangentM = 0.05;
/// A strip continues the path when the chord to it lies within this of the fan between the
/// directions of the strip before it and its own (continuesSmoothly), or within kChordSlackM.
constexpr double kChordToleranceRad = 15.0 * kPi / 180.0;
constexpr double kChordSlackM = 0.05;
/// A kink: consecutive strips turning by this or more, their lines crossing this unevenly.
constexpr double kKinkMinRad = 35.0 * kPi / 180.0;
constexpr double kKinkTangentRatio = 1.5;

/// The kink between knots a and b (where a branch turns off): a short arc at the intersection of
/// their lines, as two knots; nothing when the lines do not meet between them.
void addCorner(const PathKnot& a, const PathKnot& b, std::vector<PathKnot>* knots) {
  const Eigen::Vector2d La(std::cos(a.theta_rad), std::sin(a.theta_rad));
  const Eigen::Vector2d Lb(std::cos(b.theta_rad), std::sin(b.theta_rad));
  const double c = La.x() * Lb.y() - La.y() * Lb.x();
  if (std::abs(c) < 0.1) return;  // under ~6 deg: no corner to speak of
  const Eigen::Vector2d ab = b.p - a.p;
  const double ta = (ab.x() * Lb.y() - ab.y() * Lb.x()) / c;  // a.p + ta La on b's line
  const Eigen::Vector2d X = a.p + ta * La;
  const double tb = (b.p - X).dot(Lb);
  const double t = std::min({kCornerTangentM, 0.45 * ta, 0.45 * tb});
  if (ta <= 0.0 || tb <= 0.0 || t < 0.02) return;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  knots->push_back({X - t * La, a.theta_rad, nan});
  knots->push_back({X + t * Lb, b.theta_rad, nan});
}

/// Where two strips' lines cross: the arc lengths along a's line (from a) and along b's line (to
/// b); nullopt when they are nearly parallel.
std::optional<std::pair<double, double>> crossing(const PathKnot& a, const PathKnot& b) {
  const Eigen::Vector2d La(std::cos(a.theta_rad), std::sin(a.theta_rad));
  const Eigen::Vector2d Lb(std::cos(b.theta_rad), std::sin(b.theta_rad));
  const double c = La.x() * Lb.y() - La.y() * Lb.x();
  if (std::abs(c) < 0.1) return std::nullopt;
  const Eigen::Vector2d ab = b.p - a.p;
  const double ta = (ab.x() * Lb.y() - ab.y() * Lb.x()) / c;
  return std::make_pair(ta, (b.p - (a.p + ta * La)).dot(Lb));
}

/// Whether the tape kinks between consecutive strips a and b (a corner without an arc): they turn
/// by kKinkMinRad or more, and their lines cross between them unevenly (an arc through both would
/// be tangent to both lines at the same distance from the crossing; a line running into an arc
/// seen by sparse strips can look the same, and is then cut by at most the arc's bulge).
bool kinks(const PathKnot& a, const PathKnot& b) {
  if (std::abs(wrapAngle(b.theta_rad - a.theta_rad)) < kKinkMinRad) return false;
  const auto x = crossing(a, b);
  if (!x || x->first < 0.05 || x->second < 0.05) return false;
  return std::max(x->first, x->second) > kKinkTangentRatio * std::min(x->first, x->second);
}

/// The nearest of `rays` that `ray` lies ahead of, within 2 m and 50 deg of its direction: the
/// strip it would continue.
const PathRay* stripBefore(const std::vector<PathRay>& rays, const PathRay& ray) {
  const PathRay* before = nullptr;
  double best = std::numeric_limits<double>::infinity();
  for (const PathRay& r : rays) {
    const Eigen::Vector2d L(std::cos(r.theta_O_rad), std::sin(r.theta_O_rad));
    const Eigen::Vector2d d = ray.p_OK - r.p_OK;
    const double ahead = d.dot(L);
    const double across = std::abs(L.x() * d.y() - L.y() * d.x());
    if (ahead < 0.05 || d.norm() > 2.0 || std::atan2(across, ahead) > deg2rad(50.0)) continue;
    if (d.norm() < best) {
      best = d.norm();
      before = &r;
    }
  }
  return before;
}

double distanceBetween(const PathRay& a, const PathRay& b) { return (a.p_OK - b.p_OK).norm(); }

/// Whether `ray` runs beside one of `rays`: nearly parallel to it (within 30 deg), level with it
/// (within 0.6 m along) and 0.3-1.5 m to its side: a line laid next to the path, not the path.
bool besidePath(const std::vector<PathRay>& rays, const PathRay& ray) {
  for (const PathRay& r : rays) {
    const Eigen::Vector2d L(std::cos(r.theta_O_rad), std::sin(r.theta_O_rad));
    const Eigen::Vector2d d = ray.p_OK - r.p_OK;
    const double across = std::abs(L.x() * d.y() - L.y() * d.x());
    if (std::abs(d.dot(L)) < 0.6 && across > 0.3 && across < 1.5 &&
        std::abs(wrapAngle(ray.theta_O_rad - r.theta_O_rad)) < deg2rad(30.0)) {
      return true;
    }
  }
  return false;
}
}  // namespace

double lateralAccelSpeed(double curvature_per_m, double lateral_accel_mps2) {
  const double k = std::abs(curvature_per_m);
  if (k < 1e-9) return std::numeric_limits<double>::infinity();
  return std::sqrt(lateral_accel_mps2 / k);
}

double curveSpeedCap(const PathCurve& curve, double s_m, const CurveSpeedOptions& o) {
  double cap = std::numeric_limits<double>::infinity();
  constexpr double kStepM = 0.02;
  for (double ds = 0.0; ds <= o.preview_m + 1e-9; ds += kStepM) {
    const double v = lateralAccelSpeed(curve.at(s_m + ds).curvature_per_m, o.lateral_accel_mps2);
    if (std::isinf(v)) continue;
    cap = std::min(cap, std::sqrt(v * v + 2.0 * o.decel_mps2 * ds));
  }
  return cap;
}

std::string PathTrackerOptions::validate() const { return steering.validate(); }

PathTrackerOptions loadPathTrackerOptions(const ConfigNode& node) {
  PathTrackerOptions o;
  o.steering = loadSteeringOptions(node);
  o.model =
      node.choice("path_model", {"curve", "rays"}) == "rays" ? PathModel::kRays : PathModel::kCurve;
  o.lookahead_m = node.number("lookahead_m", 0.0, 2.0);
  o.curve_speed.lateral_accel_mps2 = node.number("lateral_accel_max_mps2", 0.01, 10.0);
  o.curve_speed.decel_mps2 = node.number("curve_decel_mps2", 0.01, 10.0);
  o.curve_speed.preview_m = node.number("curve_preview_m", 0.0, 5.0);
  o.merge_radius_m = node.number("merge_radius_m", 0.01, 2.0);
  o.switch_lead_m = node.number("switch_lead_m", -1.0, 1.0);
  o.search_speed_mps = node.number("search_speed_mps", 0.0, 2.0);
  o.lost_distance_m = node.number("lost_distance_m", 0.1, 100.0);
  return o;
}

PathTracker::PathTracker(const PathTrackerOptions& options) : o_(options) {}

const PathRay* PathTracker::activeRay() const {
  return active_ >= 0 ? &rays_[static_cast<std::size_t>(active_)] : nullptr;
}

void PathTracker::observe(const Pose2& X_OB, const std::vector<MarkObservation>& marks) {
  // Nearest first, so that marks seen together are remembered in path order.
  std::vector<const MarkObservation*> strips;
  for (const auto& m : marks) {
    if (m.type == MarkObservation::Type::kStrip) strips.push_back(&m);
  }
  std::sort(strips.begin(), strips.end(), [](const auto* a, const auto* b) {
    return a->p_BK.squaredNorm() < b->p_BK.squaredNorm();
  });
  for (const MarkObservation* m : strips) addStrip(X_OB, *m);
}

void PathTracker::addStrip(const Pose2& X_OB, const MarkObservation& m) {
  travelled_since_mark_m_ = 0.0;
  const Eigen::Vector2d p_OK = X_OB.apply(m.p_BK);
  const double axis = X_OB.yaw + m.orientation_B_rad;
  const auto near = [&](const PathRay& r) { return (r.p_OK - p_OK).norm() < o_.merge_radius_m; };
  auto it = std::find_if(rays_.begin(), rays_.end(), near);
  // A sighting's weight falls with the square of its range: a camera pose error (the hand-eye
  // error the software is not told) moves a floor point by about range x angle, so near
  // sightings are the better ones. Older sightings fade (x0.9 each) as odometry drifts.
  const double range = std::max(m.p_BK.norm(), 0.5);
  const double w_new = 1.0 / (range * range);
  // Same mark: weighted running mean of position and direction (the sign of the direction kept
  // from the first sighting); true when it moved enough to refit the curve (0.2 mm or 0.01 deg).
  const auto fold = [&](PathRay& r) {
    const double a = wrapAngle(axis - r.theta_O_rad);
    const double aligned = std::abs(a) > 0.5 * kPi ? axis + kPi : axis;
    r.weight = kSightingFade * r.weight + w_new;
    const double w = w_new / r.weight;
    const Eigen::Vector2d p_new = (1.0 - w) * r.p_OK + w * p_OK;
    const double dtheta = w * wrapAngle(aligned - r.theta_O_rad);
    const bool moved = (p_new - r.p_OK).norm() > kRefitMoveM || std::abs(dtheta) > deg2rad(0.01);
    r.p_OK = p_new;
    r.theta_O_rad = wrapAngle(r.theta_O_rad + dtheta);
    ++r.observations;
    return moved;
  };
  if (it == rays_.end()) {
    // A strip not followed (a branch not taken, a station's positioning strip beside the path)
    // seen again: refined as the followed ones are, never followed.
    const auto ig = std::find_if(ignored_.begin(), ignored_.end(), near);
    if (ig != ignored_.end()) {
      fold(*ig);
      return;
    }
  } else {
    if (fold(*it)) curve_stale_ = true;
    return;
  }
  // New mark: the direction of travel. Where it lies ahead of a followed strip (within 2 m and
  // 50 deg of that strip's direction), the end of its axis that turns least from that strip: a
  // strip seen far along a bend points away from the heading (past ~75 deg the end closest to the
  // heading is the wrong one, and the path then ran back on itself there). Otherwise, and where
  // the axis lies nearly across that strip (a branch's first strip), the end closest to the
  // heading; when the axis is nearly across the heading too, the end pointing away from the robot.
  const Eigen::Vector2d heading(std::cos(X_OB.yaw), std::sin(X_OB.yaw));
  Eigen::Vector2d dir(std::cos(axis), std::sin(axis));
  PathRay probe;
  probe.p_OK = p_OK;
  const PathRay* before = stripBefore(rays_, probe);
  const double c_before =
      before
          ? dir.dot(Eigen::Vector2d(std::cos(before->theta_O_rad), std::sin(before->theta_O_rad)))
          : 0.0;
  const double c = dir.dot(heading);
  if (std::abs(c_before) >= 0.26) {
    if (c_before < 0.0) dir = -dir;
  } else if (std::abs(c) < 0.26) {
    if (dir.dot(p_OK - Eigen::Vector2d(X_OB.x, X_OB.y)) < 0.0) dir = -dir;
  } else if (c < 0.0) {
    dir = -dir;
  }
  PathRay ray;
  ray.p_OK = p_OK;
  ray.theta_O_rad = std::atan2(dir.y(), dir.x());
  ray.observations = 1;
  ray.weight = w_new;
  if (offPath(&ray)) {
    ignored_.push_back(ray);
    return;
  }
  insertRay(ray);
}

void PathTracker::takeBranch(const Eigen::Vector2d& p_OJ, Turn turn, double branch_split_rad) {
  if (branch_ && branch_->turn == turn && (branch_->p_OJ - p_OJ).norm() < 0.3) {
    // The same junction's ring seen again (closer, so better): the branch stays as chosen.
    if ((branch_->p_OJ - p_OJ).norm() > kRefitMoveM) curve_stale_ = true;
    branch_->p_OJ = p_OJ;
    return;
  }
  // The way in: the direction in which the path runs into the ring from the last mark behind it
  // (out of that mark's bend, when it lies on one: a ring just past a corner is met along the
  // line leaving the corner, not along the curve's extension of the corner's last strip).
  double theta = rays_.empty() ? 0.0 : rays_.back().theta_O_rad;
  if (!curve_.empty()) theta = curve_.project(p_OJ).at.theta_rad;
  std::vector<PathKnot> marks;
  for (const PathRay& r : rays_) marks.push_back({r.p_OK, r.theta_O_rad});
  estimateCurvatures(&marks);
  const Eigen::Vector2d L0(std::cos(theta), std::sin(theta));
  const PathKnot* behind = nullptr;
  for (const PathKnot& k : marks) {
    if ((k.p - p_OJ).dot(L0) < -0.05) behind = &k;
  }
  if (behind) theta = exitDirection(*behind, p_OJ);
  branch_ = Branching{p_OJ, theta, turn, branch_split_rad};
  for (PathRay& r : rays_) r.on_branch = false;  // a new junction: its branches start afresh
}

bool continuesSmoothly(const PathRay& before, const PathRay& ray) {
  // A smooth path (a line, an arc, a line into an arc or out of one) from `before` turns by
  // dtheta to `ray`, and the chord between them runs at an angle between 0 and dtheta from
  // before's direction. A strip of another line seen from the side (a merging line pointing onto
  // the path, a parallel line beside it) lies off that fan: beside the path, or on the side away
  // from its turn.
  const Eigen::Vector2d L(std::cos(before.theta_O_rad), std::sin(before.theta_O_rad));
  const Eigen::Vector2d d = ray.p_OK - before.p_OK;
  const double ahead = d.dot(L);
  const double across = L.x() * d.y() - L.y() * d.x();
  const double turn = wrapAngle(ray.theta_O_rad - before.theta_O_rad);
  const double chord = std::atan2(across, ahead);
  const double lo = std::min(0.0, turn) - kChordToleranceRad;
  const double hi = std::max(0.0, turn) + kChordToleranceRad;
  const double outside = chord < lo ? lo - chord : (chord > hi ? chord - hi : 0.0);
  // A short chord's angle is noisy: 5 cm across the fan's edge are always within.
  return d.norm() * std::sin(std::min(outside, 0.5 * kPi)) < kChordSlackM;
}

std::optional<PathKnot> PathTracker::joinPoint(const PathRay& before, const PathRay& line,
                                               const PathRay& ray) {
  // The way on runs into `line` where their lines cross, ahead of both strips and before `ray`.
  const PathKnot a{before.p_OK, before.theta_O_rad};
  const PathKnot g{line.p_OK, line.theta_O_rad};
  const auto x = crossing(a, g);
  if (!x || x->first < 0.05 || x->second > -0.05) return std::nullopt;  // X ahead of both
  const Eigen::Vector2d X =
      a.p + x->first * Eigen::Vector2d(std::cos(a.theta_rad), std::sin(a.theta_rad));
  const Eigen::Vector2d Lg(std::cos(g.theta_rad), std::sin(g.theta_rad));
  if ((ray.p_OK - X).dot(Lg) < 0.05) return std::nullopt;
  return PathKnot{X, g.theta_rad, 0.0};
}

bool PathTracker::offPath(PathRay* ray_io) const {
  PathRay& ray = *ray_io;
  const PathRay* before = stripBefore(rays_, ray);
  const PathRay* before_ignored = stripBefore(ignored_, ray);
  const bool past_junction =
      branch_ && (ray.p_OK - branch_->p_OJ)
                         .dot(Eigen::Vector2d(std::cos(branch_->theta_in_rad),
                                              std::sin(branch_->theta_in_rad))) > 0.0;
  const auto startsBranch = [&] {
    // The first strip past a junction's ring: its branch told apart by its direction.
    const Turn turn =
        turnOfAngle(wrapAngle(ray.theta_O_rad - branch_->theta_in_rad), branch_->split_rad);
    if (turn != branch_->turn) return true;
    ray.on_branch = true;
    ray.corner_before = turn != Turn::kStraight;
    return false;
  };
  if (past_junction && before && !before->on_branch) {
    // Ahead of the way in: a branch starts here, unless the strip continues one not taken.
    if (before_ignored && distanceBetween(*before_ignored, ray) < distanceBetween(*before, ray)) {
      return true;
    }
    return startsBranch();
  }
  if (before && continuesSmoothly(*before, ray)) {
    ray.on_branch = past_junction;
    if (merging_ && before_ignored && continuesSmoothly(*before_ignored, ray)) {
      ray.join_before = joinPoint(*before, *before_ignored, ray);
    }
    return false;
  }
  // Beside the path ahead (a line merging from the side, a parallel one), or continuing a strip
  // not followed: not the way on.
  if (before || before_ignored || besidePath(rays_, ray)) return true;
  return past_junction && startsBranch();
}

void PathTracker::setGoalPoint(const Eigen::Vector2d& p_OK) {
  if (goal_O_ && (*goal_O_ - p_OK).norm() < kRefitMoveM) return;
  goal_O_ = p_OK;
  curve_stale_ = true;
}

void PathTracker::insertRay(const PathRay& ray) {
  // Marks are mostly seen in path order, but a mark further along can show up first (a wide view
  // of a bend): the new mark goes where it lengthens the path through the centres least.
  curve_stale_ = true;
  if (rays_.empty()) {
    rays_.push_back(ray);
    return;
  }
  const auto dist = [&](std::size_t i) { return (rays_[i].p_OK - ray.p_OK).norm(); };
  std::size_t best = rays_.size();  // after the last
  double best_cost = dist(rays_.size() - 1);
  for (std::size_t i = 0; i + 1 < rays_.size(); ++i) {
    const double cost = dist(i) + dist(i + 1) - (rays_[i + 1].p_OK - rays_[i].p_OK).norm();
    if (cost < best_cost) {
      best_cost = cost;
      best = i + 1;
    }
  }
  // Before the first only when it lies behind the first mark's direction; there, before it on a
  // tie too (a second mark seen behind the only one so far: a nearer strip hidden at first, by
  // the fingers or an obstacle, costs the same on either side of it).
  const Eigen::Vector2d L0(std::cos(rays_[0].theta_O_rad), std::sin(rays_[0].theta_O_rad));
  if ((ray.p_OK - rays_[0].p_OK).dot(L0) < 0.0 && dist(0) <= best_cost) best = 0;
  rays_.insert(rays_.begin() + static_cast<std::ptrdiff_t>(best), ray);
  if (active_ >= static_cast<int>(best)) ++active_;
}

bool PathTracker::shouldSwitch(int i, const Eigen::Vector2d& p_OB) const {
  const PathRay& a = rays_[static_cast<std::size_t>(i)];
  const PathRay& b = rays_[static_cast<std::size_t>(i) + 1];
  const Eigen::Vector2d La(std::cos(a.theta_O_rad), std::sin(a.theta_O_rad));
  const Eigen::Vector2d Lb(std::cos(b.theta_O_rad), std::sin(b.theta_O_rad));
  const auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
    return u.x() * v.y() - u.y() * v.x();
  };
  const double c = cross(La, Lb);
  const Eigen::Vector2d ab = b.p_OK - a.p_OK;
  if (std::abs(c) > 0.05) {
    const double s = cross(ab, Lb) / c;  // a.p + s La lies on b's line
    if (s > -0.5 && s < ab.norm() + 0.5) {
      const Eigen::Vector2d X = a.p_OK + s * La;
      return (p_OB - X).dot(La) >= -o_.switch_lead_m;
    }
  }
  return (p_OB - b.p_OK).dot(Lb) >= -o_.switch_lead_m;
}

TrackCommand PathTracker::update(const Pose2& X_OB) {
  if (last_pose_) {
    travelled_since_mark_m_ += std::hypot(X_OB.x - last_pose_->x, X_OB.y - last_pose_->y);
  }
  last_pose_ = X_OB;
  TrackCommand cmd;
  if (lost_ || travelled_since_mark_m_ > o_.lost_distance_m) {
    lost_ = true;
    cmd.status = TrackStatus::kLost;
    return cmd;
  }
  if (rays_.empty()) {
    cmd.status = TrackStatus::kSearching;
    cmd.v_mps = o_.search_speed_mps;
    return cmd;
  }
  cmd.status = TrackStatus::kTracking;
  cmd.has_reference = true;
  cmd.speed_cap_mps = std::numeric_limits<double>::infinity();
  if (o_.model == PathModel::kRays) {
    followRays(X_OB, &cmd);
  } else {
    followCurve(X_OB, &cmd);
  }
  return cmd;
}

void PathTracker::followRays(const Pose2& X_OB, TrackCommand* cmd) {
  // Hand over to the next ray where the two rays' lines cross (the bisector of a corner), or at
  // the next mark's start when they are parallel.
  const Eigen::Vector2d p_OB(X_OB.x, X_OB.y);
  if (active_ < 0) active_ = 0;
  while (active_ + 1 < static_cast<int>(rays_.size()) && shouldSwitch(active_, p_OB)) ++active_;
  const PathRay& r = rays_[static_cast<std::size_t>(active_)];
  const Eigen::Vector2d L(std::cos(r.theta_O_rad), std::sin(r.theta_O_rad));
  const Eigen::Vector2d rel = p_OB - r.p_OK;
  // Eq. (5): d = sign(theta_lr) |L x r|, positive left of the ray; theta_err = theta - theta_l.
  cmd->d_m = L.x() * rel.y() - L.y() * rel.x();
  cmd->theta_err_rad = wrapAngle(X_OB.yaw - r.theta_O_rad);
  cmd->theta_steer_rad = steeringAngle(cmd->d_m, cmd->theta_err_rad, o_.steering);
  cmd->v_mps = headingSpeed(cmd->theta_steer_rad, o_.steering);
  cmd->omega_radps = turnRate(cmd->theta_steer_rad, o_.steering);
}

void PathTracker::followCurve(const Pose2& X_OB, TrackCommand* cmd) {
  const Eigen::Vector2d p_OB(X_OB.x, X_OB.y);
  // The curve runs from two marks behind the one nearest the robot: the path already driven is
  // not needed, and the refit costs the same however long the route.
  std::size_t nearest = 0;
  for (std::size_t i = 1; i < rays_.size(); ++i) {
    if ((rays_[i].p_OK - p_OB).squaredNorm() < (rays_[nearest].p_OK - p_OB).squaredNorm()) {
      nearest = i;
    }
  }
  const std::size_t first = nearest > kKnotsBehind ? nearest - kKnotsBehind : 0;
  if (first != first_knot_) curve_stale_ = true;
  if (curve_stale_) {
    first_knot_ = first;
    std::vector<PathKnot> marks;
    for (std::size_t i = first; i < rays_.size(); ++i) {
      marks.push_back({rays_[i].p_OK, rays_[i].theta_O_rad});
    }
    estimateCurvatures(&marks);
    // The junction's ring lies on the way in, the last mark before the split: a knot between the
    // last strip behind it and the first ahead (seen close, it places the corner).
    std::size_t ring_after = marks.size();
    if (branch_) {
      const Eigen::Vector2d L_in(std::cos(branch_->theta_in_rad), std::sin(branch_->theta_in_rad));
      for (std::size_t i = 0; i < marks.size(); ++i) {
        if ((marks[i].p - branch_->p_OJ).dot(L_in) < -0.05) ring_after = i;
      }
    }
    std::vector<PathKnot> knots;
    for (std::size_t i = 0; i < marks.size(); ++i) {
      const PathRay& ray = rays_[first + i];
      if (i > 0 && ray.join_before) {
        // Merging: the way on kinks onto the line it joins there, then runs along it.
        const PathKnot& X = *ray.join_before;
        const Eigen::Vector2d Lg(std::cos(X.theta_rad), std::sin(X.theta_rad));
        addCorner(knots.back(), {X.p + (marks[i].p - X.p).dot(Lg) * Lg, X.theta_rad}, &knots);
      } else if (i > 0 && (ray.corner_before || kinks(knots.back(), marks[i]))) {
        addCorner(knots.back(), marks[i], &knots);
      }
      knots.push_back(marks[i]);
      if (i == ring_after) {
        knots.push_back({branch_->p_OJ, exitDirection(marks[i], branch_->p_OJ), 0.0});
      }
    }
    if (goal_O_) {
      // The goal ring ends the path: reached straight from where the last strip's bend ends.
      const PathKnot& last = knots.back();
      const Eigen::Vector2d chord = *goal_O_ - last.p;
      const Eigen::Vector2d L(std::cos(last.theta_rad), std::sin(last.theta_rad));
      if (chord.dot(L) > 0.5 * chord.norm() && chord.norm() > 0.1) {
        knots.push_back({*goal_O_, exitDirection(last, *goal_O_), 0.0});
      }
    }
    curve_.build(knots, kBackExtensionM, kAheadExtensionM);
    curve_stale_ = false;
    // The new curve's arc lengths differ from the old one's: find the previous closest point
    // again (it lies on the new curve too, up to the marks' update).
    s_hint_ = last_foot_O_ ? curve_.project(*last_foot_O_).at.s_m : -1.0;
  }
  *cmd = navigation::followCurve(curve_, X_OB, &s_hint_, o_);
  last_foot_O_ = curve_.at(s_hint_).p;
}

TrackCommand followCurve(const PathCurve& curve, const Pose2& X_OB, double* s_hint,
                         const PathTrackerOptions& o) {
  TrackCommand cmd;
  cmd.status = TrackStatus::kTracking;
  cmd.has_reference = true;
  const CurveProjection proj = curve.project({X_OB.x, X_OB.y}, *s_hint, kProjectionWindowM);
  *s_hint = proj.at.s_m;
  // Eqs. (5)-(6) on the curve's tangent and offset at the closest point.
  cmd.s_m = proj.at.s_m;
  cmd.d_m = proj.d_m;
  cmd.theta_err_rad = wrapAngle(X_OB.yaw - proj.at.theta_rad);
  cmd.theta_steer_rad = steeringAngle(cmd.d_m, cmd.theta_err_rad, o.steering);
  // Eq. (7), capped on curves; the curve's turn rate fed forward (zero on a line, where this is
  // the paper's law unchanged).
  cmd.speed_cap_mps = curveSpeedCap(curve, proj.at.s_m, o.curve_speed);
  const double v =
      std::max(o.steering.v_min_mps,
               std::min(headingSpeed(cmd.theta_steer_rad, o.steering), cmd.speed_cap_mps));
  cmd.curvature_per_m = curve.at(proj.at.s_m + o.lookahead_m).curvature_per_m;
  cmd.v_mps = v;
  cmd.omega_radps = std::clamp(turnRate(cmd.theta_steer_rad, o.steering) + v * cmd.curvature_per_m,
                               -o.steering.omega_max_radps, o.steering.omega_max_radps);
  return cmd;
}

}  // namespace mmh::navigation
