#pragma once

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "mmh/manipulation/neural_fuzzy.hpp"

namespace mmh::manipulation {

/// How the camera is servoed onto the taught view: the paper's six neural fuzzy controllers with
/// back-propagation, the same with the consequents fixed, or the classical point-feature IBVS.
enum class ServoMethod { kFuzzy, kFuzzyFixed, kIbvs };
const char* toString(ServoMethod m);

/// The behaviours of Fig. 6-7. Approach = Center (CoG -> camera x, y) + Zoom (size -> camera z);
/// Surround = Yaw and Pitch (the two side ratios -> rotations about the image axes along the
/// quadrangle's sides) + Roll (principal angle -> rotation about the optical axis), with Center
/// and Zoom kept on. Catch (down, close, lift) is not visual and runs outside the servo.
enum class Behaviour { kApproach, kSurround, kConverged };
const char* toString(Behaviour b);

/// The six features' order: xg, yg, size, ratio_along, ratio_across, angle (perception's
/// QuadrangleFeatures), and the six camera motions they drive.
constexpr int kFeatures = 6;
using Vector6 = Eigen::Matrix<double, 6, 1>;

struct ServoOptions {
  ServoMethod method = ServoMethod::kFuzzy;
  int sets = 7;
  double initial_step = 0.6;
  double learning_rate = 0.5;
  /// Each controller's input scale: the error at which its outer sets saturate.
  Vector6 input_scale = (Vector6() << 150.0, 150.0, 60.0, 0.2, 0.2, 0.6).finished();
  /// Approach ends when the CoG is within this (px) and the size within this share of its
  /// reference; the servo has converged when every error is within `fine`.
  double approach_centre_px = 6.0, approach_size_share = 0.03;
  Vector6 fine = (Vector6() << 0.8, 0.8, 0.5, 0.0006, 0.0006, 0.0035).finished();
  double max_translation_m = 0.03;  ///< per look-and-move iteration
  double max_rotation_rad = 0.09;   ///< per look, of the turn about axes in the image plane
  /// Per look, of the turn about the optical axis (Roll): it cannot throw the face out of view,
  /// so a face turned far from its taught angle is turned back in a few looks.
  double max_roll_rad = 20.0 * 3.14159265358979323846 / 180.0;
  double ibvs_gain = 0.6;  ///< IBVS: V = -gain L^+ e, applied for one unit of time per look

  std::string validate() const;
};

/// The taught view: the quadrangle's corners at the target location (px), its six features, the
/// nominal depth of the face there, and the camera's intrinsics (the zoom the servo runs at).
struct ServoReference {
  std::array<Eigen::Vector2d, 4> corners_px;
  Vector6 features = Vector6::Zero();
  double depth_m = 0.2;
  double fx = 500.0, fy = 500.0, cx = 320.0, cy = 240.0;
  /// How the view was looked at: the camera turned by -/+ this about its optical axis and the
  /// two views averaged (0: once, unturned). The servo's looks must see the face the same way.
  double dither_roll_rad = 0.0;
};

/// One look-and-move step: the errors seen, the behaviour it ran, and the camera's displacement
/// (in the camera frame C: translation, then rotation as a rotation vector).
struct ServoStep {
  Behaviour behaviour = Behaviour::kApproach;
  Vector6 errors = Vector6::Zero();
  Eigen::Vector3d translation_C = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation_C = Eigen::Vector3d::Zero();
};

/// A quadrangle's four corners in the image (px).
using Corners = std::array<Eigen::Vector2d, 4>;
inline Corners zeroCorners() {
  const Eigen::Vector2d z = Eigen::Vector2d::Zero();
  return {z, z, z, z};
}

/// A look's dither: the camera turned by `roll_rad` about its optical axis (the new frame in the
/// current one: a rotation about z). Turning the camera about its optical axis turns the image
/// about the principal point, whatever the scene: unrollCorners maps corners seen after the turn
/// to where the unturned camera sees them (exact for a pure roll; the nominal mount makes the
/// true motion a roll plus a small tilt and shift, which a symmetric pair of turns cancels to
/// first order). Edges that run along the pixel grid are measured in steps of the sensor's (or a
/// renderer's) pixel quantisation; turned a little they cross it, and the steps average out.
Eigen::Isometry3d rollAboutOpticalAxis(double roll_rad);
Corners unrollCorners(const Corners& seen, double roll_rad, const ServoReference& intrinsics);
/// `b` in the cyclic order (same sense of rotation) that puts each of its corners nearest the
/// corner of `a` with the same index: corners of one face seen twice are averaged index by index.
Corners inOrderOf(const Corners& a, const Corners& b);
/// The dither for a face whose principal angle is `face_angle_rad`: the turn in [min, max]
/// (0.25 deg steps, the smallest of equals) that keeps both turned views' sides farthest from
/// the pixel grid's directions (multiples of 45 deg, where a side's quantisation steps repeat
/// along it and do not average out).
double chooseDitherRoll(double face_angle_rad, double min_rad, double max_rad);

/// The camera displacement as a pose of the new camera frame in the current one.
Eigen::Isometry3d displacement(const ServoStep& s);

/// The end-effector's displacement (new E in current E) for a camera displacement, the camera and
/// the end-effector being one rigid body with the (nominal) mounting X_EC: X_EC dX_C X_EC^-1.
Eigen::Isometry3d endEffectorDisplacement(const Eigen::Isometry3d& dX_C,
                                          const Eigen::Isometry3d& X_EC);

/// The behaviour-based look-and-move servo of §IV. Each controller's nominal plant gain (feature
/// change per unit of its motion) is the finite difference of the features of the reference
/// quadrangle's face, a plane at the reference depth facing the camera, under that motion:
/// the nominal camera model, nothing of the true geometry.
class VisualServo {
 public:
  /// `features` computes the six features from four corners (px) with the principal axis'
  /// direction taken within a quarter turn of a hint (perception owns it; the servo passes its
  /// reference's angle, and needs the function for the nominal gains too).
  using FeatureFn = Vector6 (*)(const std::array<Eigen::Vector2d, 4>&, double axis_hint_rad);
  VisualServo(const ServoOptions& options, const ServoReference& reference, FeatureFn features);

  /// The next step from the quadrangle seen now (its corners, px).
  ServoStep step(const std::array<Eigen::Vector2d, 4>& corners_px);

  Behaviour behaviour() const { return behaviour_; }
  int iterations() const { return iterations_; }
  /// Iterations spent in each behaviour so far (approach, surround).
  int iterationsIn(Behaviour b) const { return b == Behaviour::kApproach ? approach_ : surround_; }
  const Vector6& plantGains() const { return gains_; }
  const std::vector<NeuralFuzzyController>& controllers() const { return nfc_; }

 private:
  Vector6 errorsOf(const std::array<Eigen::Vector2d, 4>& c) const;
  ServoOptions o_;
  ServoReference ref_;
  FeatureFn features_;
  Vector6 gains_ = Vector6::Ones();
  std::vector<NeuralFuzzyController> nfc_;
  std::array<bool, kFeatures> active_{};
  Eigen::Vector3d axis_along_{1, 0, 0}, axis_across_{0, 1, 0};  ///< rotation axes in C
  Behaviour behaviour_ = Behaviour::kApproach;
  int iterations_ = 0, approach_ = 0, surround_ = 0;
};

}  // namespace mmh::manipulation
