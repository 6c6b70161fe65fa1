#pragma once

#include <Eigen/Core>
#include <array>
#include <deque>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "mmh/drivers/arm.hpp"
#include "mmh/drivers/base.hpp"
#include "mmh/drivers/camera.hpp"
#include "mmh/manipulation/stages.hpp"
#include "mmh/mapping/obstacle_map.hpp"
#include "mmh/mission/gaze.hpp"
#include "mmh/mission/joint_history.hpp"
#include "mmh/mission/plan.hpp"
#include "mmh/mission/robot_config.hpp"
#include "mmh/mission/supervisor.hpp"
#include "mmh/navigation/avoidance_controller.hpp"
#include "mmh/navigation/docking.hpp"
#include "mmh/navigation/path_tracker.hpp"
#include "mmh/navigation/protective_field.hpp"
#include "mmh/navigation/station_approach.hpp"
#include "mmh/perception/docking_mark.hpp"
#include "mmh/perception/ground_projection.hpp"
#include "mmh/perception/landmarks.hpp"
#include "mmh/perception/obstacles.hpp"
#include "mmh/perception/quadrangle.hpp"

namespace mmh::mission {

/// What one control cycle saw and did.
struct CycleReport {
  double t_s = 0.0;            ///< the base's clock (odometry stamp)
  bool frame_ok = false;       ///< a frame was grabbed
  bool frame_trusted = false;  ///< and perceived (the arm was still during its exposure)
  Mode mode = Mode::kPrepare;
  Pose2 X_OB;                             ///< odometry pose the decision used
  double v_mps = 0.0, omega_radps = 0.0;  ///< the command sent to the base
  bool has_reference = false;
  double d_m = 0.0, theta_err_rad = 0.0;  ///< eq. (5) against the active ray, as estimated
  double stop_remaining_m = 0.0;          ///< to the stop point, once the goal ring is known
  int marks_in_view = 0;
  int feet_in_view = 0;       ///< image columns that showed an obstacle's foot
  double gaze_yaw_rad = 0.0;  ///< the camera's commanded turn from the driving pose (gaze)
  bool on_detour = false;     ///< steering by an obstacle detour
  double free_ahead_m = 0.0;  ///< free distance along the driven curve (path or detour)
  /// The VFH's choice this cycle (base frame): the open direction of the Schmitt-triggered POH
  /// cheapest towards the path 1.6 m ahead; NaN without an obstacle in the window or an opening.
  double vfh_direction_B_rad = std::numeric_limits<double>::quiet_NaN();
  /// The same choice on the POH binarised with the single threshold tau (no hysteresis): what
  /// eq. (8) is there to prevent, kept for comparison.
  double vfh_direction_single_B_rad = std::numeric_limits<double>::quiet_NaN();
  /// Positioning and docking: the stage ("" before), and whether this frame showed the docking
  /// mark in the look-down view.
  const char* dock_stage = "";
  bool dock_mark_seen = false;
};

/// The six servo features of four corners (px), in the servo's order (perception's quadrangle),
/// the principal axis taken within a quarter turn of `axis_hint_rad`.
manipulation::Vector6 servoFeatures(const std::array<Eigen::Vector2d, 4>& corners_px,
                                    double axis_hint_rad = 0.0);

/// The pick as the loop ran it: every look-and-move step, the view it was taken from (a quarter
/// size), and how it ended.
struct PickLog {
  std::vector<manipulation::ServoStep> steps;
  std::vector<cv::Mat> views;  ///< one per step, 160 x 120
  cv::Mat catch_view;          ///< the last frame before the fingers closed, 160 x 120
  bool converged = false;
  std::string failure;
  /// The camera check's look before it (carry.check_plate): the check plate's largest corner
  /// shift from its taught view, px; unset when no check was looked at.
  std::optional<double> camera_check_px;
};

using navigation::PlannedDetour;

/// The onboard control loop: it sees only the driver interfaces, so the same code runs on the
/// simulator's drivers and on a real camera, base and arm. Each cycle(): grab a frame (a failed
/// grab is handled: the robot drives on odometry and remembered marks for max_blind_s, then stops
/// until frames return, and fails after camera_timeout_s), read the joints at the frame's
/// exposure time, perceive, let the supervisor decide the mode, command the base, and turn the
/// camera towards the path ahead (gaze). Frames taken while the arm turns the camera faster than
/// gaze.trust_rate are not perceived (blurred).
class RobotLoop {
 public:
  /// The drivers must outlive the loop. `task` must pass validateTask (std::invalid_argument).
  RobotLoop(const RobotConfig& config, const Task& task, drivers::Camera& camera,
            drivers::MobileBase& base, drivers::Manipulator& arm);
  /// A loop on an explicit plan (a fleet manager's order, mmh::fleet), driving with the arm in
  /// the named pose `arm_pose`; a pick sets the workpiece on the deck (the load is carried). The
  /// plan must pass validatePlan (std::invalid_argument).
  RobotLoop(const RobotConfig& config, std::vector<Step> plan, drivers::Camera& camera,
            drivers::MobileBase& base, drivers::Manipulator& arm,
            const std::string& arm_pose = "navigate");
  /// More steps after the plan's last (an order update): refused (the problem returned, the
  /// plan untouched) once the loop finished or when the plan with them fails validatePlan.
  TaskProblem appendSteps(const std::vector<Step>& steps);

