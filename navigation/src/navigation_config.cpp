#include "mmh/navigation/navigation_config.hpp"

namespace mmh::navigation {

NavigationConfig loadNavigationFile(const std::string& path, double front_edge_x_m) {
  const ConfigNode root = ConfigNode::loadFile(path);
  NavigationConfig c;
  c.tracking = loadPathTrackerOptions(root.child("path_following"));
  c.approach = loadStationApproachOptions(root.child("station_approach"), front_edge_x_m);
  if (c.approach.creep_speed_mps > c.tracking.steering.v_max_mps) {
    root.child("station_approach")
        .fail("creep_speed_mps", "must not exceed path_following.v_max_mps");
  }
  root.finish();
  return c;
}

}  // namespace mmh::navigation
