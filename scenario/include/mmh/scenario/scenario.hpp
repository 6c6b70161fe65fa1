#pragma once

#include <map>
#include <optional>
#include <string>

#include "mmh/common/geometry.hpp"
#include "mmh/mission/robot_config.hpp"
#include "mmh/sim/simulator.hpp"
#include "mmh/sim/world.hpp"

namespace mmh::sim {

/// An optional [lo, hi] range a campaign draws a value from.
struct Range {
  bool set = false;
  double lo = 0.0, hi = 0.0;
};

/// `key: [lo, hi]` of a node (lo <= hi, each within [lo_limit, hi_limit]); unset when absent.
Range loadRange(const ConfigNode& node, const std::string& key, double lo_limit, double hi_limit);

/// `variations:` of a scenario: what `mmh campaign` (and `mmh run --varied`) draws per seed.
/// Jitters are half-ranges of a uniform draw; ranges replace the nominal value.
struct Variations {
  double start_xy_m = 0.0;     ///< each axis of the start position
  double start_yaw_deg = 0.0;  ///< start heading
  double obstacle_xy_m = 0.0;  ///< each axis of every obstacle (not the stations)
  Range illumination;
  Range wheel_slip_sigma;
  Range camera_noise_sigma;
  double hand_eye_xyz_m = 0.0;    ///< each axis of the true camera mount's error (replaces faults)
  double hand_eye_rpy_deg = 0.0;  ///< each angle of it
  Range frame_drop_rate;          ///< probability that the camera loses a frame
  /// A mount error of this size (m, deg) in a direction drawn per seed (replaces the others).
  double hand_eye_offset_m = 0.0, hand_eye_angle_deg = 0.0;
  // The plant apart from the model (plant.hpp), each drawn per seed in place of the scenario's
  // `plant:` value: +- this, uniform.
  double plant_joint_zero_deg = 0.0;      ///< each joint's zero offset
  double plant_link_length_m = 0.0;       ///< each joint origin's length error
  double plant_wheel_radius = 0.0;        ///< each wheel's relative radius error
  double plant_wheel_separation = 0.0;    ///< the relative separation error
  double plant_focal = 0.0;               ///< the relative focal length error
  double plant_principal_point_px = 0.0;  ///< each axis of the principal point's error
  Range mark_wear;                        ///< the world's marks' wear (World::mark_wear)
  // The plant's dynamic effects, drawn per seed in [low, high] (after the marks' wear, so the
  // draws above are those of a scenario without them).
  Range plant_tracking_lag_s;     ///< the arm's joints' tracking lag
  Range plant_ring_deg;           ///< the arm's settling ring's amplitude at top speed
  Range plant_tilt_deg_per_m;     ///< the base's tilt per metre of the arm's reach
  Range plant_caster_swivel_deg;  ///< the casters' swivel after a reversal (signed)
  Range plant_response_gamma;     ///< the camera's response curve
};

/// What a run must meet in the simulator's ground truth to count as a success: the task's
/// tolerances (`tolerances:` in a scenario, these defaults otherwise). The robot's own verdict is
/// reported beside the grade.
struct Tolerances {
  double stop_m = 0.05;  ///< the stop before the goal's ring: |along| and |across| the path
  double dock_longitudinal_m = 0.005, dock_lateral_m = 0.010, dock_yaw_deg = 0.5;
  double grasp_position_m = 0.002, grasp_angle_deg = 1.0;  ///< the tool point at the close
  double place_position_m = 0.002, place_angle_deg = 1.0;  ///< the placed workpiece at rest
};

/// The teaching: a person guides the fingers onto the target location, within their placing
/// error (a translation of this length and a turn of this angle, in directions drawn from the
/// scenario's seed). `teaching:` in a scenario.
struct Teaching {
  double placing_error_m = 0.0005;
  double placing_error_deg = 0.2;
  /// The docking's commissioning stands the base on a station's docking pose within this.
  double dock_placing_error_m = 0.0005;
  double dock_placing_error_deg = 0.02;
};

/// The docking's commissioning (teachDockOffset): the taught offset of the look-down
/// measurement, or why there is none, and where the base truly stood against the docking pose.
struct DockTeaching {
  std::optional<Eigen::Vector2d> offset_B;
  std::string failure;
  Pose2 placing;  ///< the true base in the docking pose's frame while it was taught
};

/// Where the teaching left the true fingers against the true target location (ground truth).
struct TeachingTruth {
  double position_error_m = 0.0;
  double angle_error_deg = 0.0;
};

/// A scenario: the robot's system files, the world, the task and the faults to inject.
struct Scenario {
  std::string file;
  std::string name;
  std::string description;
  mission::RobotFiles files;
  std::string files_plant;     ///< the plant file (the simulator's alone; never the robot's)
  mission::RobotConfig robot;  ///< what the onboard software is configured with
  mission::Task task;
  World world;
  SimOptions sim;  ///< seed and faults (slip, camera noise, hand-eye error)
  Pose2 X_WB0;
  std::string start_arm_pose = "navigate";
  double max_time_s = 120.0;
  Variations variations;
  Tolerances tolerances;
  Teaching teaching;
  std::string navigation_override;  ///< set by withNavigationFile: the file in place of the own
  /// The pick's taught view from `task.reference_file` (`mmh teach`); without it the run teaches
  /// it in the simulator first (teachReference).
  std::optional<manipulation::ServoReference> reference;
  /// A job's views from `task.taught_views` (`mmh teach --view`); the rest are taught in the run.
  std::map<std::string, manipulation::ServoReference> pick_views, place_views;
  std::optional<manipulation::ServoReference> deck_view;
  std::optional<manipulation::ServoReference> check_view;  ///< `taught_views.check`, read
  /// The docking's taught offset from the task's file; without it the run teaches it.
  std::optional<Eigen::Vector2d> dock_offset_B;
  /// What a fault profile added to it (withFaults), one clause each; empty without.
  std::string faults_injected;
};

/// The paper's teaching box, in the simulator: the arm put at the true target location (the
/// workpiece's designated grasp pose moved back along the fingers by pick.target_offset_m), with
/// the base at the scenario's start (start_docked) or the goal station's designated dock pose,
/// and the scenario's true hand-eye error; one frame at pick.top_zoom; the face's quadrangle in
/// it. The depth is the nominal one (the gripper and camera mounts of the robot file). Throws
/// InputError naming the scenario when the world has no workpiece, the target location is out of
/// reach, or the face is not seen there.
manipulation::ServoReference teachReference(const Scenario& scenario,
                                            TeachingTruth* truth = nullptr);
/// The deck's view for a job: the workpiece laid in the deck's slot (carry.deck_slot_xyz_m), the
/// true fingers target_offset back from its grasp.
manipulation::ServoReference teachDeckView(const Scenario& scenario,
                                           TeachingTruth* truth = nullptr);
/// The camera check's view (carry.check_plate): the deck's check plate seen from the deck's look
/// with the deck empty, its corners averaged over 10 frames (the robot does this itself at
/// commissioning; no person guides the arm). None when the robot has no check plate. Throws
/// InputError when the plate is not wholly in view there.
std::optional<manipulation::ServoReference> teachCheckView(const Scenario& scenario);
/// A place station's view: the workpiece held at its grasp target_offset above its designated
/// pose on the station's fixture, the base at the station's dock pose; the fixture's plate seen
/// around it.
manipulation::ServoReference teachPlaceView(const Scenario& scenario, const std::string& station,
                                            TeachingTruth* truth = nullptr);

/// The docking's taught offset (mission::teachDockOffset): the base stood on the station's dock
/// pose within the teaching's dock placing error, the docking mark seen from the look-down pose
/// and reversed (docking.frames each, the plant's arm and camera). A failure is reported in
/// `failure`, not thrown: the run then docks on the reversal alone.
DockTeaching teachDockOffset(const Scenario& scenario, const std::string& station);

/// A later job's pick view at a station where an earlier job placed the workpiece: the workpiece
/// at its designated pose on the station's fixture, the base at the station's dock pose.
manipulation::ServoReference teachFixturePickView(const Scenario& scenario,
                                                  const std::string& station,
                                                  TeachingTruth* truth = nullptr);

/// Reads a scenario and the system files it names (paths relative to the scenario file, defaults
/// ../robot.yaml, ../camera.yaml, ../perception.yaml, ../navigation.yaml, ../site.yaml,
/// ../mission.yaml). Checks that the goal station exists and that its ring in the world carries
/// the station's code. Throws InputError naming file, line and key for anything wrong.
Scenario loadScenario(const std::string& path);

/// The scenario with another navigation file (path model, gaze, speeds) in place of its own, e.g.
/// to compare the paper's ray following with the curve; InputError as loadScenario.
Scenario withNavigationFile(const Scenario& scenario, const std::string& path);

}  // namespace mmh::sim
