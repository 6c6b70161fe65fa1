// The look-and-move servo on exact geometry (no renderer): a tilted face, a camera whose true
// mounting is 5 deg and 2 cm off the nominal one the servo converts its motions with, an
// end-effector that moves exactly as commanded. The reference is the view from the target pose.
#include "mmh/manipulation/visual_servo.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/calib3d.hpp>

#include "mmh/perception/quadrangle.hpp"

namespace mmh::manipulation {
namespace {

Vector6 features(const std::array<Eigen::Vector2d, 4>& c, double hint = 0.0) {
  std::array<cv::Point2d, 4> p;
  for (int k = 0; k < 4; ++k) p[k] = {c[k].x(), c[k].y()};
  const auto f = perception::quadrangleFeatures(p, hint);
  Vector6 v;
  v << f.xg_px, f.yg_px, f.size_px, f.ratio_along, f.ratio_across, f.angle_rad;
  return v;
}

Eigen::Isometry3d pose(double x, double y, double z, double rx, double ry, double rz) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

struct Scene {
  double fx = 720, fy = 720, cx = 320, cy = 240;
  // The face: 6 x 4 cm, tilted 6 deg about its length, in W.
  Eigen::Isometry3d X_WF = pose(0.0, 0.0, 0.0, 0.105, 0.0, 0.2);
  Eigen::Isometry3d X_EC_nominal = pose(0, 0, 0.05, 0, 0, -1.5707963267948966);
  Eigen::Isometry3d X_EC_true =
      X_EC_nominal * pose(0.012, -0.010, 0.010, 0.05, -0.045, 0.04);  // 2 cm, ~5 deg
  std::array<Eigen::Vector2d, 4> see(const Eigen::Isometry3d& X_WE) const {
    const Eigen::Isometry3d X_CW = (X_WE * X_EC_true).inverse();
    const double hx = 0.03, hy = 0.02;
    const Eigen::Vector3d c[4] = {{-hx, -hy, 0}, {hx, -hy, 0}, {hx, hy, 0}, {-hx, hy, 0}};
    std::array<Eigen::Vector2d, 4> out;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d p = X_CW * (X_WF * c[k]);
      out[k] = {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy};
    }
    return out;
  }
};

/// The pose the reference was taught at: the end-effector above the face, its z down the face's
/// normal, 0.28 m off (the camera 0.23 m from the face).
Eigen::Isometry3d targetPose(const Scene& s) {
  return s.X_WF * pose(0, 0, 0.28, 3.141592653589793, 0, 0);
}

struct Outcome {
  bool converged = false;
  int iterations = 0;
  double position_error_m = 0, angle_error_rad = 0;
};

Outcome servo(ServoMethod method, double top_turn_rad = 0.07,
              double max_roll_rad = ServoOptions{}.max_roll_rad) {
  const Scene s;
  const Eigen::Isometry3d X_target = targetPose(s);
  ServoReference ref;
  ref.corners_px = s.see(X_target);
  ref.features = features(ref.corners_px);
  ref.depth_m = 0.23;  // nominal: the true one differs by the mounting error
  ref.fx = s.fx;
  ref.fy = s.fy;
  ref.cx = s.cx;
  ref.cy = s.cy;
  ServoOptions o;
  o.method = method;
  o.max_roll_rad = max_roll_rad;
  VisualServo vs(o, ref, &features);
  // The top location: 13 cm higher, 2 cm and 1.5 cm off, turned 4 deg, level (not along the
  // face's 6 deg tilt).
  Eigen::Isometry3d X = X_target * pose(0.02, -0.015, -0.13, -0.105, 0.0, top_turn_rad);
  Outcome out;
  for (int k = 0; k < 100; ++k) {
    const ServoStep st = vs.step(s.see(X));
    if (st.behaviour == Behaviour::kConverged) {
      out.converged = true;
      out.iterations = vs.iterations();
      break;
    }
    X = X * endEffectorDisplacement(displacement(st), s.X_EC_nominal);
  }
  // Catch moves the tool point 0.10 m on along the fingers (the tool point 0.20 m along z_E):
  // the error that matters is at the grasp, 2 cm below the face, not 0.28 m above it.
  const Eigen::Vector3d grasp(0, 0, 0.30);
  out.position_error_m = (X * grasp - X_target * grasp).norm();
  out.angle_error_rad = Eigen::AngleAxisd(X.linear().transpose() * X_target.linear()).angle();
  return out;
}

TEST(VisualServo, NominalGainsHaveTheSignsOfTheCameraModel) {
  const Scene s;
  ServoReference ref;
  ref.corners_px = s.see(targetPose(s));
  ref.features = features(ref.corners_px);
  ref.depth_m = 0.23;
  ref.fx = s.fx;
  ref.fy = s.fy;
  ServoOptions o;
  VisualServo vs(o, ref, &features);
  // Moving the camera right (+x_C) moves the image left: d xg / dx = -fx / Z.
  EXPECT_NEAR(vs.plantGains()[0], -s.fx / 0.23, 0.05 * s.fx / 0.23);
  EXPECT_NEAR(vs.plantGains()[1], -s.fy / 0.23, 0.05 * s.fy / 0.23);
  // Forward (+z_C) grows the face: d size / dz = size / Z.
  EXPECT_NEAR(vs.plantGains()[2], ref.features[2] / 0.23, 0.05 * ref.features[2] / 0.23);
  // Turning the camera about its axis by +a turns the image by -a.
  EXPECT_NEAR(vs.plantGains()[5], -1.0, 0.02);
}

TEST(VisualServo, FuzzyServoGraspsWithinTwoMillimetresAndADegreeWithAWrongHandEyePose) {
  const Outcome f = servo(ServoMethod::kFuzzy);
  EXPECT_TRUE(f.converged);
  EXPECT_LE(f.iterations, 60);
  EXPECT_LT(f.position_error_m, 0.002);
  EXPECT_LT(f.angle_error_rad, 3.141592653589793 / 180.0);
  RecordProperty("iterations", f.iterations);
  RecordProperty("position_error_mm", std::to_string(1e3 * f.position_error_m));
}

TEST(VisualServo, AFaceTurnedFarFromItsTaughtAngleIsTurnedBackFasterThanItIsTilted) {
  // The workpiece turned 80 deg on the station from where it was taught: Roll may turn 20 deg a
  // look (it cannot lose the face), Yaw and Pitch 5.
  const double turn = 80.0 * 3.141592653589793 / 180.0;
  const Outcome fast = servo(ServoMethod::kFuzzy, turn);
  const Outcome slow = servo(ServoMethod::kFuzzy, turn, 5.0 * 3.141592653589793 / 180.0);
  ASSERT_TRUE(fast.converged);
  ASSERT_TRUE(slow.converged);
  EXPECT_LT(fast.position_error_m, 0.002);
  EXPECT_LT(fast.angle_error_rad, 3.141592653589793 / 180.0);
  // 80 deg at 5 deg a look is 16 looks of Roll alone; at 20, four.
  EXPECT_GE(slow.iterations, 16);
  EXPECT_LE(fast.iterations, slow.iterations - 8);
  RecordProperty("iterations_roll_20", fast.iterations);
  RecordProperty("iterations_roll_5", slow.iterations);
}

TEST(VisualServo, BaselinesRunOnTheSameScene) {
  const Outcome fixed = servo(ServoMethod::kFuzzyFixed), ibvs = servo(ServoMethod::kIbvs);
  const Outcome f = servo(ServoMethod::kFuzzy);
  RecordProperty("fuzzy_fixed_iterations", fixed.converged ? fixed.iterations : -1);
  RecordProperty("ibvs_iterations", ibvs.converged ? ibvs.iterations : -1);
  std::printf("fuzzy %d (%.2f mm)  fixed %d (%.2f mm)  ibvs %d (%.2f mm)\n",
              f.converged ? f.iterations : -1, 1e3 * f.position_error_m,
              fixed.converged ? fixed.iterations : -1, 1e3 * fixed.position_error_m,
              ibvs.converged ? ibvs.iterations : -1, 1e3 * ibvs.position_error_m);
  EXPECT_TRUE(ibvs.converged);
  EXPECT_TRUE(fixed.converged);
  // Both end at the taught pose on exact geometry: the grasp point within 2 mm.
  EXPECT_LT(ibvs.position_error_m, 0.002);
  EXPECT_LT(fixed.position_error_m, 0.002);
}

TEST(VisualServo, UnrolledCornersOfATurnedCameraAreWhereTheUnturnedOneSeesThem) {
  // Truth from OpenCV: the same 3D corners projected by cv::projectPoints before and after the
  // camera turns by roll about its optical axis (the scene turns by -roll in the camera frame).
  ServoReference k;
  k.fx = 700.0, k.fy = 690.0, k.cx = 318.0, k.cy = 243.0;
  const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  const std::vector<cv::Point3d> P = {
      {-0.03, -0.02, 0.25}, {0.035, -0.018, 0.26}, {0.031, 0.024, 0.27}, {-0.028, 0.021, 0.255}};
  std::vector<cv::Point2d> before, after;
  cv::projectPoints(P, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, cv::noArray(), before);
  for (const double roll : {-0.035, 0.02, 0.3}) {
    cv::projectPoints(P, cv::Vec3d(0, 0, -roll), cv::Vec3d(0, 0, 0), K, cv::noArray(), after);
    Corners seen;
    for (int i = 0; i < 4; ++i) seen[i] = {after[i].x, after[i].y};
    const Corners back = unrollCorners(seen, roll, k);
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(back[i].x(), before[i].x, 1e-9) << roll;
      EXPECT_NEAR(back[i].y(), before[i].y, 1e-9) << roll;
    }
    // The displacement the arm is told is that turn: a point's coordinates in the new frame are
    // R_z(roll)^T of those in the old.
    const Eigen::Vector3d p_new =
        rollAboutOpticalAxis(roll).inverse() * Eigen::Vector3d(P[0].x, P[0].y, P[0].z);
    EXPECT_NEAR(k.fx * p_new.x() / p_new.z() + k.cx, after[0].x, 1e-9);
    EXPECT_NEAR(k.fy * p_new.y() / p_new.z() + k.cy, after[0].y, 1e-9);
  }
}

