#pragma once

#include <map>
#include <optional>
#include <string>

#include "mmh/common/config.hpp"
#include "mmh/manipulation/visual_servo.hpp"
#include "mmh/mission/robot_config.hpp"

namespace mmh::mission {

/// A task as the robot reads it: what to do (mission::Task), how long it may take, and the pick's
/// taught view when the task names one. Nothing in it is about the world the robot works in:
/// the same file drives the simulator and a real robot.
struct TaskFile {
  Task task;
  double max_time_s = 0.0;
  std::optional<manipulation::ServoReference> reference;  ///< `reference_file`, read
  /// A job's taught views (`taught_views: {pick: {STATION: FILE}, deck: FILE, place: {STATION:
  /// FILE}}`, files `mmh teach --view` writes), read; a view not given is taught in the run.
  std::map<std::string, manipulation::ServoReference> pick_views, place_views;
  std::optional<manipulation::ServoReference> deck_view;
  /// The camera check's view of the deck's check plate (`taught_views: {check: FILE}` with jobs,
  /// `check_view_file` without; `mmh teach --view check` writes it); taught in the run when not
  /// given.
  std::optional<manipulation::ServoReference> check_view;
  /// The docking's taught offset (`taught_views: {dock: FILE}` with jobs, `dock_offset_file`
  /// without; `mmh teach --view dock` writes it); taught in the run when not given.
  std::optional<Eigen::Vector2d> dock_offset_B;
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
