#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "mmh/drivers/arm.hpp"
#include "mmh/manipulation/visual_servo.hpp"

namespace mmh::manipulation {

/// A look at the face the servo drives onto: the corners averaged over the frames of one look
/// of the resting arm, or why there were none.
struct FaceLook {
  enum class Status { kSeen, kNotInView, kCutByBorder };
  Status status = Status::kNotInView;
  Corners corners_px = zeroCorners();
  double stamp_s = 0.0;  ///< the exposure of the look's last frame
  double fill = 1.0;     ///< the least Quadrangle::fill of the look's frames
};

/// What a manipulation task sees each cycle.
struct StageInput {
  double t_s = 0.0;
  /// The arm at rest for the settle time since its last command (the caller restarts the settle
  /// time whenever it sends a command of this task's).
  bool arm_settled = false;
  std::optional<FaceLook> look;  ///< the newest look, exposed after the arm settled
  drivers::GripperState gripper = drivers::GripperState::kOpen;
};

enum class GripperRequest { kNone, kOpen, kClose };

/// What a servo's looks see: the workpiece's top face, the place fixture, or the deck's check
/// plate (of the fixtures' colour).
enum class LookTarget { kWorkpiece, kFixture, kCheckPlate };

enum class TaskStatus { kRunning, kDone, kFailed };

/// Why a task failed.
enum class TaskFailure {
  kNone,
  kOutOfReach,        ///< a move the nominal arm cannot make
  kNotInView,         ///< the servo's target not (wholly) in view for face_timeout_s
  kNotConverged,      ///< the servo ran out of looks
  kClosedOnNothing,   ///< the fingers closed without holding
  kOccupied,          ///< the place fixture has something on it
  kWorkpieceMissing,  ///< the workpiece is not in view where it was set down (the deck)
  kCameraMoved,       ///< the check plate is not seen where it was taught: the mount moved
};

/// What the task asks of the arm, the camera and the gripper this cycle.
struct StageCommand {
  std::optional<Eigen::VectorXd> q;  ///< joints to command now
  std::optional<double> zoom;        ///< the camera's zoom to set now
  GripperRequest gripper = GripperRequest::kNone;
  bool wants_looks = false;  ///< perceive the face this cycle (a servo stage runs)
  LookTarget look_target = LookTarget::kWorkpiece;  ///< ... of this
  double look_dither_rad = 0.0;                     ///< ... looked at as taught
  std::optional<ServoStep> servo_step;              ///< a look-and-move step taken this cycle
  bool servo_converged = false;  ///< this cycle's step converged: the catch follows
  /// A camera check's look this cycle: its largest corner shift from the taught view, px.
  std::optional<double> camera_check_px;
  TaskStatus status = TaskStatus::kRunning;
  TaskFailure failure = TaskFailure::kNone;
  std::string cause;  ///< of kDone / kFailed
  std::string stage;  ///< the stage now running (or the last one)
};

// The stages a manipulation task is made of (MoveIt Task Constructor's model: a move to joints,
// a relative move, a gripper stage, and the visual servo as a generator of the pose).

/// To named joints (and a zoom), until the arm has settled there.
struct MoveToJoints {
  std::string name;
  Eigen::VectorXd q;
  std::optional<double> zoom;
};
/// The tool point along its own z axis (the fingers' direction) by distance_m (negative: back),
/// solved on the nominal arm from the last commanded joints.
struct MoveAlongTool {
  std::string name;
  double distance_m = 0.0;
};
/// Open or close the fingers; closing expects to hold something (else the task fails), opening
/// to let go.
struct Gripper {
  std::string name;
  bool close = false;
};
/// The behaviour-based look-and-move servo onto a taught view (§IV): looks (dithered as taught),
/// one step per look, converged or failed after max_iterations looks.
struct ServoToView {
  std::string name;
  ServoReference reference;
  int max_iterations = 60;
  std::string target = "the workpiece's face";  ///< what the looks see, for the failures
  LookTarget look_target = LookTarget::kWorkpiece;
  double face_timeout_s = 2.0;  ///< no usable look this long: failed
  /// How a target never seen fails (the deck's: the workpiece set down there is missing).
  TaskFailure not_in_view = TaskFailure::kNotInView;
  /// A target that can only be near its taught view (the workpiece on the robot's own deck): a
  /// face whose centre or size is farther than this share of the taught size from the view's is
  /// not the target (another workpiece, or this one fallen off), and the stage fails not_in_view.
  std::optional<double> max_offset_share;
};
/// One look at the place fixture before anything is put on it: failed (kOccupied) when less
/// than min_fill of its plate is seen, so something lies on it; kNotInView after timeout_s.
struct CheckFixtureFree {
  std::string name;
  double min_fill = 0.9;
  double timeout_s = 2.0;
};

/// One look at the check plate on the robot's own deck (from a fixed joint pose, so the arm and
/// the base put the camera where they put it at teaching): every corner within max_shift_px of
/// the taught view's, or the camera has moved on its mount since teaching (kCameraMoved). What
/// the servo drives onto is the taught view, so a camera turned 0.5 deg on its mount would
/// take the fingers 2 mm off the grasp with every feature converged; the check refuses first.
struct CheckCamera {
  std::string name;
  Corners taught_px = zeroCorners();
  double max_shift_px = 2.5;
  double timeout_s = 2.0;
};

using Stage =
    std::variant<MoveToJoints, MoveAlongTool, Gripper, ServoToView, CheckFixtureFree, CheckCamera>;

/// An ordered list of stages run one after the other: the pick and the place are two of them.
/// Pure logic on its inputs (the caller owns the drivers): unit-tested without the loop.
class ManipulationTask {
 public:
  /// `arm` the nominal model (the only one the robot knows), X_EG the gripper's tool point,
  /// `features` the servo's feature function (perception's), `q_now` where the arm is.
  ManipulationTask(std::string name, std::vector<Stage> stages, const drivers::ArmModel& arm,
                   const Eigen::Isometry3d& X_EG, VisualServo::FeatureFn features,
                   const ServoOptions& servo, const Eigen::VectorXd& q_now);