  const CycleReport& cycle();
  Mode mode() const { return supervisor_.mode(); }
  bool finished() const { return isTerminal(supervisor_.mode()); }
  const std::vector<ModeSwitch>& modeSwitches() const { return supervisor_.log(); }
  const navigation::PathTracker& tracker() const { return tracker_; }
  const navigation::StationApproach& approach() const { return approach_; }
  /// The last frame grabbed (valid after a cycle with frame_ok) and its landmarks.
  const drivers::Frame& lastFrame() const { return frame_; }
  const std::vector<perception::Landmark>& lastLandmarks() const { return landmarks_; }
  /// Obstacle feet and free floor seen so far, in the odometry frame O.
  const mapping::ObstacleMap& map() const { return map_; }
  const perception::ObstacleDetector& obstacles() const { return obstacles_; }
  const std::vector<PlannedDetour>& detours() const { return avoidance_.detours(); }
  /// The positioning and docking controller, once the robot stopped at a station to dock.
  const navigation::DockingController* docking() const { return docking_ ? &*docking_ : nullptr; }
  /// The last look-down frame the docking mark was measured in, and that measurement.
  const cv::Mat& lastDockFrame() const { return dock_frame_; }
  /// The gripper for the pick (a task with `pick` needs one before the pick starts).
  void setGripper(drivers::Gripper* gripper) { gripper_ = gripper; }
  /// The taught views the servo drives the camera onto (`mmh teach`, or the simulator's
  /// teaching): the pick's from a station's top, the deck's, the place fixture's, and the camera
  /// check's (the deck's check plate, station ""; without it no check is made). A view taught
  /// for the station "" serves every station without one of its own.
  enum class TaughtView { kPick, kDeck, kPlace, kCheck };
  void setTaughtView(TaughtView view, const std::string& station,
                     const manipulation::ServoReference& reference) {
    taught_[static_cast<int>(view)][station] = reference;
  }
  /// The docking's taught offset (`teachDockOffset`): removed from every look-down measurement.
  void setTaughtDockOffset(const Eigen::Vector2d& p_B) { dock_offset_B_ = p_B; }
  /// The pick's view for every station.
  void setServoReference(const manipulation::ServoReference& reference) {
    setTaughtView(TaughtView::kPick, "", reference);
  }
  const PickLog& pickLog() const { return pick_log_; }
  const PickLog& placeLog() const { return place_log_; }
  /// The first pick's servo (nullptr before the pick).
  const manipulation::VisualServo* servo() const {
    return manip_tasks_.empty() ? nullptr : manip_tasks_.front().servo();
  }
  const std::vector<Step>& plan() const { return plan_; }
  /// A junction passed on the route: its ring identified, the branch taken.
  struct BranchTaken {
    double t_s = 0.0;
    std::size_t step = 0;
    navigation::RouteTurn turn;
    Eigen::Vector2d p_OJ{0, 0};  ///< the junction's ring, in O
  };
  const std::vector<BranchTaken>& branchesTaken() const { return branches_; }
  /// The avoidance backed up from an obstacle on floor the camera could not see, and why.
  struct BackUp {
    double t_s = 0.0;
    std::string cause;
  };
  const std::vector<BackUp>& backUps() const { return backups_; }
  /// The step running now (the last one once the plan is done).
  const Step& step() const;
  std::size_t stepIndex() const { return step_; }
  const perception::DockingMarkMeasurement& lastDockMark() const { return dock_mark_; }
  int framesGrabbed() const { return frames_ok_; }
  int framesFailed() const { return frames_failed_; }

