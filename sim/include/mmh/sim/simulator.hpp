#pragma once

#include <Eigen/Geometry>
#include <deque>
#include <future>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "mmh/common/camera_model.hpp"
#include "mmh/drivers/arm.hpp"
#include "mmh/drivers/base.hpp"
#include "mmh/drivers/camera.hpp"
#include "mmh/sim/plant.hpp"
#include "mmh/sim/renderer.hpp"
#include "mmh/sim/world.hpp"

namespace mmh::sim {

/// The camera stops delivering frames from `at_s` for `duration_s` (a USB reset, a driver hang).
struct CameraStall {
  double at_s = 0.0;
  double duration_s = 0.0;
};

/// How the simulated camera behaves like a real one. The defaults are a real hall's camera; each
/// effect is off at its neutral value (supersampling 1, exposure 0, ...).
struct SensorOptions {
  int supersampling = 2;               ///< subsamples per pixel side at surface edges
  double exposure_s = 0.008;           ///< motion blur from the camera's own motion during it
  double auto_exposure_tau_s = 0.3;    ///< the exposure follows a change of light with this lag
  double auto_exposure_target = 0.45;  ///< mean image intensity it aims for (0..1)
  double vignetting = 0.15;            ///< relative light lost at the image corners
  bool soft_shadows = true;            ///< contact shadows at the feet of obstacles
  double frame_drop_rate = 0.0;        ///< probability that a frame is lost
  std::vector<CameraStall> stalls;
};

/// The wheels lose their grip for a while (a wet or oily patch): the slip's relative sigma is
/// `sigma` instead of SimOptions::wheel_slip_sigma.
struct SlipBurst {
  double at_s = 0.0, duration_s = 0.0;
  double sigma = 0.3;
};

/// A wheel that does not turn for a while (debris jammed in it, a brake that sticks): it stands,
/// and its encoder with it; the other wheel goes on as commanded.
struct StuckWheel {
  double at_s = 0.0, duration_s = 0.0;
  bool left = true;
};

/// An arm joint whose drive stalls (an overcurrent, a brake that does not release): the arm's
/// controller halts the whole move on the following error and resumes it when the joint frees,
/// as an industrial arm's axis group does.
struct JointStall {
  double at_s = 0.0, duration_s = 0.0;
  int joint = 0;  ///< from 0 at the base
};

/// The camera knocked on its mount (a bump against a rack, a loosened screw): from at_s on, the
/// true mount is the one before times `error` (in the camera's frame). The teaching before the
/// run never sees it.
struct CameraKnock {
  double at_s = 0.0;
  Eigen::Isometry3d error = Eigen::Isometry3d::Identity();
};

/// A flat plate fixed on the robot's deck (the check plate the camera's mount is verified on):
/// its bottom face's centre in B, its size and colour.
struct DeckPlate {
  Eigen::Vector3d p_B{-0.22, 0.05, 0.80};
  Eigen::Vector3d size_m{0.03, 0.03, 0.002};
  Rgb color{60, 160, 80};
};

/// The robot's body in the ground truth's collision check, beyond the base's box: the arm's links
/// (capsules between successive joint origins of the true arm), the camera and gripper housing on
/// the flange (the robot file's `body:`), and the workpiece the gripper holds or the deck carries
/// (as its box less a skin, so that resting on a support is not a contact).
struct BodyOptions {
  bool arm = true;  ///< false: the base's box alone (the check before issue 20)
  drivers::BodyGeometry geometry;
  double workpiece_skin_m = 0.001;  ///< a contact must go this deep into the workpiece's box
};

/// The simulator's own settings and the faults it injects (the robot's software never sees them).
struct SimOptions {
  uint64_t seed = 1;
  double wheel_slip_sigma = 0.02;   ///< relative wheel speed error, per physics step
  double camera_noise_sigma = 2.0;  ///< sensor noise, grey levels
  double physics_dt_s = 0.005;
  /// True camera mounting = nominal X_EC * hand_eye_error: the controllers only know the nominal.
  Eigen::Isometry3d hand_eye_error = Eigen::Isometry3d::Identity();
  SensorOptions sensor;
  /// The true physics, apart from the nominal model the drivers report (defaults: the model).
  Plant plant;
  bool reference_renderer = false;  ///< ray-cast every pixel on its own (slow; for comparisons)
  /// With camera latency (plant.camera.latency_frames), draw each frame on a render thread while
  /// the robot works on the ones before it; else draw it at its exposure, on OpenCV's pool. The
  /// frames are the same bytes either way (test). Unset: the thread when the machine has 4 or
  /// more hardware threads (on 2, the renderer's own row split over both is faster).
  std::optional<bool> render_thread;
  /// In transit: the workpiece riding on the deck slides off onto the floor beside the base at
  /// this time (a fault; unset: never).
  std::optional<double> workpiece_falls_off_at_s;
  std::vector<SlipBurst> slip_bursts;
  std::vector<StuckWheel> stuck_wheels;
  std::vector<JointStall> joint_stalls;
  std::optional<CameraKnock> camera_knock;
  /// Drawn on the deck (the robot file's carry.check_plate; unset: none).
  std::optional<DeckPlate> deck_plate;
  BodyOptions body;
};

/// A contact begun between a part of the robot and a solid of the world (or a walker).
struct Contact {
  double t_s = 0.0;
  std::string solid;
  std::string part;  ///< "base", "arm link N" (1 = from the mount), "tool", "workpiece"
  /// The robot's own motion closed the gap: at the contact point, its speed towards the other body
  /// (m/s) is above 2 cm/s and at least the walker's towards it. A walker that walks into a robot
  /// standing, moving away, or moving past slower than the walker closes in, has not been hit by
  /// the robot; a solid that does not move always has.
  bool by_robot = true;
  double robot_closing_mps = 0.0, walker_closing_mps = 0.0;
};

/// The built-in simulator: differential-drive base with wheel speed and acceleration limits and
/// slip, kinematic arm, ray-cast camera on the end-effector, FCL ground-truth collisions.
/// Time advances only through step(), so a run is deterministic for a seed.
/// The base, arm and camera it is built with are the robot's nominal model: its drivers report
/// by it (odometry from the nominal wheels, encoder angles, the calibrated intrinsics, the nominal
/// arm model), as a real robot's drivers do; the world moves by that model with the errors of
/// options.plant (plant.hpp).
class Simulator {
 public:
  /// q0 must fit the arm (std::invalid_argument otherwise).
  Simulator(World world, const drivers::BaseConfig& base, const drivers::ArmModel& arm,
            const CameraConfig& camera, const SimOptions& options, const Pose2& X_WB0,
            const Eigen::VectorXd& q0);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  drivers::Camera& camera();
  drivers::MobileBase& base();
  drivers::Manipulator& arm();
  /// The gripper on the flange (default GripperConfig until setGripper).
  drivers::Gripper& gripper();
  void setGripper(const drivers::GripperConfig& config) { gripper_cfg_ = config; }

