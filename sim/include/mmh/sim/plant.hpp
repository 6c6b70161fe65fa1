#pragma once

#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "mmh/common/camera_model.hpp"
#include "mmh/drivers/arm.hpp"
#include "mmh/drivers/base.hpp"

namespace mmh::sim {

/// The simulated robot's true physics, apart from the nominal model the onboard software loads
/// (config/robot.yaml, camera.yaml). Every field is an error against that model, neutral at its
/// default, so a plant of defaults is the model itself. The drivers the simulator hands out report
/// what a real robot's drivers report: encoder angles, odometry from the nominal wheel geometry,
/// the calibrated intrinsics and the nominal arm model; the world moves by the plant.
struct ArmPlant {
  /// Per joint, rad: the link's true angle is the encoder's plus this (a zero set off by a
  /// re-homing or a mastering error). Empty: none.
  std::vector<double> joint_zero_offset_rad;
  /// Per joint, m: that joint's origin lies this much farther from the previous joint, along the
  /// link (machining and assembly tolerance). Empty: none.
  std::vector<double> link_length_error_m;
  double encoder_resolution_rad = 0.0;  ///< the reported angles are multiples of this (0: exact)
  double backlash_rad = 0.0;            ///< play between motor (encoder) and link, each joint
  /// Gravity sag: each joint whose axis is horizontal gives way by this much (rad) per metre of
  /// the flange's horizontal reach beyond it, as a real arm's gears and links deflect.
  double sag_rad_per_m = 0.0;
  /// The links follow the motors with this first-order lag (s): a servo drive's following
  /// error, speed * lag while a joint moves (0: none).
  double tracking_lag_s = 0.0;
  /// A joint that stops rings: the link swings about its rest as A e^(-t/decay) sin(2 pi f t),
  /// A = ring_rad times the share of its top speed the joint stopped from (0: none).
  double ring_rad = 0.0;
  double ring_hz = 6.0;
  double ring_decay_s = 0.08;
};

struct BasePlant {
  /// Relative errors of the wheels' true radii (left, right) and of their true separation against
  /// the nominal BaseConfig: the systematic odometry drift UMBmark measures.
  double wheel_radius_error_left = 0.0;
  double wheel_radius_error_right = 0.0;
  double wheel_separation_error = 0.0;
  /// A wheel whose commanded surface speed is below this (m/s) does not turn (static friction
  /// and the motor driver's deadband). With the wheel acceleration limit it sets the smallest
  /// move the base makes.
  double deadband_mps = 0.0;
  /// The base's suspension gives under the arm: it tilts towards the flange by this (rad) per
  /// metre of the flange's horizontal reach from the arm's mount, about the mount.
  double tilt_rad_per_m = 0.0;
  /// The casters swivel round when the base reverses: over the first caster_swivel_m of travel
  /// after a reversal the base turns by caster_swivel_rad (signed: which way they drag it).
  double caster_swivel_rad = 0.0;
  double caster_swivel_m = 0.03;
};

struct CameraPlant {
  double focal_error = 0.0;  ///< relative: true fx, fy = calibrated * (1 + this)
  Eigen::Vector2d principal_point_error_px = Eigen::Vector2d::Zero();  ///< true cx, cy - calibrated
  /// Added to the calibrated distortion coefficients (k1, k2, p1, p2, k3): what the calibration
  /// left.
  std::array<double, 5> distortion_residual{};
  /// Each change of zoom lands the true focal length off the commanded one by up to this
  /// (relative, uniform): a zoom lens does not return exactly to the same focal length.
  double zoom_repeatability = 0.0;
  /// Frames between an exposure and its arrival at the robot (read-out and transfer, as every
  /// real camera has): the frame exposed at one grab is delivered, stamped with its exposure's
  /// middle, this many grabs later; the first grabs deliver nothing.
  int latency_frames = 0;
  /// The sensor's response against the one perception was tuned on: out = 255 (in /
  /// 255)^(1 / gamma) on every byte (RenderEffects::response_gamma).
  double response_gamma = 1.0;
  /// A rolling shutter: the rows are exposed one after the other, the last this long after the
  /// first (the read-out time; a CMOS sensor at VGA: ~10-30 ms), drawn in 8 bands of rows each
  /// at its own pose; the frame is stamped at its middle row's mid-exposure. 0: a global shutter.
  double rolling_shutter_s = 0.0;
};

/// The gripper's fingers as the camera sees them (their geometry is the robot file's, on the
/// true tool point).
struct GripperPlant {
  bool fingers_in_view = false;            ///< drawn in the camera's view (false: invisible)
  Eigen::Vector3d finger_rgb{70, 72, 78};  ///< anodised aluminium, 0..255 per channel
  /// Each finger's true size against the robot file's (m, + thicker / wider / longer).
  Eigen::Vector3d finger_size_error_m = Eigen::Vector3d::Zero();
};

struct Plant {
  ArmPlant arm;
  BasePlant base;
  CameraPlant camera;
  GripperPlant gripper;
  /// True tool point = nominal X_EG * this (the fingers off the optical axis and the flange).
  Eigen::Isometry3d tool_error = Eigen::Isometry3d::Identity();
};

/// The true camera: the calibrated one with the plant's errors (focal, principal point,
/// distortion residual), at the wide end; atZoom scales it as the lens does.
CameraConfig trueCamera(const CameraConfig& calibrated, const CameraPlant& plant);

/// The true arm geometry: the nominal model with each joint origin lengthened by the plant's
/// link errors (std::invalid_argument when their count differs from the arm's joints).
drivers::ArmModel trueArm(const drivers::ArmModel& nominal, const ArmPlant& plant);

/// Per joint, rad, the sag of the true arm at true link angles q (see ArmPlant::sag_rad_per_m).
Eigen::VectorXd gravitySag(const drivers::ArmModel& arm, const Eigen::VectorXd& q,
                           double sag_rad_per_m);

}  // namespace mmh::sim
