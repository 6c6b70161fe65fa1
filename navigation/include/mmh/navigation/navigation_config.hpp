#pragma once

#include <string>

#include "mmh/navigation/avoidance.hpp"
#include "mmh/navigation/docking.hpp"
#include "mmh/navigation/path_tracker.hpp"
#include "mmh/navigation/protective_field.hpp"
#include "mmh/navigation/station_approach.hpp"

namespace mmh::navigation {

/// Where the eye-in-hand camera looks while the robot drives: the arm's first joint (a vertical
/// axis) turns the camera towards the path ahead, and back when the path is straight.
struct GazeOptions {
  bool enabled = true;
  double max_yaw_rad = deg2rad(40.0);       ///< from the driving pose, within the joint's limits
  double max_rate_radps = deg2rad(20.0);    ///< the camera turns no faster than this
  double trust_rate_radps = deg2rad(30.0);  ///< frames taken while it turns faster: blurred
  double ahead_of_last_mark_m = 0.6;        ///< the next mark is expected this far on

  std::string validate() const;
};

GazeOptions loadGazeOptions(const ConfigNode& node);

/// config/navigation.yaml: `path_following` (eqs. 5-7, mark memory), `station_approach` (the
/// stop at the goal station's ring) and `gaze` (the camera looking along the path).
struct NavigationConfig {
  PathTrackerOptions tracking;
  StationApproachOptions approach;
  GazeOptions gaze;
  AvoidanceOptions avoidance;
  DockingOptions docking;
  ProtectiveFieldOptions protective_field;  ///< `protective_field` (optional: these defaults)
};

/// What navigation needs of the robot's footprint (B to its front edge, its circumscribed radius
/// about B, half its width).
struct RobotShape {
  double front_edge_x_m = 0.40, half_width_m = 0.30;
};

/// Reads a navigation file; `front_edge_x_m` is the robot's (B to the footprint's front edge).
NavigationConfig loadNavigationFile(const std::string& path, const RobotShape& robot);

}  // namespace mmh::navigation