 private:
  bool grabFrame(double now_s);
  /// This frame's percepts; X_OB: the base at its exposure; base_moving: driving at it.
  void perceive(const Pose2& X_OB, bool base_moving);
  /// The driving view's obstacles: the map's free rays and feet, the protective field's feet.
  /// The fingers' mask for this frame (their nominal boxes at the gripper's opening) handed to
  /// the landmark and obstacle detectors.
  void updateSelfMask();
  /// Learns the fingers from this driving frame when the base has moved on enough since the
  /// last one it learnt from; whether it did.
  bool learnSelfMask(const Pose2& X_OB);
  /// The map's occupied cells within radius_m of the base that have stood static_after_s, and
  /// those within joined_m of one of them, in B.
  std::vector<Eigen::Vector2d> standingCellsB(const Pose2& X_OB, double radius_m,
                                              double static_after_s, double joined_m) const;
  void perceiveObstacles(const Pose2& X_OB, const perception::GroundProjector& projector,
                         bool base_moving);
  void decide(const drivers::Odometry& odom, bool camera_ok);
  const perception::GroundProjector& projectorFor(const Eigen::VectorXd& q);
  /// How fast the arm turned the camera (rad/s) at t_s; infinite when unknown and moving.
  double cameraTurnRate(double t_s) const;
  void look(double t_s);
  /// The vision VFH on top of path following: may replace the command by a detour's or a stop.
  void avoid(double t_s, const Pose2& X_OB, navigation::TrackCommand* cmd, bool goal_known);
  /// The docking pose in O the positioning mark shows in this frame's landmarks.
  std::optional<Pose2> positioningDockPose(const Pose2& X_OB) const;
  void requestArm(navigation::ArmRequest request);
  /// One cycle of positioning and docking (the docking controller on this frame's marks).
  void dock(const drivers::Odometry& odom);
  /// The docking mark in a look-down frame (instead of landmarks and obstacles).
  void perceiveDockingMark(const perception::GroundProjector& projector);
  void navigate(const drivers::Odometry& odom);
  /// The protective field on the last frame's feet: stops the command of a driving mode when a
  /// foot is in it, and drives on once it has been clear for its clear_s.
  void protect(const drivers::Odometry& odom);
  /// A driving mode the navigate step asks for; while stopped by the field, the one it resumes in.
  void requestDriveMode(Mode m, double t_s, const std::string& cause);
  void leave(double t_s);
  /// The route's next junction, once its ring is identified: the tracker takes its branch.
  void followRoute(double t_s);
  void finishStep(double t_s, const std::string& cause);
  void enterStep(double t_s, const std::string& cause);
  static Mode doneMode(StepKind last);
  const manipulation::ServoReference* taughtView(TaughtView v, const std::string& station) const;
  void startManipulation(const char* name, std::vector<manipulation::Stage> stages,
                         const manipulation::ServoReference& first_view);
  void startPick(double t_s, const std::string& cause);
  void startPlace(double t_s, const std::string& cause);
  /// The pick's, the place's and the deck's arm poses, solved once (inverse kinematics over many
  /// seeds: tens of milliseconds) on first use; nullptr when one is out of reach.
  struct ManipulationPoses {
    Eigen::VectorXd pick_top, place_top;
    DeckPoses deck;
  };
  const ManipulationPoses* manipulationPoses();
  /// One cycle of the running manipulation task (its stages on this cycle's look).
  void manipulate(double t_s);
  /// A failed manipulation step's mode, named by its stage and cause.
  void manipulationFailed(double t_s, const manipulation::StageCommand& cmd, PickLog& log);
  void failPick(double t_s, const std::string& why);
  /// The camera check at the deck's look (none without a check plate and its taught view).
  std::optional<manipulation::CheckCamera> cameraCheck() const;
  /// The face the servo looks at, in a frame of the resting arm, into face_look_.
  void perceiveFace();

  RobotLoop(const RobotConfig& config, const Task& task, std::vector<Step> plan, bool carry,
            drivers::Camera& camera, drivers::MobileBase& base, drivers::Manipulator& arm);