TEST(VisualServo, TheDitherKeepsBothViewsSidesOffThePixelGrid) {
  const auto deg = [](double d) { return d * 3.141592653589793 / 180.0; };
  const double lo = deg(3.0), hi = deg(9.0);
  // By hand, the views at a -/+ r, their sides' distance to the nearest multiple of 45 deg:
  // a = -89.9: r - 0.1 and r + 0.1, largest at the top of the range.
  EXPECT_NEAR(chooseDitherRoll(deg(-89.9), lo, hi), deg(9.0), 1e-9);
  // a = 10: 10 - r and 10 + r: the smallest turn.
  EXPECT_NEAR(chooseDitherRoll(deg(10.0), lo, hi), deg(3.0), 1e-9);
  // a = 20: 20 - r and 25 - r (20 + r past 22.5): the smallest turn.
  EXPECT_NEAR(chooseDitherRoll(deg(20.0), lo, hi), deg(3.0), 1e-9);
  // a = 40: 5 + r and |r - 5|: 4 deg clear at r = 9, 2 at r = 3.
  EXPECT_NEAR(chooseDitherRoll(deg(40.0), lo, hi), deg(9.0), 1e-9);
  // a = 3.5: |3.5 - r| and 3.5 + r: 5.5 deg at r = 9, 0.5 at r = 3.
  EXPECT_NEAR(chooseDitherRoll(deg(3.5), lo, hi), deg(9.0), 1e-9);
  // A single-valued range.
  EXPECT_NEAR(chooseDitherRoll(deg(1.0), deg(4.0), deg(4.0)), deg(4.0), 1e-9);
}

TEST(VisualServo, CornersOfOneFaceAreMatchedWhateverCornerTheyStartFrom) {
  const Corners a = {Eigen::Vector2d(100, 100), Eigen::Vector2d(100, 200),
                     Eigen::Vector2d(250, 200), Eigen::Vector2d(250, 100)};
  for (int shift = 0; shift < 4; ++shift) {
    Corners b;
    for (int i = 0; i < 4; ++i) b[i] = a[(i + shift) % 4] + Eigen::Vector2d(0.3, -0.2);
    const Corners m = inOrderOf(a, b);
    for (int i = 0; i < 4; ++i) EXPECT_LT((m[i] - a[i]).norm(), 0.5) << shift;
  }
}

}  // namespace
}  // namespace mmh::manipulation
