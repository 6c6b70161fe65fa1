#pragma once

#include <functional>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "mmh/mission/robot_loop.hpp"
#include "mmh/mission/task_file.hpp"
#include "mmh/scenario/scenario.hpp"
#include "mmh/sim/observer.hpp"

namespace mmh::sim {

/// One control cycle of a run, for the CSV log and the plots.
struct RunSample {
  double t_s = 0.0;
  Pose2 X_WB_true, X_WB_est;  ///< the estimate is odometry, placed in W by the start pose
  mission::CycleReport cycle;
  double d_true_m = 0.0;  ///< lateral error from the true path (observer)
  std::size_t step = 0;   ///< the plan's step running after the cycle
};

/// One leg of a plan (a navigate step and the dock after it), in ground truth.
struct LegResult {
  std::string from, to;  ///< the station left ("start" for the first leg), the one driven to
  double t_start_s = 0.0, t_arrived_s = 0.0;  ///< the navigate step's first and last cycle
  double rms_lateral_error_m = 0.0, max_lateral_error_m = 0.0;  ///< over the navigate step
  bool docked = false;                                          ///< a dock step followed and ended
  /// The true pose of B at the dock step's end, in the station's designated docking pose.
  double dock_longitudinal_error_m = 0.0, dock_lateral_error_m = 0.0, dock_yaw_error_deg = 0.0;
};

/// A ring the robot remembered, placed in W, with the station its size identified.
struct RingSeen {
  Eigen::Vector2d p_WK{0, 0};
  double outer_radius_m = 0.0;
  std::string station;
};

/// Positioning and docking (tasks with `dock: true`): the outcome against the station's designated
/// pose (ground truth), and what the robot measured on the way.
struct DockResult {
  bool attempted = false;  ///< the robot reached the stop and started positioning
  bool success = false;
  int retries = 0;
  /// The final true pose of B in the designated docking pose's frame: along the station (x),
  /// across it (y), and the angle.
  double longitudinal_error_m = 0.0, lateral_error_m = 0.0, yaw_error_deg = 0.0;
  std::string failure;
  std::vector<navigation::DockEvent> events;
  bool measured = false;  ///< the docking mark was measured at least once
  Pose2 measured_X_BD;    ///< the robot's last estimate of the docking pose in B
  Eigen::Vector2d tilt_shift_B_m{0, 0};
  double twist_deg = 0.0;
  std::optional<Eigen::Vector2d> taught_offset_B_m;  ///< the commissioning's (teachDockOffset)
  std::string teaching_failure;                      ///< why there is none
  cv::Mat look_down_image;  ///< the last frame the docking mark was measured in
  perception::DockingMarkMeasurement mark;
};

/// The pick (tasks with `pick: true`): the outcome in ground truth and the servo's record.
struct GraspResult {
  bool attempted = false;
  bool success = false;  ///< the fingers closed around the workpiece and it was lifted
  std::string method;
  int iterations = 0, approach_iterations = 0, surround_iterations = 0;
  bool converged = false;
  /// The gripper's tool point at the close against the designated grasp pose (ground truth).
  double position_error_m = 0.0;
  Eigen::Vector3d p_error_m = Eigen::Vector3d::Zero();
  double tilt_error_deg = 0.0, yaw_error_deg = 0.0, angle_error_deg = 0.0;
  double lifted_m = 0.0;
  /// The teaching this run taught itself (no reference file): where the person left the true
  /// fingers against the true target location. The errors above are against the true grasp pose
  /// and include it.
  bool taught_in_run = false;
  /// Taught once before the run, for every run of a campaign (RunOptions::commissioning), not in
  /// this run; the teaching errors are that teaching's.
  bool taught_once = false;
  double teaching_position_error_m = 0.0, teaching_angle_error_deg = 0.0;
  std::string failure;
  /// The camera check before the pick: the deck's check plate's largest corner shift, px.
  std::optional<double> camera_check_px;
  std::vector<manipulation::ServoStep> steps;
  std::vector<cv::Mat> views;
  cv::Mat catch_view;
};

/// The place of a job (the last one run): where the workpiece came to rest against the place
/// fixture's designated pose, in ground truth.
struct PlaceResult {
  bool attempted = false;
  bool success = false;          ///< the plan completed with the workpiece at rest on the fixture
  std::string station, support;  ///< where it was placed, what it came to rest on
  /// In the fixture's frame: along, across (m); yaw about the vertical (deg, modulo a half turn).
  Eigen::Vector2d p_error_m = Eigen::Vector2d::Zero();
  double position_error_m = 0.0, yaw_error_deg = 0.0;
  double drop_m = 0.0;  ///< how far it fell when let go
  int looks = 0;        ///< the deck's and the fixture's servo looks
  /// What the workpiece came to rest on each time the fingers let go, in order (ground truth).
  std::vector<std::string> rested_on;
  std::string failure;
  double teaching_position_error_m = 0.0, teaching_angle_error_deg = 0.0;
  std::optional<double> camera_check_px;  ///< the camera check before the (last) place
  std::vector<cv::Mat> views;
};

/// One job of a transfer task, in ground truth: where the workpiece came to rest on the job's
/// place fixture (the first release onto it after the job before).
struct JobResult {
  std::string pick_station, place_station;
  bool placed = false;  ///< released onto the place station's fixture
  double position_error_m = 0.0, yaw_error_deg = 0.0;  ///< against the fixture's designated pose
};

struct RunResult {
  /// Graded by the observer in ground truth: the robot's outcome is the task's, no collision, and
  /// the scenario's tolerances held (Tolerances). `out_of_tolerance` says which did not.
  bool success = false;
  /// The robot's own verdict: the outcome it reported is the one the task asks for.
  bool robot_success = false;
  std::string out_of_tolerance;  ///< empty, or e.g. "dock lateral 11.2 mm > 10.0 mm"
  std::string outcome;           ///< "arrived", "lost", "timeout", "collision", "camera_fault"
  int collisions = 0;            ///< contacts the robot's motion caused (Contact::by_robot)
  int walked_into = 0;           ///< contacts a walker made that the robot's motion did not cause
  /// Of walked_into, those where the robot was closing in too, slower than the walker.
  int walked_into_moving = 0;
  int protective_stops = 0;  ///< times the protective field stopped the robot
  std::string faults;        ///< what a fault profile injected (Scenario::faults_injected)
  std::vector<mission::RobotLoop::BackUp> back_ups;  ///< the avoidance's back-ups, and why
  std::vector<std::string> collided_with;
  std::vector<Contact> contacts;  ///< each contact begun, with the robot's part that made it
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  int frames = 0;
  int frames_failed = 0;
  int marks_seen = 0;     ///< distinct marks remembered (strips and rings)
  int strips_unseen = 0;  ///< strips of the world no remembered strip lies within 0.15 m of
  Scores scores;
  Pose2 final_pose;
  Pose2 X_WO;  ///< where the odometry frame (the map's frame) lies in W
  long map_occupied_cells = 0, map_free_cells = 0;  ///< the obstacle map's slice at the end
  std::vector<mission::ModeSwitch> mode_switches;
  std::vector<RingSeen> rings;
  std::vector<Eigen::Vector2d> strips_W;  ///< remembered strip centres, placed in W by X_WO
  std::vector<RunSample> samples;
  std::vector<mission::PlannedDetour> detours;  ///< every detour the loop planned (frame O)
  DockResult dock;
  GraspResult grasp;
  PlaceResult place;
  std::vector<mission::Step> plan;
  std::vector<JobResult> jobs;                            ///< per job of a transfer task
  std::vector<LegResult> legs;                            ///< per navigate step of the plan
  std::vector<mission::RobotLoop::BranchTaken> branches;  ///< the junctions passed, in order
};

struct Commissioning;

struct RunOptions {
  /// Called after every control cycle (progress display).
  std::function<void(const RunSample&, const RunResult&)> on_cycle;
  /// Every N-th frame is handed to on_frame (0: never).
  int frame_every = 0;
  std::function<void(int, const cv::Mat&)> on_frame;
  /// Every N-th control cycle the loop is handed to on_map (0: never), e.g. to dump its map.
  int map_every = 0;
  std::function<void(int, const mission::RobotLoop&)> on_map;
  /// Called after every control cycle with the loop and what its drivers read at the cycle's end
  /// (the robot's odometry and joints: what a ROS 2 bridge publishes, `mmh run --dds`).
  std::function<void(const mission::RobotLoop&, const mission::CycleReport&,
                     const drivers::Odometry&, const drivers::JointState&)>
      on_loop;
  /// Called once when the run ends, with the loop as it finished (the final map).
  std::function<void(const mission::RobotLoop&)> on_finish;
  /// What the robot was taught before this run (a campaign's one teaching); nullptr: the run
  /// commissions itself (commission()).
  const Commissioning* commissioning = nullptr;
};

/// Runs the scenario in the simulator: builds the simulator, hands its drivers to the robot loop,
/// steps time one frame per cycle, and scores the run with the ground-truth observer.
RunResult runScenario(const Scenario& scenario, const RunOptions& options = {});

/// What commissioning gives the robot for a scenario's task: the taught views (from the task's
/// files, else taught in the simulator, each station once) and the docking's taught offset;
/// handed to every loop that runs the task.
struct Commissioning : mission::TaughtViews {
  std::string dock_teaching_failure;            ///< why there is no taught offset
  bool pick_taught_in_run = false;              ///< the first pick's view taught here (no file)
  TeachingTruth pick_teaching, place_teaching;  ///< the first pick's, the last place's
};
/// `every_station`: besides the task's stations, every station with a place fixture (its place
/// view and the pick from it): what a robot that takes a fleet manager's orders needs.
Commissioning commission(const Scenario& scenario, bool every_station = false);

}  // namespace mmh::sim
