#include "mmh/manipulation/visual_servo.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "mmh/common/geometry.hpp"
#include "mmh/manipulation/ibvs.hpp"

namespace mmh::manipulation {

namespace {

Eigen::Vector2d normalised(const ServoReference& r, const Eigen::Vector2d& px) {
  return {(px.x() - r.cx) / r.fx, (px.y() - r.cy) / r.fy};
}

/// The reference corners of a plane facing the camera at the reference depth, seen after the
/// camera moved by dX (the new camera frame in the old one), px.
std::array<Eigen::Vector2d, 4> moved(const ServoReference& r, const Eigen::Isometry3d& dX) {
  std::array<Eigen::Vector2d, 4> out;
  const Eigen::Isometry3d inv = dX.inverse();
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d n = normalised(r, r.corners_px[k]);
    const Eigen::Vector3d p =
        inv * Eigen::Vector3d(n.x() * r.depth_m, n.y() * r.depth_m, r.depth_m);
    out[k] = {r.fx * p.x() / p.z() + r.cx, r.fy * p.y() / p.z() + r.cy};
  }
  return out;
}

}  // namespace

const char* toString(ServoMethod m) {
  switch (m) {
    case ServoMethod::kFuzzy:
      return "fuzzy";
    case ServoMethod::kFuzzyFixed:
      return "fuzzy_fixed";
    case ServoMethod::kIbvs:
      return "ibvs";
  }
  return "?";
}

const char* toString(Behaviour b) {
  switch (b) {
    case Behaviour::kApproach:
      return "approach";
    case Behaviour::kSurround:
      return "surround";
    case Behaviour::kConverged:
      return "converged";
  }
  return "?";
}

std::string ServoOptions::validate() const {
  if ((input_scale.array() <= 0.0).any()) return "input scales must be positive";
  if ((fine.array() <= 0.0).any()) return "fine thresholds must be positive";
  if (max_translation_m <= 0.0 || max_rotation_rad <= 0.0 || max_roll_rad <= 0.0) {
    return "step limits must be positive";
  }
  return {};
}

Eigen::Isometry3d rollAboutOpticalAxis(double roll_rad) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X;
}

Corners unrollCorners(const Corners& seen, double roll_rad, const ServoReference& k) {
  // A point's normalised image coordinates after the turn R_z(roll) are R_z(-roll) of those
  // before it: turn them back by +roll.
  const Eigen::Rotation2Dd back(roll_rad);
  Corners out;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d n = back * normalised(k, seen[i]);
    out[i] = {k.fx * n.x() + k.cx, k.fy * n.y() + k.cy};
  }
  return out;
}

Corners inOrderOf(const Corners& a, const Corners& b) {
  int best_shift = 0;
  double best = 1e300;
  for (int shift = 0; shift < 4; ++shift) {
    double d = 0.0;
    for (int i = 0; i < 4; ++i) d += (b[(i + shift) % 4] - a[i]).squaredNorm();
    if (d < best) best = d, best_shift = shift;
  }
  Corners out;
  for (int i = 0; i < 4; ++i) out[i] = b[(i + best_shift) % 4];
  return out;
}

double chooseDitherRoll(double face_angle_rad, double min_rad, double max_rad) {
  const double q = 0.25 * kPi;
  const auto off_grid = [&](double a) {
    const double m = std::fmod(std::abs(a), q);
    return std::min(m, q - m);
  };
  double best = min_rad, best_clear = -1.0;
  for (double r = min_rad; r <= max_rad + 1e-12; r += deg2rad(0.25)) {
    const double clear = std::min(off_grid(face_angle_rad - r), off_grid(face_angle_rad + r));
    if (clear > best_clear + 1e-9) best_clear = clear, best = r;
  }
  return best;
}

Eigen::Isometry3d displacement(const ServoStep& s) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const double a = s.rotation_C.norm();
  if (a > 1e-12) X.linear() = Eigen::AngleAxisd(a, s.rotation_C / a).toRotationMatrix();
  X.translation() = s.translation_C;
  return X;
}

Eigen::Isometry3d endEffectorDisplacement(const Eigen::Isometry3d& dX_C,
                                          const Eigen::Isometry3d& X_EC) {
  return X_EC * dX_C * X_EC.inverse();
}

