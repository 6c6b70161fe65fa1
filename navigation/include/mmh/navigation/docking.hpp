#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "mmh/common/config.hpp"
#include "mmh/common/geometry.hpp"
#include "mmh/navigation/station_approach.hpp"
#include "mmh/navigation/steering.hpp"

namespace mmh::navigation {

/// `docking:` of config/navigation.yaml: positioning and docking at the station (§III.E, Fig. 9).
struct DockingOptions {
  double settle_s = 0.3;  ///< stopped (base and arm) this long before a frame is measured
  int frames = 3;         ///< measurements averaged per look
  /// The lateral check at the stop, on the positioning mark (ring and strip) in the driving view.
  double lateral_check_tolerance_m = 0.02;
  /// The same check on the docking mark in the look-down view: beyond it, back up and come again.
  double lateral_tolerance_m = 0.006;
  int max_retries = 2;     ///< back-ups before dock_failed (the paper: one)
  double back_up_m = 1.0;  ///< behind the docking location, along the station
  /// The same after the look-down check when the error is at most twice its tolerance: the
  /// casters swivel round at the reversal that starts the way back in, turning the base unseen
  /// by odometry, and the lateral error that leaves grows with the way's length (0.2 deg:
  /// 3.5 mm a metre).
  double fine_back_up_m = 0.4;
  double approach_speed_mps = 0.10;  ///< backing up and coming again
  double decel_mps2 = 0.10;          ///< braking at the end of either
  double look_down_height_m = 1.40;  ///< the camera above the docking mark (the paper: 140 cm)
  double look_down_zoom = 4.0;       ///< zoomed in so that the mark fills most of the view
  double calibration_move_m = 0.10;  ///< the straight move that measures the camera's twist
  /// After a reversal a base's casters swivel round within about this much travel and turn it a
  /// little, which odometry does not see. When the twist's move would reverse the base, it
  /// first drives this far that way and looks again, so that the measured move runs with the
  /// casters trailing (0: no such travel).
  double caster_settle_m = 0.04;
  /// Take the base's own turn over the twist's move (the mark's turn in the view: unequal wheel
  /// radii turn a base that odometry drives straight) out of the mark's apparent motion.
  bool calibration_base_turn = true;
  double yaw_tolerance_rad = deg2rad(0.08);
  double longitudinal_tolerance_m = 0.001;
  double turn_rate_max_radps = deg2rad(5.0);
  double turn_accel_radps2 = deg2rad(20.0);
  double align_speed_mps = 0.03;
  double align_accel_mps2 = 0.05;
  /// The slowest the base moves reliably (above its motors' deadband): the alignment moves never
  /// command less, so the smallest move is one control cycle at these (0.13 mm, 0.03 deg at 30 Hz).
  double min_speed_mps = 0.004;
  double min_turn_rate_radps = deg2rad(1.0);
  /// An alignment move whose odometry has not progressed for this long ends there (a wheel that
  /// stopped short of a deadband the robot was not told); the next look measures what it did.
  double stall_s = 1.0;
  int max_alignments = 10;      ///< angle and longitudinal moves in all, before dock_failed
  double mark_timeout_s = 5.0;  ///< no usable measurement this long while waiting for one

