#pragma once

#include <string>
#include <vector>

#include "mmh/mission/robot_config.hpp"

namespace mmh::mission {

/// The behaviours a mission is made of, each run by its own controller.
enum class StepKind {
  kNavigate,  ///< follow the marks to the station's stop point (avoidance on the way)
  kDock,      ///< positioning and docking at the station (navigation::DockingController)
  kPick,      ///< the workpiece from the station's top (and, in a job, onto the deck)
  kPlace,     ///< (in a job, the workpiece from the deck, then) onto the station's fixture
  kLeave,     ///< the arm back to the driving pose: the robot goes on along the marks
};
const char* toString(StepKind k);

struct Step {
  StepKind kind = StepKind::kNavigate;
  std::string station;
  /// navigate on a site graph: the branch to take at each junction on the way, in order.
  std::vector<navigation::RouteTurn> turns;
  /// navigate on a site graph: the route ends by merging into another line
  /// (PathTracker::setMerging).
  bool merges = false;
};

/// The plan of a task. Jobs: for each, navigate to the pick station, dock, pick (onto the deck),
/// leave, navigate to the place station, dock, place, and leave before the next job (unless the
/// next job picks where this one placed: then its pick follows the place at once). Otherwise
/// navigate to the goal station (unless the base starts docked), dock if asked, pick if asked.
/// On a site graph each navigate step carries its route's turns (the shortest route from the
/// task's start_before, then from the station left); the task must pass validateTask.
std::vector<Step> planOf(const Task& task, const navigation::Site& site = {});

/// Nothing when an explicit plan (a fleet manager's order, mmh::fleet) fits the configuration:
/// it has steps, each names a station of the site (a navigate's turns junctions of its graph),
/// a leave is never last and follows a dock, pick or place (or starts the plan: the base stands
/// docked), and the arm reaches the poses its dock, pick and place steps need.
TaskProblem validatePlan(const std::vector<Step>& plan, const RobotConfig& config);

/// "navigate(station_a), dock(station_a), ..." (a navigate's turns as "via junction_1 right").
std::string describe(const std::vector<Step>& plan);

}  // namespace mmh::mission
