#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "mmh/common/camera_model.hpp"
#include "mmh/drivers/arm.hpp"
#include "mmh/drivers/base.hpp"
#include "mmh/manipulation/visual_servo.hpp"
#include "mmh/mapping/obstacle_map.hpp"
#include "mmh/mission/supervisor.hpp"
#include "mmh/navigation/navigation_config.hpp"
#include "mmh/navigation/station_approach.hpp"
#include "mmh/perception/landmarks.hpp"

namespace mmh::mission {

/// The system files a robot runs with; each module reads its own.
struct RobotFiles {
  std::string robot = "config/robot.yaml";                ///< base and arm (drivers)
  std::string camera = "config/camera.yaml";              ///< camera intrinsics and zoom (common)
  std::string perception = "config/perception.yaml";      ///< landmark thresholds (perception)
  std::string navigation = "config/navigation.yaml";      ///< tracking and approach (navigation)
  std::string site = "config/site.yaml";                  ///< stations and their ring codes
  std::string mission = "config/mission.yaml";            ///< the supervisor (mission)
  std::string mapping = "config/mapping.yaml";            ///< the obstacle map (mapping)
  std::string manipulation = "config/manipulation.yaml";  ///< the pick and its servo
};

/// `pick:` of config/manipulation.yaml: the pick after docking (§IV).
struct PickOptions {
  double target_offset_m = 0.10;  ///< the taught view: this far back from the grasp pose
  double grasp_depth_m = 0.02;    ///< the fingertips below the top face (nominal)
  double settle_s = 0.3;
  /// Teaching chooses the looks' dither in this range (manipulation::chooseDitherRoll): each look
  /// sees the face twice, the camera turned by -/+ it about its optical axis; 0, 0 looks once.
  double dither_roll_min_rad = 3.0 * 3.14159265358979323846 / 180.0;
  double dither_roll_max_rad = 9.0 * 3.14159265358979323846 / 180.0;
  int max_iterations = 60;
  double lift_m = 0.10;
  double top_zoom = 1.0;
  perception::HsiBand face_band{200.0, 250.0, 0.35, 0.08, 1.0};
};

/// `carry:` of config/manipulation.yaml: the workpiece rides on the base's deck between stations.
struct CarryOptions {
  Eigen::Vector3d p_B_deck_slot{-0.22, 0.0, 0.80};  ///< the workpiece's bottom centre on the deck
  double workpiece_height_m = 0.04;                 ///< nominal
  double drop_clearance_m = 0.003;
  double approach_m = 0.10;
  double deck_look_height_m = 0.25;  ///< the camera above the workpiece's top at the deck's look
  /// The face seen at the deck's look must be within this share of the taught view's size from
  /// its centre and size, else it is not on the deck (workpiece_lost).
  double deck_view_tolerance = 0.25;
  /// A flat plate fixed on the deck beside the slot, of the place fixtures' colour
  /// (place.fixture_color): before each pick and place the camera looks at it from the deck's
  /// look and must see it where it was taught, else the camera has moved on its mount.
  struct CheckPlate {
    Eigen::Vector2d xy_B_m{-0.22, 0.05};  ///< its centre on the deck, in B
    Eigen::Vector2d size_m{0.03, 0.03};
    std::array<int, 3> color_rgb{60, 160, 80};  ///< as it is painted (drawn by the simulator)
    double max_shift_px = 2.5;  ///< a corner seen farther from its taught place: camera_moved
  };
  std::optional<CheckPlate> check_plate;  ///< unset: no plate, no check
};

/// `place:` of config/manipulation.yaml: the place onto a station's fixture.
struct PlaceOptions {
  double top_drop_m = 0.12;  ///< the place's top location below the pick's
  double retreat_m = 0.10;
  /// Looked at before the place, the fixture's plate must be seen over this share of its outline
  /// (else something lies on it: place_blocked).
  double min_free_fill = 0.90;
  perception::HsiBand fixture_band{90.0, 150.0, 0.35, 0.08, 1.0};
};

/// Everything the onboard stack is configured with.
struct RobotConfig {
  drivers::BaseConfig base;
  drivers::ArmModel arm;
  drivers::GripperConfig gripper;
  drivers::BodyGeometry body;
  CameraConfig camera;
  perception::PerceptionConfig perception;
  navigation::NavigationConfig navigation;
  navigation::Site site;
  SupervisorOptions supervisor;
  mapping::ObstacleMapOptions map;
  PickOptions pick;
  CarryOptions carry;
  PlaceOptions place;
  manipulation::ServoOptions servo;
};

/// Reads every file; InputError names the file, line and key of the first problem. The landmark
/// options take their mark geometry from the site.
RobotConfig loadRobotConfig(const RobotFiles& files);

/// InputError naming the navigation file when the gaze would swing the camera of the 'navigate'
/// pose off the base (or the arm cannot swing it); loadRobotConfig calls it.
void checkGaze(const RobotConfig& config, const RobotFiles& files);

/// The footprint as navigation and the map's collision check see it.
navigation::RobotShape robotShapeOf(const drivers::BaseConfig& base);
mapping::Footprint footprintOf(const drivers::BaseConfig& base);
/// The robot's outline on the floor while it drives: the base's box grown to hold the arm in its
/// 'navigate' pose swung over the gaze's yaw range (links with their radius, the tool housing's
/// corners, the tool point). The map holds obstacles' feet, not their heights, so every part of
/// the body counts at any height. The workpiece carried on the deck lies inside the base's box.
mapping::Footprint footprintOf(const RobotConfig& config);

/// The marks' geometry perception checks candidates against: the site's strips and ring codes.
perception::MarkGeometry markGeometryOf(const navigation::Site& site);

/// One transfer: the workpiece from the pick station's top to the place station's fixture.
struct Job {
  std::string pick_station, place_station;
};

/// What the robot is asked to do: either jobs, or one station to go to (and dock at, pick from).
struct Task {
  std::string goal_station;           ///< a station of the site (unless jobs)
  std::string arm_pose = "navigate";  ///< named arm pose for driving
  bool dock = false;                  ///< dock at the goal station (else stop at its ring)
  bool pick = false;          ///< then pick the workpiece from it (needs dock or start_docked)
  bool start_docked = false;  ///< the base already stands docked at the goal station
  std::vector<Job> jobs;      ///< transfers, in order (instead of goal_station / dock / pick)
  /// On a site graph: the node the marks lead the robot to first from where it starts (its
  /// routes run from there); unused without a graph.
  std::string start_before;
};

/// The look-down poses of the docking stage: the camera `look_down_height_m` above where the
/// docking mark lies when docked, looking straight down with image x along x_B (solved by KDL
/// within the joint limits), and the same turned half a turn about the optical axis (the last
/// joint). nullopt when the arm cannot reach them.
struct LookDownPoses {
  Eigen::VectorXd q, q_reversed;
  Eigen::Isometry3d X_BC;  ///< the nominal camera pose of q
};
std::optional<LookDownPoses> lookDownPoses(const RobotConfig& config);

/// The pick's top location: the camera at the site's `docking.pick_top_xyz_m` looking straight
/// down, the end-effector's x along x_B (KDL within the joint limits); nullopt when out of reach.
std::optional<Eigen::VectorXd> pickTopPose(const RobotConfig& config);

/// The place's top location: the pick's, top_drop_m lower (the held workpiece must not hide the
/// fixture from the camera); nullopt when out of reach.
std::optional<Eigen::VectorXd> placeTopPose(const RobotConfig& config);

/// The deck's poses: the tool point over the deck slot (approach_m above the drop), at the drop
/// (the held workpiece's bottom drop_clearance_m above the deck), and the camera
/// deck_look_height_m above the deck's workpiece looking down; all with the end-effector's x
/// along x_B, nullopt when one is out of reach.
struct DeckPoses {
  Eigen::VectorXd q_above, q_drop, q_look;
};
std::optional<DeckPoses> deckPoses(const RobotConfig& config);

/// What is wrong with a task: the task's key and why (false when nothing is).
struct TaskProblem {
  std::string key;
  std::string message;
  explicit operator bool() const { return !message.empty(); }
};
/// Nothing when the task fits the configuration (and, on a site graph, every leg has a route).
TaskProblem validateTask(const Task& task, const RobotConfig& config);

}  // namespace mmh::mission
