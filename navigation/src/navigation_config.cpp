#include "mmh/navigation/navigation_config.hpp"

namespace mmh::navigation {

std::string GazeOptions::validate() const {
  if (trust_rate_radps < max_rate_radps) {
    return "trust_rate_deg_s must be at least max_rate_deg_s (else every frame of a turn is "
           "dropped)";
  }
  return {};
}

GazeOptions loadGazeOptions(const ConfigNode& node) {
  GazeOptions o;
  o.enabled = node.boolean("enabled");
  o.max_yaw_rad = deg2rad(node.number("max_yaw_deg", 0.0, 170.0));
  o.max_rate_radps = deg2rad(node.number("max_rate_deg_s", 0.1, 360.0));
  o.trust_rate_radps = deg2rad(node.number("trust_rate_deg_s", 0.1, 720.0));
  o.ahead_of_last_mark_m = node.number("ahead_of_last_mark_m", 0.0, 5.0);
  if (const auto e = o.validate(); !e.empty()) node.fail("trust_rate_deg_s", e);
  return o;
}

NavigationConfig loadNavigationFile(const std::string& path, const RobotShape& robot) {
  const double front_edge_x_m = robot.front_edge_x_m;
  const ConfigNode root = ConfigNode::loadFile(path);
  NavigationConfig c;
  c.tracking = loadPathTrackerOptions(root.child("path_following"));
  c.approach = loadStationApproachOptions(root.child("station_approach"), front_edge_x_m);
  c.gaze = loadGazeOptions(root.child("gaze"));
  c.avoidance =
      loadAvoidanceOptions(root.child("avoidance"), robot.half_width_m, robot.front_edge_x_m);
  c.docking = loadDockingOptions(root.child("docking"));
  if (root.has("protective_field")) {
    c.protective_field = loadProtectiveFieldOptions(root.child("protective_field"));
  }
  if (c.approach.creep_speed_mps > c.tracking.steering.v_max_mps) {
    root.child("station_approach")
        .fail("creep_speed_mps", "must not exceed path_following.v_max_mps");
  }
  root.finish();
  return c;
}

}  // namespace mmh::navigation
