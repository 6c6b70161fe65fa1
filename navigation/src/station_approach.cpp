#include "mmh/navigation/station_approach.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mmh::navigation {

const Station* Site::find(const std::string& name) const {
  for (const auto& s : stations) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

const Station* Site::identify(double r) const {
  const Station* best = nullptr;
  double best_err = ring_code_tolerance_m;
  for (const auto& s : stations) {
    const double err = std::abs(s.ring_outer_radius_m - r);
    if (err <= best_err) {
      best_err = err;
      best = &s;
    }
  }
  return best;
}

std::string Site::validate() const {
  for (std::size_t i = 0; i < stations.size(); ++i) {
    for (std::size_t j = i + 1; j < stations.size(); ++j) {
      if (stations[i].name == stations[j].name) return "station '" + stations[i].name + "' twice";
      if (std::abs(stations[i].ring_outer_radius_m - stations[j].ring_outer_radius_m) <=
          2.0 * ring_code_tolerance_m) {
        return "rings of '" + stations[i].name + "' and '" + stations[j].name +
               "' are too close in size to be told apart (need more than 2 x "
               "ring_code_tolerance_m)";
      }
    }
  }
  return {};
}

Site loadSiteFile(const std::string& path) {
  const ConfigNode root = ConfigNode::loadFile(path);
  Site site;
  site.ring_code_tolerance_m = root.number("ring_code_tolerance_m", 0.001, 0.5);
  const ConfigNode marks = root.child("marks");
  site.strip_length_m = marks.number("strip_length_m", 0.02, 10.0);
  site.strip_width_m = marks.number("strip_width_m", 0.005, 10.0);
  if (site.strip_width_m >= site.strip_length_m) {
    marks.fail("strip_width_m", "a strip must be longer than it is wide");
  }
  site.ring_inner_ratio = marks.number("ring_inner_ratio", 0.05, 0.95);
  const ConfigNode dock = root.child("docking");
  site.docking.ring_ahead_m = dock.number("ring_ahead_m", 0.1, 10.0);
  const auto d = dock.numbers("mark_xy_m", 2, -3.0, 3.0);
  site.docking.p_BD = {d[0], d[1]};
  const auto sz = dock.numbers("mark_size_m", 2, 0.01, 2.0);
  site.docking.mark_length_m = sz[0];
  site.docking.mark_width_m = sz[1];
  if (sz[1] >= sz[0]) dock.fail("mark_size_m", "the mark must be longer than it is wide");
  const auto top = dock.numbers("pick_top_xyz_m", 3, -5.0, 5.0);
  site.docking.p_B_pick_top = {top[0], top[1], top[2]};
  for (const ConfigNode& n : root.list("stations")) {
    Station s;
    s.name = n.string("name");
    s.ring_outer_radius_m = n.number("ring_outer_radius_m", 0.02, 2.0);
    site.stations.push_back(s);
  }
  if (site.stations.empty()) root.fail("stations", "needs at least one station");
  if (const auto e = site.validate(); !e.empty()) root.fail("stations", e);
  root.finish();
  return site;
}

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
