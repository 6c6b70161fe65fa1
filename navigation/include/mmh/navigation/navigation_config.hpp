#pragma once

#include <string>

#include "mmh/navigation/path_tracker.hpp"
#include "mmh/navigation/station_approach.hpp"

namespace mmh::navigation {

/// config/navigation.yaml: `path_following` (eqs. 5-7, mark memory) and `station_approach` (the
/// stop at the goal station's ring).
struct NavigationConfig {
  PathTrackerOptions tracking;
  StationApproachOptions approach;
};

/// Reads a navigation file; `front_edge_x_m` is the robot's (B to the footprint's front edge).
NavigationConfig loadNavigationFile(const std::string& path, double front_edge_x_m);

}  // namespace mmh::navigation