  /// Ground truth of the last close: the tool point's pose against the first workpiece's
  /// designated grasp (in the grasp frame), and whether the fingers closed around it.
  struct GraspTruth {
    bool closed = false;   ///< a close has completed
    bool holding = false;  ///< the workpiece is between the fingers, within tolerance
    Eigen::Vector3d p_error_m = Eigen::Vector3d::Zero();
    double tilt_error_rad = 0.0;  ///< between the fingers' axis and the face's normal
    double yaw_error_rad = 0.0;   ///< about it (modulo half a turn: the fingers are alike)
    double lifted_m = 0.0;        ///< how far the workpiece is above where it lay
  };
  GraspTruth graspTruth() const;
  /// Every close's truth, in order (a job's pick, then the deck's).
  const std::vector<GraspTruth>& graspHistory() const { return grasp_history_; }

  /// Ground truth of each time the fingers let go of the workpiece: it comes to rest level, at
  /// its yaw, on the highest support under its centre (a fixture's plate, a station's top, the
  /// base's deck, else the floor). On the deck it rides with the base.
  struct Release {
    double t_s = 0.0;
    std::string support;  ///< the fixture's, the station's name, "deck" or "floor"
    Eigen::Isometry3d X_WP = Eigen::Isometry3d::Identity();  ///< where it came to rest
    double drop_m = 0.0;  ///< how far it fell (its bottom above the support when let go)
  };
  const std::vector<Release>& releases() const { return releases_; }

