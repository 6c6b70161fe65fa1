#include "mmh/navigation/path_tracker.hpp"

#include <algorithm>
#include <cmath>

namespace mmh::navigation {

std::string PathTrackerOptions::validate() const { return steering.validate(); }

PathTrackerOptions loadPathTrackerOptions(const ConfigNode& node) {
  PathTrackerOptions o;
  o.steering = loadSteeringOptions(node);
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
  auto it = std::find_if(rays_.begin(), rays_.end(), [&](const PathRay& r) {
    return (r.p_OK - p_OK).norm() < o_.merge_radius_m;
  });
  if (it != rays_.end()) {
    // Same mark: running mean of position and direction over the last ~10 sightings (the sign of
    // the direction kept from the first sighting).
    const double a = wrapAngle(axis - it->theta_O_rad);
    const double aligned = std::abs(a) > 0.5 * kPi ? axis + kPi : axis;
    const int n = std::min(it->observations, 9);
    const double w = 1.0 / (n + 1);
    it->p_OK = (1.0 - w) * it->p_OK + w * p_OK;
    it->theta_O_rad = wrapAngle(it->theta_O_rad + w * wrapAngle(aligned - it->theta_O_rad));
    ++it->observations;
    return;
  }
  // New mark: the direction of travel is the end of the axis closest to the heading; when the
  // axis is nearly across the heading, the end pointing away from the robot.
  const Eigen::Vector2d heading(std::cos(X_OB.yaw), std::sin(X_OB.yaw));
  Eigen::Vector2d dir(std::cos(axis), std::sin(axis));
  const double c = dir.dot(heading);
  if (std::abs(c) < 0.26) {
    if (dir.dot(p_OK - Eigen::Vector2d(X_OB.x, X_OB.y)) < 0.0) dir = -dir;
  } else if (c < 0.0) {
    dir = -dir;
  }
  PathRay ray;
  ray.p_OK = p_OK;
  ray.theta_O_rad = std::atan2(dir.y(), dir.x());
  ray.observations = 1;
  rays_.push_back(ray);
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
  // Hand over to the next ray where the two rays' lines cross (the bisector of a corner), or at
  // the next mark's start when they are parallel.
  const Eigen::Vector2d p_OB(X_OB.x, X_OB.y);
  if (active_ < 0) active_ = 0;
  while (active_ + 1 < static_cast<int>(rays_.size()) && shouldSwitch(active_, p_OB)) ++active_;
  const PathRay& r = rays_[static_cast<std::size_t>(active_)];
  const Eigen::Vector2d L(std::cos(r.theta_O_rad), std::sin(r.theta_O_rad));
  const Eigen::Vector2d rel = p_OB - r.p_OK;
  // Eq. (5): d = sign(theta_lr) |L x r|, positive left of the ray; theta_err = theta - theta_l.
  cmd.status = TrackStatus::kTracking;
  cmd.has_reference = true;
  cmd.d_m = L.x() * rel.y() - L.y() * rel.x();
  cmd.theta_err_rad = wrapAngle(X_OB.yaw - r.theta_O_rad);
  cmd.theta_steer_rad = steeringAngle(cmd.d_m, cmd.theta_err_rad, o_.steering);
  cmd.v_mps = headingSpeed(cmd.theta_steer_rad, o_.steering);
  cmd.omega_radps = turnRate(cmd.theta_steer_rad, o_.steering);
  return cmd;
}

}  // namespace mmh::navigation