VisualServo::VisualServo(const ServoOptions& options, const ServoReference& reference,
                         FeatureFn features)
    : o_(options), ref_(reference), features_(features) {
  if (const std::string e = o_.validate(); !e.empty()) {
    throw std::invalid_argument("VisualServo: " + e);
  }
  // Yaw and Pitch turn about the image axes along the reference quadrangle's two pairs of sides.
  const double th = ref_.features[5];
  axis_along_ = Eigen::Vector3d(std::cos(th), std::sin(th), 0.0);
  axis_across_ = Eigen::Vector3d(-std::sin(th), std::cos(th), 0.0);
  // Nominal plant gains: central differences on the reference face.
  const double dt = 1e-4, dr = 1e-4;
  for (int k = 0; k < kFeatures; ++k) {
    const auto motion = [&](double h) {
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      if (k < 3) {
        X.translation()[k] = h * dt;
      } else {
        // As step() turns the camera: about the face (the point of the optical axis at the
        // reference depth), not about the camera's own centre.
        const Eigen::Vector3d axis =
            k == 3 ? axis_along_ : (k == 4 ? axis_across_ : Eigen::Vector3d::UnitZ());
        X.linear() = Eigen::AngleAxisd(h * dr, axis).toRotationMatrix();
        const Eigen::Vector3d p(0.0, 0.0, ref_.depth_m);
        X.translation() = p - X.linear() * p;
      }
      return X;
    };
    const Vector6 fp = features_(moved(ref_, motion(1.0)), ref_.features[5]);
    const Vector6 fm = features_(moved(ref_, motion(-1.0)), ref_.features[5]);
    double d = fp[k] - fm[k];
    if (k == 5) d = wrapHalfTurn(d);
    gains_[k] = d / (2.0 * (k < 3 ? dt : dr));
    if (std::abs(gains_[k]) < 1e-9) {
      throw std::invalid_argument("VisualServo: feature " + std::to_string(k) +
                                  " does not change with its motion at the reference");
    }
  }
  for (int k = 0; k < kFeatures; ++k) {
    NeuralFuzzyOptions n;
    n.sets = o_.sets;
    n.input_scale = o_.input_scale[k];
    // The error is feature - reference; a motion u changes it by gain * u: e' = e + gain u, so
    // the controller's plant gain (e' = e - G u) is -gain.
    n.plant_gain = -gains_[k];
    n.initial_step = o_.initial_step;
    n.learning_rate = o_.learning_rate;
    n.max_output = k < 3 ? o_.max_translation_m : (k < 5 ? o_.max_rotation_rad : o_.max_roll_rad);
    n.dead_zone = o_.fine[k];
    nfc_.emplace_back(n);
    nfc_.back().setLearning(o_.method == ServoMethod::kFuzzy);
  }
}

Vector6 VisualServo::errorsOf(const std::array<Eigen::Vector2d, 4>& c) const {
  Vector6 e = features_(c, ref_.features[5]) - ref_.features;
  e[5] = wrapHalfTurn(e[5]);
  return e;
}

ServoStep VisualServo::step(const std::array<Eigen::Vector2d, 4>& corners_px) {
  ServoStep s;
  s.errors = errorsOf(corners_px);
  ++iterations_;
  // Each controller that moved last time learns from the error its motion left.
  for (int k = 0; k < kFeatures; ++k) {
    if (active_[k]) nfc_[k].learn(s.errors[k]);
  }
  active_.fill(false);
  if ((s.errors.cwiseAbs().array() < o_.fine.array()).all()) {
    behaviour_ = s.behaviour = Behaviour::kConverged;
    return s;
  }
  // Arbitration: Approach until the face is centred and at its size, then Surround (with Center
  // and Zoom kept on); back to Approach if the face drifts far off again.
  const double size_ref = ref_.features[2];
  const auto within = [&](double k) {
    return std::abs(s.errors[0]) < k * o_.approach_centre_px &&
           std::abs(s.errors[1]) < k * o_.approach_centre_px &&
           std::abs(s.errors[2]) < k * o_.approach_size_share * size_ref;
  };
  if (behaviour_ != Behaviour::kSurround && within(1.0)) behaviour_ = Behaviour::kSurround;
  if (behaviour_ == Behaviour::kSurround && !within(4.0)) behaviour_ = Behaviour::kApproach;
  if (behaviour_ == Behaviour::kConverged) behaviour_ = Behaviour::kSurround;
  s.behaviour = behaviour_;
  ++(behaviour_ == Behaviour::kApproach ? approach_ : surround_);
  // The face's depth as the nominal model estimates it from its size.
  const double size_now = std::max(1e-6, s.errors[2] + size_ref);
  const double Z = ref_.depth_m * size_ref / size_now;
  Eigen::Vector3d t = Eigen::Vector3d::Zero(), r = Eigen::Vector3d::Zero();
  if (o_.method == ServoMethod::kIbvs) {
    // All six degrees of freedom at once from the four corners (no behaviours).
    std::vector<Eigen::Vector2d> pts, ref;
    for (int k = 0; k < 4; ++k) {
      pts.push_back(normalised(ref_, corners_px[k]));
      ref.push_back(normalised(ref_, ref_.corners_px[k]));
    }
    const Twist V = ibvsTwist(pts, ref, std::vector<double>(4, Z), o_.ibvs_gain);
    t = V.v;
    r = V.w;
  } else {
    const bool surround = behaviour_ == Behaviour::kSurround;
    for (int k = 0; k < kFeatures; ++k) active_[k] = k < 3 || surround;
    const auto u = [&](int k) { return active_[k] ? nfc_[k].infer(s.errors[k]) : 0.0; };
    t = Eigen::Vector3d(u(0), u(1), u(2));
    r = u(3) * axis_along_ + u(4) * axis_across_ + u(5) * Eigen::Vector3d::UnitZ();
  }
  if (t.norm() > o_.max_translation_m) t *= o_.max_translation_m / t.norm();
  // The turn's part about axes in the image plane and its part about the optical axis are
  // limited apart.
  Eigen::Vector3d r_xy(r.x(), r.y(), 0.0);
  if (r_xy.norm() > o_.max_rotation_rad) r_xy *= o_.max_rotation_rad / r_xy.norm();
  r = Eigen::Vector3d(r_xy.x(), r_xy.y(), std::clamp(r.z(), -o_.max_roll_rad, o_.max_roll_rad));
  s.translation_C = t;
  s.rotation_C = r;
  if (o_.method != ServoMethod::kIbvs && r.norm() > 0.0) {
    // Yaw, Pitch and Roll turn the camera about the face (the point of the optical axis at its
    // estimated depth), so that they do not throw it out of the centre: t += p - R p.
    const Eigen::Vector3d p(0.0, 0.0, Z);
    s.translation_C += p - Eigen::AngleAxisd(r.norm(), r.normalized()) * p;
  }
  return s;
}

}  // namespace mmh::manipulation