  /// The teaching person's hand: puts the arm, at rest, where the true flange is at X_BE (in B),
  /// solved on the true arm (the plant); false when out of the true arm's reach. For teaching
  /// and tests only: the onboard side moves the arm through its driver.
  bool placeFlange(const Eigen::Isometry3d& X_BE);
  /// The same for the true tool point G (the gripper's X_EG with the plant's tool error) at X_BG.
  bool placeTool(const Eigen::Isometry3d& X_BG) {
    return placeFlange(X_BG * (gripper_cfg_.X_EG * options_.plant.tool_error).inverse());
  }
  /// The true flange pose in B and the true link angles (plant offsets, backlash, sag applied).
  Eigen::Isometry3d trueFlangeInBase() const;
  Eigen::VectorXd trueLinkAngles() const { return trueAngles(q_link_); }

  void step(double dt_s);
  double time() const { return t_; }

  // Ground truth, for reports and tests only: algorithms see the driver interfaces.
  Pose2 X_WB() const { return X_WB_; }
  /// The odometry frame O in the world: the start pose.
  Pose2 X_WO() const { return X_WO_; }
  Eigen::Isometry3d X_WC() const;
  /// Frames the camera lost (drops and stalls) and the exposure gain it runs at now.
  int framesDropped() const { return frames_dropped_; }
  double exposureGain() const { return exposure_gain_; }
  /// Number of contacts begun between the robot (the base's box, the arm, the tool housing, the
  /// held or carried workpiece: BodyOptions) and a solid (each solid counts its own contacts, also
  /// while the robot already touches another) that the robot's motion caused (Contact::by_robot).
  int collisionCount() const { return collisions_; }
  /// Contacts a walker made with the robot that the robot's motion did not cause.
  int walkedIntoCount() const { return walked_into_; }
  /// Of walkedIntoCount(), those where the robot too was closing in (above 2 cm/s, slower than
  /// the walker): the person walked into a robot moving towards them, not a standing one.
  int walkedIntoMovingCount() const { return walked_into_moving_; }
  /// Where each walker is now (world().walkers' order).
  std::vector<Eigen::Vector2d> walkerPositions() const;
  bool inCollision() const;
  /// Names of the solids the robot has touched, in the order of first contact.
  const std::vector<std::string>& collidedWith() const { return collided_with_; }
  /// Every contact begun, with the part of the robot that made it.
  const std::vector<Contact>& contacts() const { return contacts_; }
  const World& world() const { return world_; }
  /// Signed distance (m) from the robot footprint to the nearest solid that stands still (not the
  /// walkers, whose contacts are counted apart), by FCL; large when none.
  double clearance() const;

 private:
  class SimCamera;
  class SimBase;
  class SimArm;
  class SimGripper;
  void stepGripper(double dt);
  void releaseWorkpiece();
  Eigen::Isometry3d toolPose() const;  ///< true X_WG
  GraspTruth graspNow() const;         ///< the tool point against the grasp now (closed not set)
  double fingerOpening() const;        ///< the fingers' true opening now, m
  /// The fingers as boxes in the true camera frame now (none when not drawn).
  std::vector<Workpiece> fingersInCamera() const;
  struct Collision;
  void stepBase(double dt);
  bool grabFrame(drivers::Frame& frame, double zoom);
  /// Whether the exposure starting now is lost (a stall, a random drop).
  bool exposureLost();
  RenderRequest exposureRequest(double zoom, uint64_t index) const;
  /// Auto exposure: the gain of the next exposure from the frame just read out.
  void adaptExposure(const cv::Mat& bgr);
  Eigen::Isometry3d cameraPoseAt(double seconds_ago) const;
  /// The true link angles for link angles q after the backlash (zero offsets and sag added).
  Eigen::VectorXd trueAngles(const Eigen::VectorXd& q_link) const;
  void stepArm(double dt);
  void checkCollision();
  void stepWalkers();
  /// At the contact point p_W with the walker of solid i (m/s): the robot's speed towards the
  /// walker, and the walker's towards the robot.
  std::pair<double, double> closingSpeeds(std::size_t i, const Eigen::Vector3d& p_W) const;
  /// The robot's parts in W for the collision check (the arm's only when arm_near).
  struct BodyPart;
  void bodyParts(bool arm_near, std::vector<BodyPart>& out) const;
  void buildBody();

