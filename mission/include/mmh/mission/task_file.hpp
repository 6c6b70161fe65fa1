#pragma once

#include <map>
#include <optional>
#include <string>

#include "mmh/common/config.hpp"
#include "mmh/manipulation/visual_servo.hpp"
#include "mmh/mission/robot_config.hpp"

namespace mmh::mission {

class RobotLoop;

/// What a robot was taught before it works (files `mmh teach` writes): each station's pick and
/// place views, the deck's view, the camera check's view of the deck's check plate, the docking's
/// offset. A view not given is taught in a simulated run (sim::commission).
struct TaughtViews {
  std::map<std::string, manipulation::ServoReference> pick_views, place_views;  ///< by station
  std::optional<manipulation::ServoReference> deck_view;
  std::optional<manipulation::ServoReference> check_view;
  std::optional<Eigen::Vector2d> dock_offset_B;
  /// Hands them to a loop (RobotLoop::setTaughtView, setTaughtDockOffset).
  void apply(RobotLoop& loop) const;
};

/// A task as the robot reads it: what to do (mission::Task), how long it may take, and the views
/// it names. Nothing in it is about the world the robot works in: the same file drives the
/// simulator and a real robot. A job's views come from `taught_views: {pick: {STATION: FILE},
/// deck: FILE, place: {STATION: FILE}, check: FILE, dock: FILE}`; without jobs the camera check's
/// from `check_view_file`, the docking's offset from `dock_offset_file`.
struct TaskFile : TaughtViews {
  Task task;
  double max_time_s = 0.0;
  std::optional<manipulation::ServoReference> reference;  ///< `reference_file`, read
};

/// Reads a `task:` node: `jobs: [{pick: {station}, place: {station}}, ...]` (a later job picks
/// where the one before placed; the goal station is the last place) or `goal_station`, `dock`,
/// `pick`, `start_docked`, `reference_file`, `dock_offset_file`, `check_view_file`; `arm_pose`,
/// `start_before`, `max_time_s`; with jobs, `taught_views` (each pick or place view for a station a
/// job picks or places at). Checked against the robot's configuration and site graph (validateTask:
/// stations, poses, a route for every leg). Throws InputError naming the file, line and key
/// (`task.jobs[1].pick`).
TaskFile readTask(const ConfigNode& task, const RobotConfig& robot);

/// A task file: a YAML file whose root holds `task:` (and nothing else).
TaskFile loadTaskFile(const std::string& path, const RobotConfig& robot);

/// Reads and writes a taught view (YAML: version, corners px, depth_m, intrinsics, the dither's
/// roll). InputError naming file and key for anything wrong.
manipulation::ServoReference loadReference(const std::string& path);
std::string referenceYaml(const manipulation::ServoReference& r);
/// Reads and writes the docking's taught offset (YAML: version, offset_B_m: [x, y]).
Eigen::Vector2d loadDockOffset(const std::string& path);
std::string dockOffsetYaml(const Eigen::Vector2d& p_B);

}  // namespace mmh::mission