  std::string validate() const;
};

DockingOptions loadDockingOptions(const ConfigNode& node);

/// What the docking controller asks of the arm: the driving pose, or the look-down pose (camera
/// above the docking mark looking straight down), or that pose turned by half a turn about the
/// optical axis (the reversal that cancels the camera's tilt error).
enum class ArmRequest { kDrive, kLookDown, kLookDownReversed };

enum class DockStage {
  kCheck,         ///< stopped at the positioning mark: the lateral check
  kBackUp,        ///< backing up along the station's axis
  kReapproach,    ///< coming again along it to the docking location
  kLookDown,      ///< the arm turns the camera to look down at the docking mark
  kCalibrate,     ///< reversed pair, then a straight move: the camera's mounting error measured
  kAngle,         ///< turning in place to the station's angle
  kLongitudinal,  ///< driving straight to the docking location
  kDocked,
  kFailed,
};
const char* toString(DockStage s);

/// The docking mark as measured in one look-down frame, in B (through the nominal camera pose).
struct MarkSighting {
  Eigen::Vector2d p_BD{0, 0};
  double yaw_B_rad = 0.0;
  /// The frame's exposure time: a sighting exposed before the robot came to rest (a camera
  /// delivers its frames late) is not used.
  std::optional<double> stamp_s;
  /// The zoom the frame was taken at (0: not known). A principal point off its calibration
  /// shifts the floor by an amount that scales with 1 / zoom: the camera's error is measured at
  /// one zoom and holds only there.
  double zoom = 0.0;
};

struct DockInput {
  double t_s = 0.0;
  Pose2 X_OB;               ///< odometry
  bool base_still = false;  ///< wheels at rest
  bool arm_ready = false;   ///< the arm holds the requested pose, still
  /// kCheck: the docking pose in O as the positioning mark shows it this frame.
  std::optional<Pose2> X_OD_check;
  /// Look-down stages: the docking mark seen this frame (at the requested pose).
  std::optional<MarkSighting> mark;
  /// The camera's nominal position (x, y in B) in the look-down pose: the image's nadir.
  Eigen::Vector2d p_B_nadir{0, 0};
};

struct DockCommand {
  double v_mps = 0.0, omega_radps = 0.0;
  ArmRequest arm = ArmRequest::kDrive;
};

/// Time-stamped stage switches, with the cause.
struct DockEvent {
  double t_s = 0.0;
  DockStage stage = DockStage::kCheck;
  std::string cause;
};

/// The positioning and docking supervisor (§III.E). Started at the stop behind the positioning
/// mark: the lateral check (retry: back up along the station's axis and come again, at most
/// max_retries times), the look-down pose, a measurement of the camera's mounting error (the
/// mark seen from the pose and from the pose turned half a turn about the optical axis: the
/// tilt's floor shift changes sign, its mean cancels it; then a straight move: the mark's
/// apparent motion, which must run along -x_B, gives the camera's twist about its axis), the
/// lateral check again on the docking mark, then the angle (turn in place), then the
/// longitudinal position (straight along the station), each measured again until within
/// tolerance. Pure logic on odometry and measurements: the loop feeds it, it commands.
class DockingController {
 public:
  DockingController(const DockingOptions& options, const DockingLayout& layout,
                    const SteeringOptions& steering, double t_s);
  DockCommand update(const DockInput& in);

  DockStage stage() const { return stage_; }
  bool finished() const { return stage_ == DockStage::kDocked || stage_ == DockStage::kFailed; }
  int retries() const { return retries_; }
  const std::vector<DockEvent>& events() const { return events_; }
  const std::string& failure() const { return failure_; }
  /// The docking pose in O as last estimated (from the positioning mark, then the docking mark).
  const std::optional<Pose2>& dockPoseO() const { return X_OD_; }
  /// The last corrected docking mark estimate: the docking pose in B (x, y, yaw).
  const std::optional<Pose2>& dockPoseB() const { return X_BD_; }
  /// The camera's mounting error as measured: the tilt's floor shift at the look-down pose (m,
  /// in B) and the twist about the optical axis (rad).
  Eigen::Vector2d tiltShift() const { return shift_B_; }
  double twist() const { return twist_rad_; }
  bool calibrated() const { return calibrated_; }
  /// The taught offset of the look-down measurement (`mission::teachDockOffset`): where the
  /// docking mark was seen (the camera's tilt shift removed) with the base on a docking pose,
  /// minus where the layout puts it. It is what the arm's joint and link errors do to the
  /// look-down pose, which the reversal cannot see (they do not turn with the camera); every
  /// measurement has it removed.
  void setTaughtOffset(const Eigen::Vector2d& p_B) { taught_offset_B_ = p_B; }
  Eigen::Vector2d taughtOffset() const { return taught_offset_B_; }