  RobotConfig config_;
  Task task_;
  std::vector<Step> plan_;
  bool carry_ = false;  ///< a pick sets the workpiece on the deck
  std::size_t step_ = 0;
  std::size_t turn_ = 0;  ///< the active navigate step's next turn
  std::vector<BranchTaken> branches_;
  drivers::Camera& camera_;
  drivers::MobileBase& base_;
  drivers::Manipulator& arm_;
  perception::LandmarkDetector detector_;
  perception::ObstacleDetector obstacles_;
  /// The fingers in the view, learnt while driving from frames 3 cm of travel apart.
  perception::SelfMask self_mask_;
  std::optional<Pose2> self_learnt_at_O_;
  mapping::ObstacleMap map_;
  std::vector<mapping::FloorRay> rays_;
  navigation::PathTracker tracker_;
  navigation::StationApproach approach_;
  Supervisor supervisor_;
  JointHistory joints_;
  PoseHistory odometry_;
  /// The base at the last perceived frame's exposure (its stamp), in O: what that frame's marks,
  /// obstacles and rays are relative to (the frame arrives late; the base has moved on since).
  Pose2 X_OB_frame_;
  Eigen::VectorXd q_drive_;
  std::optional<WaistGaze> gaze_;
  navigation::AvoidanceController avoidance_;
  navigation::ProtectiveField field_;
  /// The last driving frame's obstacle feet (where each column's obstacle may stand), in the base
  /// frame B of that frame, which stood at X_OB_feet_.
  std::vector<navigation::FootSpan> feet_B_;
  Pose2 X_OB_feet_;
  /// The floor before the driving outline's front edge the camera does not see (last frame).
  double blind_m_ = 0.0;
  std::vector<BackUp> backups_;
  std::optional<double> field_clear_since_s_;
  double field_stop_s_ = 0.0;
  /// When the field last let the robot drive on: a stop that trips again within clear_s of it
  /// is the same hold (a robot that stops, resumes and stops at the same foot is held).
  std::optional<double> field_resumed_s_;
  Mode field_resume_ = Mode::kFollow;
  int field_back_ups_ = 0;  ///< this leg's back-ups out of the field's holds
  std::optional<double> last_look_s_;
  // Positioning and docking.
  std::optional<navigation::DockingController> docking_;
  std::optional<LookDownPoses> look_down_;
  std::optional<std::optional<ManipulationPoses>> manipulation_poses_;
  perception::DockingMarkDetector dock_detector_;
  std::optional<Eigen::Vector2d> dock_offset_B_;
  navigation::ArmRequest arm_request_ = navigation::ArmRequest::kDrive;
  bool arm_request_sent_ = false;
  double look_down_zoom_ = 1.0;
  perception::DockingMarkMeasurement dock_mark_;
  bool dock_mark_fresh_ = false;
  double dock_mark_stamp_s_ = 0.0;  ///< the exposure of the frame dock_mark_ is from
  double dock_mark_zoom_ = 1.0;     ///< and the zoom it was taken at
  bool dock_still_ = false;         ///< base and arm at rest in the last docking cycle
  cv::Mat dock_frame_;
  // The pick.
  drivers::Gripper* gripper_ = nullptr;
  std::array<std::map<std::string, manipulation::ServoReference>, 4> taught_;
  std::deque<manipulation::ManipulationTask> manip_tasks_;  ///< every one run (pointers stay)
  manipulation::ManipulationTask* manip_ = nullptr;         ///< the running one
  bool manip_wants_looks_ = false;
  manipulation::LookTarget look_target_ = manipulation::LookTarget::kWorkpiece;
  perception::QuadrangleDetector quad_detector_, fixture_detector_, check_detector_;
  std::optional<double> arm_still_since_s_;
  std::optional<manipulation::FaceLook> face_look_;
  double quad_fill_ = 1.0;  ///< the least fill of the look's frames so far
  manipulation::Corners quad_sum_ = manipulation::zeroCorners();
  int quad_frames_ = 0;
  int look_frames_ = 1;
  PickLog pick_log_, place_log_;

  drivers::Frame frame_;
  std::vector<perception::Landmark> landmarks_;
  std::optional<perception::GroundProjector> projector_;
  Eigen::VectorXd projector_q_;
  double projector_zoom_ = 0.0;
  std::optional<double> last_frame_s_;
  bool started_ = false;
  Mode resume_mode_ = Mode::kSearch;
  int frames_ok_ = 0, frames_failed_ = 0;
  CycleReport report_;
};

}  // namespace mmh::mission
