#include "mmh/navigation/station_approach.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mmh::navigation {

std::string StationApproachOptions::validate() const {
  if (creep_speed_mps <= 0.0) return "creep_speed_mps must be positive";
  return {};
}

StationApproachOptions loadStationApproachOptions(const ConfigNode& node, double front_edge_x_m) {
  StationApproachOptions o;
  o.front_edge_x_m = front_edge_x_m;
  o.stop_distance_m = node.number("stop_distance_m", 0.0, 5.0);
  o.decel_mps2 = node.number("decel_mps2", 0.01, 10.0);
  o.creep_speed_mps = node.number("creep_speed_mps", 0.001, 1.0);
  o.ring_merge_radius_m = node.number("ring_merge_radius_m", 0.01, 2.0);
  o.min_sightings = node.integer("min_sightings", 1, 100);
  return o;
}

StationApproach::StationApproach(const StationApproachOptions& options, const Site& site,
                                 const std::string& goal)
    : o_(options), site_(site), goal_(goal) {
  if (!site_.find(goal_)) {
    throw std::invalid_argument("StationApproach: goal station '" + goal_ + "' is not in the site");
  }
}

std::vector<MarkObservation> withoutRingFragments(const std::vector<MarkObservation>& marks,
                                                  const Pose2& X_OB,
                                                  const std::vector<RingTrack>& rings) {
  std::vector<std::pair<Eigen::Vector2d, double>> discs_O;  // centre, outer radius
  for (const RingTrack& r : rings) discs_O.emplace_back(r.p_OK, r.outer_radius_m);
  for (const MarkObservation& m : marks) {
    if (m.type == MarkObservation::Type::kRing) {
      discs_O.emplace_back(X_OB.apply(m.p_BK), m.outer_radius_m);
    }
  }
  std::vector<MarkObservation> out;
  out.reserve(marks.size());
  for (const MarkObservation& m : marks) {
    if (m.type == MarkObservation::Type::kStrip) {
      const Eigen::Vector2d p_O = X_OB.apply(m.p_BK);
      const bool fragment = std::any_of(discs_O.begin(), discs_O.end(), [&](const auto& d) {
        return (p_O - d.first).norm() <= d.second;
      });
      if (fragment) continue;
    }
    out.push_back(m);
  }
  return out;
}

void StationApproach::observe(const Pose2& X_OB, const std::vector<MarkObservation>& marks) {
  for (const MarkObservation& m : marks) {
    if (m.type != MarkObservation::Type::kRing || m.p_BK.x() <= 0.0) continue;
    const Eigen::Vector2d p_OK = X_OB.apply(m.p_BK);
    auto it = std::find_if(rings_.begin(), rings_.end(), [&](const RingTrack& r) {
      return (r.p_OK - p_OK).norm() < o_.ring_merge_radius_m;
    });
    if (it == rings_.end()) {
      rings_.push_back({p_OK, m.outer_radius_m, 0, ""});
      it = std::prev(rings_.end());
    } else {
      // Position weighted towards the latest sighting (the closest so far, and so the most
      // accurate); the radius as a running mean over the last ~10 sightings.
      it->p_OK = 0.5 * (it->p_OK + p_OK);
      const double w = 1.0 / (std::min(it->sightings, 9) + 1);
      it->outer_radius_m = (1.0 - w) * it->outer_radius_m + w * m.outer_radius_m;
    }
    ++it->sightings;
    const Station* s = site_.identify(it->outer_radius_m);
    it->station = s && it->sightings >= o_.min_sightings ? s->name : "";
  }
}

const RingTrack* StationApproach::goal() const {
  for (const auto& r : rings_) {
    if (r.station == goal_) return &r;
  }
  return nullptr;
}

ApproachCommand StationApproach::update(const Pose2& X_OB, double v_mps) const {
  ApproachCommand cmd;
  cmd.v_mps = v_mps;
  const RingTrack* g = goal();
  if (!g) return cmd;
  cmd.goal_known = true;
  const Eigen::Vector2d heading(std::cos(X_OB.yaw), std::sin(X_OB.yaw));
  const double ring_x_B = (g->p_OK - Eigen::Vector2d(X_OB.x, X_OB.y)).dot(heading);
  cmd.stop_remaining_m = ring_x_B - o_.front_edge_x_m - o_.stop_distance_m;
  if (cmd.stop_remaining_m <= 0.0) {
    cmd.arrived = true;
    cmd.v_mps = 0.0;
    return cmd;
  }
  const double v_brake = std::sqrt(2.0 * o_.decel_mps2 * cmd.stop_remaining_m);
  cmd.v_mps = std::min(v_mps, std::max(v_brake, o_.creep_speed_mps));
  return cmd;
}

}  // namespace mmh::navigation