  World world_;
  drivers::BaseConfig base_cfg_;
  drivers::ArmModel arm_model_;    ///< nominal: what the arm's driver reports
  drivers::ArmModel arm_true_;     ///< the plant's geometry
  CameraConfig cam_cfg_;           ///< calibrated: what the camera's driver reports
  CameraConfig cam_true_;          ///< the plant's lens
  double zoom_focal_error_ = 0.0;  ///< of the last zoom change (plant.camera.zoom_repeatability)
  SimOptions options_;
  Renderer renderer_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> slip_{0.0, 1.0};

  double t_ = 0.0;
  Pose2 X_WB_, X_WO_, X_OB_;
  double cmd_v_ = 0.0, cmd_w_ = 0.0;
  double wheel_l_ = 0.0, wheel_r_ = 0.0;  // achieved wheel surface speeds, m/s
  Eigen::VectorXd q_, q_target_;          ///< motor angles, as the encoders see them
  Eigen::VectorXd q_link_, q_link_prev_;  ///< after the backlash
  Eigen::VectorXd q_follow_;              ///< the motors' angles through the tracking lag
  Eigen::VectorXd q_play_;                ///< ... and the backlash (q_link_ less the ring)
  Eigen::VectorXd ring_amp_, ring_t0_;    ///< each joint's ring after its last stop
  Eigen::VectorXd moving_dq_;             ///< each joint's speed in its last full-speed step
  int travel_sign_ = 0;                   ///< the base's direction of travel (0: not yet)
  Eigen::Vector3d p_B_mount_ = Eigen::Vector3d::Zero();  ///< the arm's first joint origin
  double swivel_left_m_ = 0.0;                           ///< travel left in a caster swivel
  Pose2 X_WB_prev_;  ///< one physics step ago: the camera's motion during the exposure
  double step_dt_ = 0.0;
  int frames_dropped_ = 0;
  double exposure_gain_ = 1.0;
  std::mt19937_64 camera_rng_;
  uint64_t frames_ = 0;
  /// Frames exposed and not yet delivered (plant.camera.latency_frames), oldest first; the last
  /// may still be drawing on the render thread.
  struct InFlight {
    bool lost = false;
    double stamp_s = 0.0, zoom = 1.0;
    Renderer::JobPtr job;
    cv::Mat bgr;
    std::future<void> drawing;
  };
  std::deque<InFlight> in_flight_;
  bool render_thread_ = false;
  int collisions_ = 0, walked_into_ = 0, walked_into_moving_ = 0;
  std::vector<bool> in_contact_;  ///< per solid
  /// The walkers are the last solids of world_ (from walker_solid0_), in world_.walkers' order;
  /// each sets off at its walker_start_s_ (unset: not yet).
  std::size_t walker_solid0_ = 0;
  /// world_.on_base's boxes to where the base carries them now.
  void moveOnBase();
  /// The arm's mount tilted by the suspension (plant.base.tilt_rad_per_m) under a flange at
  /// X_BE of the untilted arm: the transform applied to the whole arm in B.
  Eigen::Isometry3d suspensionTilt(const Eigen::Isometry3d& X_BE) const;
  /// The true flange in B at link angles q_link (zeros, sag, the suspension's tilt).
  Eigen::Isometry3d flangeAt(const Eigen::VectorXd& q_link) const;
  std::vector<std::optional<double>> walker_start_s_;
  std::vector<std::string> collided_with_;
  std::vector<Contact> contacts_;

  std::unique_ptr<SimCamera> camera_;
  std::unique_ptr<SimBase> base_;
  std::unique_ptr<SimArm> arm_;
  std::unique_ptr<SimGripper> gripper_;
  drivers::GripperConfig gripper_cfg_;
  drivers::GripperState gripper_state_ = drivers::GripperState::kOpen;
  double gripper_busy_s_ = 0.0;
  bool gripper_closing_ = false;
  double gripper_opening_from_m_ = 0.0;  ///< where the fingers were when the last command came
  GraspTruth grasp_;
  std::vector<GraspTruth> grasp_history_;
  Eigen::Isometry3d X_GP_ = Eigen::Isometry3d::Identity();  ///< the held workpiece in G
  double workpiece_z0_ = 0.0;
  std::vector<Release> releases_;
  bool on_deck_ = false;                                    ///< the workpiece rides on the base
  Eigen::Isometry3d X_BP_ = Eigen::Isometry3d::Identity();  ///< ... there
  std::unique_ptr<Collision> collision_;
};

}  // namespace mmh::sim
