#pragma once

#include <Eigen/Geometry>
#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mmh/common/config.hpp"
#include "mmh/drivers/base.hpp"

namespace mmh::drivers {

/// A serial arm as an orocos-kdl chain read from config, with joint limits, named poses and the
/// nominal camera mounting X_EC (camera optical frame in the end-effector frame E).
class ArmModel {
 public:
  /// Reads `mount` (arm base in B), `joints` (each: name, axis x|y|z, origin pose, limits_deg,
  /// max_speed_deg_s), `flange` (E in the last joint's frame), `camera_mount` (X_EC),
  /// `named_poses`.
  /// Or, with `urdf: FILE` (relative to the robot file), the chain from the URDF: `base_link`
  /// (B's link), `tip_link` (E's), `camera_link` (C's, below the tip through fixed joints); the
  /// revolute joints between base and tip with their limits and velocities, the fixed joints
  /// folded into the next joint's origin. Each axis must be +x, +y or +z of its joint's frame.
  /// `named_poses` stay in the YAML either way. InputError naming the key for anything wrong.
  static ArmModel load(const ConfigNode& node);
  /// An arm with no joints (placeholder until load()).
  ArmModel();
  ArmModel(const ArmModel&);
  ArmModel& operator=(const ArmModel&);
  ArmModel(ArmModel&&) noexcept;
  ArmModel& operator=(ArmModel&&) noexcept;
  ~ArmModel();

  int dof() const;
  /// X_BE for joint angles q (rad), by KDL's forward kinematics; q must have dof() values.
  Eigen::Isometry3d forward(const Eigen::VectorXd& q) const;
  /// X_BC = X_BE(q) * X_EC.
  Eigen::Isometry3d cameraPose(const Eigen::VectorXd& q) const { return forward(q) * X_EC_; }
  const Eigen::Isometry3d& X_EC() const { return X_EC_; }
  /// Joint angles within the limits that put E at X_BE (KDL's Newton-Raphson solver with joint
  /// limits from q_seed, then Levenberg-Marquardt from the seed and from the middle of the
  /// limits); nullopt when none reaches it within 0.1 mm and 0.01 deg.
  std::optional<Eigen::VectorXd> inverse(const Eigen::Isometry3d& X_BE,
                                         const Eigen::VectorXd& q_seed) const;
  /// A relative move of the end-effector: joint angles within the limits that put E at
  /// X_BE(q) * X_EE' (X_EE': the new E in the current E), from q; nullopt when out of reach.
  std::optional<Eigen::VectorXd> relativeMove(const Eigen::VectorXd& q,
                                              const Eigen::Isometry3d& X_EE) const {
    return inverse(forward(q) * X_EE, q);
  }
  /// The same for the camera: E at X_BC * X_EC^-1 (the nominal mounting).
  std::optional<Eigen::VectorXd> cameraInverse(const Eigen::Isometry3d& X_BC,
                                               const Eigen::VectorXd& q_seed) const {
    return inverse(X_BC * X_EC_.inverse(), q_seed);
  }
  /// Each joint's frame in B at joint angles q (its origin on the axis, the axis along the
  /// frame's x, y or z as `axes()` says), by KDL's forward kinematics.
  std::vector<Eigen::Isometry3d> jointFrames(const Eigen::VectorXd& q) const;
  /// Per joint, the index of its axis in its own frame (0 x, 1 y, 2 z).
  std::vector<int> axes() const;
  /// A copy whose joint origins (the fixed offset before each joint) are each lengthened by
  /// length_error_m[i] along themselves; an origin of zero length is left as it is.
  /// std::invalid_argument when the count differs from dof().
  ArmModel withLinkLengthErrors(const std::vector<double>& length_error_m) const;
  /// Joint angles (rad) of a named pose; throws InputError for an unknown name.
  Eigen::VectorXd namedPose(const std::string& name) const;
  bool hasNamedPose(const std::string& name) const { return named_.count(name) > 0; }
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }
  const Eigen::VectorXd& maxSpeed() const { return max_speed_; }
  /// Programming error (std::invalid_argument with both sizes) when q does not fit the arm.
  void checkSize(const Eigen::VectorXd& q, const char* what) const;

 private:
  static ArmModel loadUrdfChain(const ConfigNode& node);
  void readNamedPoses(const ConfigNode& node);
  struct Chain;
  std::unique_ptr<Chain> chain_;
  Eigen::Isometry3d X_EC_ = Eigen::Isometry3d::Identity();
  Eigen::VectorXd lower_, upper_, max_speed_;
  std::map<std::string, Eigen::VectorXd> named_;
};

/// Joint angles (rad) as measured at a time.
struct JointState {
  Eigen::VectorXd q;
  double stamp_s = 0.0;
};

/// A position-controlled manipulator.
class Manipulator {
 public:
  virtual ~Manipulator() = default;
  /// The latest measured joint angles and their time stamp (same clock as camera frames).
  virtual JointState state() const = 0;
  Eigen::VectorXd joints() const { return state().q; }
  /// Moves every joint towards q at up to its speed limit; q is clamped to the limits. A q of the
  /// wrong size is a programming error (std::invalid_argument).
  virtual void commandJoints(const Eigen::VectorXd& q) = 0;
  /// True while the last command has not been reached.
  virtual bool moving() const = 0;
  virtual const ArmModel& model() const = 0;
};

/// A two-finger parallel gripper on the flange: its tool centre point G (between the fingertips,
/// z_G along the fingers, closing along x_G) in E, and how wide it opens.
struct GripperConfig {
  Eigen::Isometry3d X_EG = Eigen::Isometry3d::Identity();
  double max_opening_m = 0.08;
  double close_time_s = 0.5;
  /// Each finger a box: thickness along x_G, width along y_G, length along z_G; its inner face
  /// half the opening from G, its tip `finger_tip_m` beyond G along z_G. The camera sees them.
  Eigen::Vector3d finger_size_m{0.012, 0.016, 0.07};
  double finger_tip_m = 0.01;
  /// The two fingers at an opening, as boxes in G: each box's frame at its base face's centre
  /// (z along z_G towards the tip), its size.
  struct FingerBox {
    Eigen::Isometry3d X_GF = Eigen::Isometry3d::Identity();
    Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
  };
  std::array<FingerBox, 2> fingers(double opening_m) const;
};
GripperConfig loadGripperConfig(const ConfigNode& node);

enum class GripperState { kOpen, kMoving, kClosed, kHolding };
const char* toString(GripperState s);

/// open / close and what the fingers report: closed on nothing, or holding something.
class Gripper {
 public:
  virtual ~Gripper() = default;
  virtual void open() = 0;
  virtual void close() = 0;
  virtual GripperState state() const = 0;
};

/// The arm's body for collision checks (`body:` in the robot file): its links as capsules of
/// this radius between successive joint origins, and the camera and gripper housing as a box on
/// the flange (x_E, y_E across, z_E from the flange out). The fingers are not in it: they are what
/// touches the workpiece on purpose.
struct BodyGeometry {
  double link_radius_m = 0.045;
  Eigen::Vector3d tool_housing_size_m{0.09, 0.09, 0.14};
};

/// config/robot.yaml: the base (`base:`), the arm (`arm:`), its gripper (`gripper:`) and body
/// (`body:`).
struct RobotDescription {
  BaseConfig base;
  ArmModel arm;
  GripperConfig gripper;
  BodyGeometry body;
};

/// Reads a robot file; InputError names the file, line and key.
RobotDescription loadRobotFile(const std::string& path);

}  // namespace mmh::drivers