 private:
  void to(DockStage s, double t_s, const std::string& cause);
  bool settled(const DockInput& in);
  /// Averages `frames` sightings taken once settled; true when the average is ready in `mean`.
  bool collect(const DockInput& in);
  Pose2 correctedDockPose(const MarkSighting& m, const Eigen::Vector2d& nadir) const;
  DockCommand lineFollow(const Pose2& X_OB, bool reverse) const;

  /// A relative move by odometry: turn in place or straight; true once done.
  bool moveDone(const DockInput& in, DockCommand* cmd);
  void startMove(const Pose2& X_OB, double distance_m, double turn_rad);
  void afterLook(const DockInput& in, DockCommand* cmd);

  DockingOptions o_;
  DockingLayout layout_;
  SteeringOptions steering_;
  DockStage stage_ = DockStage::kCheck;
  std::vector<DockEvent> events_;
  std::string failure_;
  int retries_ = 0, alignments_ = 0;
  bool fine_ = false;
  double back_up_distance_m_ = 1.0;  ///< this back-up's way back  ///< the line is the docking
                                     ///< mark's (look-down), not the positioning mark's
  std::optional<double> still_since_s_;
  double waiting_since_s_ = 0.0;
  std::vector<MarkSighting> sightings_;
  std::vector<Pose2> checks_;
  MarkSighting mean_;
  Pose2 mean_check_;
  std::optional<Pose2> X_OD_, X_BD_;
  // Calibration: the reversed pair (the tilt's shift), squaring to the station, the straight move
  // (the twist), and the pair again at a zoom whose shift is not known yet.
  enum class CalStep {
    kPairFirst,         ///< the look-down view
    kPairReversed,      ///< the same turned half a turn about the optical axis
    kSquare,            ///< turning square to the station
    kBeforeMove,        ///< the look the move is measured from
    kCasterSettle,      ///< a reversal's first few centimetres, so the casters trail
    kMove,              ///< the straight move
    kAfterMove,         ///< the look after it
    kZoomPairFirst,     ///< the pair at another zoom ...
    kZoomPairReversed,  ///< ... then back to resume_step_
  };
  CalStep cal_step_ = CalStep::kPairFirst;
  MarkSighting cal_a_, cal_b_;
  Eigen::Vector2d shift_B_{0, 0};
  Eigen::Vector2d taught_offset_B_{0, 0};
  double twist_rad_ = 0.0;
  bool calibrated_ = false;
  /// The tilt shift by zoom: a principal point off its calibration shifts the floor by an
  /// amount that scales with 1 / zoom, and the reversal measures it with the tilt's.
  std::vector<std::pair<double, Eigen::Vector2d>> shifts_;
  double pair_zoom_ = 0.0;  ///< the zoom the reversed pair being taken is at
  DockStage resume_stage_ = DockStage::kCalibrate;
  CalStep resume_step_ = CalStep::kPairFirst;
  Eigen::Vector2d shiftAt(double zoom) const;
  /// True when the sighting cannot be used yet: its zoom's shift is not known (the reversed
  /// pair is taken again there first) or a reversed pair's halves would differ in zoom.
  bool zoomUnmeasured(const MarkSighting& m, double t_s);
  double cal_moved_m_ = 0.0;
  double cal_sign_ = 0.0;  ///< the twist move's direction, once chosen (0: not yet)
  /// The direction the base last travelled (+1 forward): docking starts after the approach.
  double travel_sign_ = 1.0;
  // The current relative move.
  /// True when the move's remainder has not shrunk for stall_s (and records its progress).
  bool stalled(double rem, double t_s);
  bool moving_ = false;
  Pose2 move_start_;
  double move_distance_m_ = 0.0, move_turn_rad_ = 0.0;
  double move_least_rem_ = 0.0;      ///< the least remainder of the move so far
  double move_progress_t_s_ = -1.0;  ///< when the remainder last shrank (-1: not yet)
  ArmRequest arm_ = ArmRequest::kDrive;
};

}  // namespace mmh::navigation