  StageCommand update(const StageInput& in);
  const std::string& name() const { return name_; }
  TaskStatus status() const { return status_; }
  TaskFailure failure() const { return failure_; }
  /// The servo of the running (or last) servo stage.
  const VisualServo* servo() const { return servo_ ? &*servo_ : nullptr; }
  /// The joints last commanded.
  const Eigen::VectorXd& commanded() const { return q_; }

 private:
  void enter(const StageInput& in, StageCommand* out);
  /// true when the running stage has finished (the next one is entered).
  bool run(const StageInput& in, StageCommand* out);
  /// true when in.look is a look not yet used, taken with the arm settled (it is then used).
  bool freshLook(const StageInput& in);
  bool runServo(const ServoToView& s, const StageInput& in, StageCommand* out);
  bool runCheck(const CheckFixtureFree& s, const StageInput& in, StageCommand* out);
  bool runCameraCheck(const CheckCamera& s, const StageInput& in, StageCommand* out);
  bool turnForLook(double roll_rad, StageCommand* out);
  bool moveRelative(const Eigen::Isometry3d& dX_E, StageCommand* out);
  /// False (and the stage failed) when the face c is beyond the stage's max_offset_share.
  bool nearTheView(const ServoToView& s, const Corners& c, StageCommand* out);
  void fail(TaskFailure kind, const std::string& why, StageCommand* out);
  const std::string& stageName() const;

  std::string name_;
  std::vector<Stage> stages_;
  drivers::ArmModel arm_;
  Eigen::Isometry3d X_EG_;
  VisualServo::FeatureFn features_;
  ServoOptions servo_options_;
  Eigen::VectorXd q_;
  std::size_t index_ = 0;
  bool entered_ = false;
  TaskStatus status_ = TaskStatus::kRunning;
  TaskFailure failure_ = TaskFailure::kNone;
  // The servo stage.
  std::optional<VisualServo> servo_;
  int look_phase_ = 0;  ///< a dithered look: 0 while turned by -roll, 1 by +roll
  Corners look_first_ = zeroCorners();
  std::optional<double> last_look_stamp_s_;
  double waiting_since_s_ = 0.0;
};

/// The pick (§IV) after docking: to the top location with the fingers open, the servo onto the
/// taught view, Catch (the fingers along their axis by target_offset_m), close (holding), lift.
std::vector<Stage> pickStages(const Eigen::VectorXd& q_top, double top_zoom,
                              const ServoReference& reference, int max_iterations,
                              double target_offset_m, double lift_m);

/// The place: to the top location holding the workpiece, the servo onto the taught view of the
/// place fixture, lower by lower_m (the workpiece comes to rest in the fixture), open, retreat.
std::vector<Stage> placeStages(const Eigen::VectorXd& q_top, double top_zoom,
                               const ServoReference& reference, int max_iterations, double lower_m,
                               double retreat_m);

/// Before the place: the camera at the place's top location (q_top, zoom) with the fingers
/// empty, one look: the fixture must be free.
std::vector<Stage> checkFixtureStages(const Eigen::VectorXd& q_top, double top_zoom,
                                      double min_fill);
/// The camera's check: the arm to the deck's look (q_look, zoom), one look at the check plate
/// against its taught corners.
std::vector<Stage> checkCameraStages(const Eigen::VectorXd& q_look, double zoom,
                                     const Corners& taught_px, double max_shift_px);
/// The held workpiece onto the base's deck: over the slot, down along the fingers, open, back up,
/// and the arm to the driving pose (joint poses of the nominal arm: the deck rides on the base).
std::vector<Stage> stowStages(const Eigen::VectorXd& q_above, double approach_m,
                              const Eigen::VectorXd& q_drive, double drive_zoom);

/// The workpiece from the deck again: the camera over the deck, the servo onto the view taught
/// there (a face seen beyond max_offset_share of it is not on the deck), catch, close, lift (the
/// pick's stages from the deck's look).
std::vector<Stage> unstowStages(const Eigen::VectorXd& q_look, double zoom,
                                const ServoReference& reference, int max_iterations,
                                double target_offset_m, double lift_m, double max_offset_share);

}  // namespace mmh::manipulation
