#include "mmh/navigation/path_tracker.hpp"

#include <gtest/gtest.h>

#include "mmh/common/geometry.hpp"

namespace mmh::navigation {
namespace {

/// The paper's ray model (most tests here are about it); curveOpts() for the curve.
PathTrackerOptions opts() {
  PathTrackerOptions o;
  o.model = PathModel::kRays;
  o.switch_lead_m = 0.0;
  return o;
}

PathTrackerOptions curveOpts() {
  PathTrackerOptions o;
  o.model = PathModel::kCurve;
  return o;
}

/// What the robot at X_OB sees of a strip lying at p_OK along theta_O.
MarkObservation stripSeenFrom(const Pose2& X_OB, Eigen::Vector2d p_OK, double theta_O) {
  MarkObservation m;
  m.type = MarkObservation::Type::kStrip;
  m.p_BK = X_OB.inverse().apply(p_OK);
  double a = wrapAngle(theta_O - X_OB.yaw);
  if (a > 0.5 * kPi) a -= kPi;
  if (a <= -0.5 * kPi) a += kPi;
  m.orientation_B_rad = a;
  return m;
}

TEST(PathTracker, Eq5LateralAndHeadingErrorAgainstTheMarksRay) {
  PathTracker f(opts());
  const Pose2 X_OB{0.0, 0.1, deg2rad(5)};
  f.observe(X_OB, {stripSeenFrom(X_OB, {1.0, 0.0}, 0.0)});
  const auto cmd = f.update(X_OB);
  ASSERT_TRUE(cmd.has_reference);
  EXPECT_NEAR(cmd.d_m, 0.1, 1e-9);  // left of the path: positive
  EXPECT_NEAR(cmd.theta_err_rad, deg2rad(5), 1e-9);
  EXPECT_LT(cmd.theta_steer_rad, 0.0);  // so turn right
  EXPECT_LT(cmd.omega_radps, 0.0);
  EXPECT_EQ(cmd.status, TrackStatus::kTracking);
  // The ray is kept in odometry frame: with no mark in view the error follows the motion.
  const auto cmd2 = f.update({0.5, -0.05, 0.0});
  EXPECT_NEAR(cmd2.d_m, -0.05, 1e-9);
  EXPECT_NEAR(cmd2.theta_err_rad, 0.0, 1e-9);
}

TEST(PathTracker, DirectionOfAStripAcrossTheHeadingPointsAwayFromTheRobot) {
  PathTracker f(opts());
  const Pose2 X_OB{0, 0, 0};
  f.observe(X_OB, {stripSeenFrom(X_OB, {1.2, 0.5}, deg2rad(90))});
  ASSERT_EQ(f.rays().size(), 1u);
  EXPECT_NEAR(f.rays()[0].theta_O_rad, deg2rad(90), 1e-9);
  PathTracker g(opts());
  g.observe(X_OB, {stripSeenFrom(X_OB, {1.2, -0.5}, deg2rad(90))});
  EXPECT_NEAR(g.rays()[0].theta_O_rad, deg2rad(-90), 1e-9);
}

TEST(PathTracker, RepeatedSightingsMergeAndCornersSwitchAtTheRaysCrossing) {
  PathTracker f(opts());
  Pose2 X{0, 0, 0};
  // Two sightings of the first mark, one of a mark at 45 deg whose line crosses y = 0 at x = 1.5.
  f.observe(X, {stripSeenFrom(X, {0.8, 0.0}, 0.0), stripSeenFrom(X, {1.7, 0.2}, deg2rad(45))});
  f.observe(X, {stripSeenFrom(X, {0.81, 0.0}, 0.0)});
  ASSERT_EQ(f.rays().size(), 2u);
  EXPECT_EQ(f.rays()[0].observations, 2);
  // Weighted by 1 / range^2, the older sighting faded by 0.9.
  const double w1 = 0.9 / (0.8 * 0.8), w2 = 1.0 / (0.81 * 0.81);
  EXPECT_NEAR(f.rays()[0].p_OK.x(), (w1 * 0.8 + w2 * 0.81) / (w1 + w2), 1e-9);
  f.update({1.45, 0, 0});
  EXPECT_EQ(f.activeRay(), &f.rays()[0]);
  const auto cmd = f.update({1.51, 0, 0});
  EXPECT_EQ(f.activeRay(), &f.rays()[1]);
  EXPECT_NEAR(cmd.theta_err_rad, deg2rad(-45), 1e-9);
}

TEST(PathTracker, NearSightingsOutweighFarOnes) {
  PathTracker f(opts());
  const Pose2 X{0, 0, 0};
  f.observe(X, {stripSeenFrom(X, {2.0, 0.02}, 0.0)});                     // far: 2 cm off
  f.observe({1.0, 0, 0}, {stripSeenFrom({1.0, 0, 0}, {2.0, 0.0}, 0.0)});  // near: exact
  const double w_far = 0.9 / 4.0, w_near = 1.0;
  EXPECT_NEAR(f.rays()[0].p_OK.y(), 0.02 * w_far / (w_far + w_near), 1e-6);
}

TEST(PathTracker, AMarkSeenLateGoesBetweenTheMarksItLiesBetween) {
  PathTracker f(opts());
  const Pose2 X{0, 0, 0};
  f.observe(X, {stripSeenFrom(X, {1.0, 0.0}, 0.0)});
  f.observe(X, {stripSeenFrom(X, {2.2, 0.0}, 0.0)});
  f.observe(X, {stripSeenFrom(X, {1.6, 0.0}, 0.0)});
  ASSERT_EQ(f.rays().size(), 3u);
  EXPECT_NEAR(f.rays()[1].p_OK.x(), 1.6, 1e-9);
  EXPECT_NEAR(f.rays()[2].p_OK.x(), 2.2, 1e-9);
}

TEST(PathTracker, OnACurveTheOffsetIsFromTheCurveAndItsTurnRateIsFedForward) {
  // Marks on a left arc of radius 1 m about (0, 1), seen from the start.
  PathTracker f(curveOpts());
  const Pose2 X0{0, 0, 0};
  std::vector<MarkObservation> seen;
  for (int i = 0; i < 4; ++i) {
    const double a = 0.4 * i;
    seen.push_back(stripSeenFrom(X0, {std::sin(a), 1.0 - std::cos(a)}, a));
  }
  f.observe(X0, seen);
  ASSERT_EQ(f.rays().size(), 4u);
  // On the arc, 2 cm outside it (right of the path), heading along the tangent.
  const double a = 0.6, r = 1.02;
  const TrackCommand cmd = f.update({r * std::sin(a), 1.0 - r * std::cos(a), a});
  ASSERT_EQ(cmd.status, TrackStatus::kTracking);
  EXPECT_NEAR(cmd.d_m, -0.02, 1e-3);
  EXPECT_NEAR(cmd.theta_err_rad, 0.0, 0.01);
  EXPECT_NEAR(cmd.curvature_per_m, 1.0, 0.03);
  // The speed is capped by the lateral acceleration, the turn is v / R plus the correction.
  const auto& o = curveOpts();
  EXPECT_NEAR(cmd.v_mps, std::sqrt(o.curve_speed.lateral_accel_mps2), 0.02);
  const double correction = turnRate(cmd.theta_steer_rad, o.steering);
  EXPECT_GT(correction, 0.0);  // right of the path: turn left
  EXPECT_NEAR(cmd.omega_radps, correction + cmd.v_mps * cmd.curvature_per_m, 1e-9);
}

TEST(PathTracker, SearchesThenGivesUpWhenNoMarkIsSeen) {
  auto o = opts();
  o.lost_distance_m = 1.0;
  PathTracker f(o);
  auto cmd = f.update({0, 0, 0});
  EXPECT_EQ(cmd.status, TrackStatus::kSearching);
  EXPECT_NEAR(cmd.v_mps, o.search_speed_mps, 1e-12);
  f.markSeen();  // a ring on the way proves the path goes on
  cmd = f.update({0.8, 0, 0});
  EXPECT_EQ(cmd.status, TrackStatus::kSearching);
  f.markSeen();
  cmd = f.update({1.6, 0, 0});
  EXPECT_EQ(cmd.status, TrackStatus::kSearching);
  cmd = f.update({2.7, 0, 0});
  EXPECT_EQ(cmd.status, TrackStatus::kLost);
  EXPECT_EQ(cmd.v_mps, 0.0);
}

}  // namespace
}  // namespace mmh::navigation
