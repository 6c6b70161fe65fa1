#include "mmh/sim/observer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mmh/common/error.hpp"

namespace mmh::sim {

TruePath::TruePath(const World& world, const std::string& goal_ring,
                   const Eigen::Vector2d& p_W_start, double back_extension_m) {
  std::vector<const FloorMark*> strips;
  for (const auto& m : world.marks) {
    if (m.shape == FloorMark::Shape::kStrip && !m.docking) strips.push_back(&m);
  }
  const FloorMark* ring = world.findMark(goal_ring);
  if (!ring || ring->shape != FloorMark::Shape::kRing) {
    throw InputError("world: no ring mark named '" + goal_ring + "'");
  }
  const auto centre = [](const FloorMark& m) { return Eigen::Vector2d(m.X_WK.x, m.X_WK.y); };
  if (!world.path.empty()) {
    // The curve the marks were laid along, extended back along its start.
    const Pose2& s0 = world.path.samples.front();
    p_W_.push_back(
        {s0.x - back_extension_m * std::cos(s0.yaw), s0.y - back_extension_m * std::sin(s0.yaw)});
    for (const Pose2& X : world.path.samples) p_W_.push_back({X.x, X.y});
    return;
  }
  if (strips.empty()) {
    const Eigen::Vector2d dir = (centre(*ring) - p_W_start).normalized();
    p_W_ = {p_W_start - back_extension_m * dir, centre(*ring)};
    return;
  }
  const Eigen::Vector2d first = centre(*strips.front());
  const Eigen::Vector2d next = strips.size() > 1 ? centre(*strips[1]) : centre(*ring);
  Eigen::Vector2d axis(std::cos(strips.front()->X_WK.yaw), std::sin(strips.front()->X_WK.yaw));
  if (axis.dot(next - first) < 0.0) axis = -axis;
  p_W_.push_back(first - back_extension_m * axis);
  for (const FloorMark* m : strips) p_W_.push_back(centre(*m));
  p_W_.push_back(centre(*ring));
}

double TruePath::signedDistance(const Eigen::Vector2d& p) const { return project(p).d_m; }

TruePath::Projection TruePath::project(const Eigen::Vector2d& p) const {
  double best = std::numeric_limits<double>::infinity();
  double sign = 1.0, s_best = 0.0, s_seg = 0.0;
  for (std::size_t i = 0; i + 1 < p_W_.size(); ++i) {
    const Eigen::Vector2d a = p_W_[i], ab = p_W_[i + 1] - a;
    const double len2 = ab.squaredNorm();
    if (len2 < 1e-18) continue;
    const double t = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
    const double d = (p - (a + t * ab)).norm();
    if (d < best) {
      best = d;
      const Eigen::Vector2d ap = p - a;
      sign = ab.x() * ap.y() - ab.y() * ap.x() >= 0.0 ? 1.0 : -1.0;
      s_best = s_seg + t * std::sqrt(len2);
    }
    s_seg += std::sqrt(len2);
  }
  return {s_best, sign * best};
}

namespace {
/// The goal ring's centre (TruePath, built first, has checked that the ring exists).
Eigen::Vector2d ringCentre(const World& world, const std::string& goal_ring) {
  const FloorMark* ring = world.findMark(goal_ring);
  return {ring->X_WK.x, ring->X_WK.y};
}
}  // namespace

Observer::Observer(const World& world, const std::string& goal_ring,
                   const Eigen::Vector2d& p_W_start, const drivers::BaseConfig& base,
                   double designated_stop_distance_m, double settle_distance_m)
    : path_(world, goal_ring, p_W_start),
      p_W_ring_(ringCentre(world, goal_ring)),
      base_(base),
      designated_stop_m_(designated_stop_distance_m),
      settle_m_(settle_distance_m) {
  // Obstacles in the robot's lane: their outline, sampled every 2 cm, against the true path.
  const double lane = 0.5 * base.width_m + 0.05;
  double s_last = -std::numeric_limits<double>::infinity();
  for (const Solid& o : world.solids) {
    if (o.is_station) continue;
    std::vector<Eigen::Vector2d> outline;
    if (o.shape == Solid::Shape::kCylinder) {
      for (int k = 0; k < 90; ++k) {
        const double a = 2.0 * kPi * k / 90.0;
        outline.push_back(Eigen::Vector2d(o.X_WS.x, o.X_WS.y) +
                          o.radius_m * Eigen::Vector2d(std::cos(a), std::sin(a)));
      }
    } else {
      const double hx = 0.5 * o.size_m.x(), hy = 0.5 * o.size_m.y();
      const Eigen::Vector2d c[4] = {{hx, hy}, {-hx, hy}, {-hx, -hy}, {hx, -hy}};
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector2d a = c[k], b = c[(k + 1) % 4];
        const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.02)));
        for (int j = 0; j < n; ++j) outline.push_back(o.X_WS.apply(a + (b - a) * j / n));
      }
    }
    bool on_path = false;
    double s_max = -std::numeric_limits<double>::infinity();
    for (const Eigen::Vector2d& p : outline) {
      const TruePath::Projection pr = path_.project(p);
      on_path = on_path || std::abs(pr.d_m) <= lane;
      s_max = std::max(s_max, pr.s_m);
    }
    if (!on_path) continue;
    ++s_.obstacles_on_path;
    s_last = std::max(s_last, s_max);
  }
  if (s_.obstacles_on_path > 0) s_rejoined_m_ = s_last + 1.5;
}

double Observer::record(const Pose2& X_WB) {
  if (has_last_) travelled_m_ += std::hypot(X_WB.x - last_.x, X_WB.y - last_.y);
  has_last_ = true;
  last_ = X_WB;
  const TruePath::Projection pr = path_.project({X_WB.x, X_WB.y});
  const double d = pr.d_m;
  if (pr.s_m > s_rejoined_m_) {
    s_.max_lateral_error_past_obstacles_m =
        std::max(s_.max_lateral_error_past_obstacles_m, std::abs(d));
  }
  sum_sq_ += d * d;
  ++n_;
  s_.max_lateral_error_m = std::max(s_.max_lateral_error_m, std::abs(d));
  if (travelled_m_ > 1.0) {
    sum_sq_1m_ += d * d;
    ++n_1m_;
    s_.max_lateral_error_after_1m_m = std::max(s_.max_lateral_error_after_1m_m, std::abs(d));
  }
  if (travelled_m_ > settle_m_) {
    sum_sq_settled_ += d * d;
    ++n_settled_;
  }
  return d;
}

void Observer::recordClearance(double clearance_m) {
  s_.min_clearance_m = std::min(s_.min_clearance_m, clearance_m);
}

Scores Observer::finish(const Pose2& X_WB_final) {
  s_.rms_lateral_error_m = n_ ? std::sqrt(sum_sq_ / n_) : 0.0;
  s_.settled_rms_lateral_error_m = n_settled_ ? std::sqrt(sum_sq_settled_ / n_settled_) : 0.0;
  s_.rms_lateral_error_after_1m_m = n_1m_ ? std::sqrt(sum_sq_1m_ / n_1m_) : 0.0;
  const Eigen::Vector2d p_BR = X_WB_final.inverse().apply(p_W_ring_);
  s_.stop_distance_m = p_BR.x() - base_.frontEdgeX();
  s_.stop_error_m = s_.stop_distance_m - designated_stop_m_;
  s_.stop_lateral_offset_m = p_BR.y();
  return s_;
}

}  // namespace mmh::sim
