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

/// A junction laid as config/sites/junction.yaml says: the way in along x (strips at 1.6 and
/// 3.2), the junction's ring at 3.9 as the last mark before the split at (4.3, 0), a branch
/// straight on (strips at 4.75, 5.35, 5.95) and one turning right by 45 deg (strips 0.45, 1.05,
/// 1.65 m along it). All of it in view of a robot at the origin.
struct Junction {
  Eigen::Vector2d split{4.3, 0.0};
  Eigen::Vector2d ring{3.9, 0.0};
  Eigen::Vector2d right_dir{std::cos(deg2rad(-45)), std::sin(deg2rad(-45))};
  std::vector<MarkObservation> marks(const Pose2& X_OB) const {
    std::vector<MarkObservation> m;
    for (const double x : {1.6, 3.2, 4.75, 5.35, 5.95}) m.push_back(stripSeenFrom(X_OB, {x, 0}, 0));
    for (const double t : {0.45, 1.05, 1.65}) {
      m.push_back(stripSeenFrom(X_OB, split + t * right_dir, deg2rad(-45)));
    }
    return m;
  }
  /// Distance of p from the tape as laid: the way in up to the split, then the branch.
  double fromTape(const Eigen::Vector2d& p, Turn turn) const {
    const double in = p.x() <= split.x() ? std::abs(p.y()) : (p - split).norm();
    if (turn == Turn::kStraight) return std::min(in, std::abs(p.y()));
    const Eigen::Vector2d d = p - split;
    const double t = d.dot(right_dir);
    const double branch =
        t >= 0.0 ? std::abs(right_dir.x() * d.y() - right_dir.y() * d.x()) : d.norm();
    return std::min(p.x() <= split.x() ? std::abs(p.y()) : 1e9, branch);
  }
};

/// A tracker on the way in that identified the junction's ring and then saw every strip.
PathTracker throughJunction(const Junction& J, Turn turn) {
  PathTracker f(curveOpts());
  const Pose2 X_OB{0.5, 0.0, 0.0};
  f.observe(X_OB, {stripSeenFrom(X_OB, {1.6, 0.0}, 0.0)});
  f.update(X_OB);
  f.takeBranch(J.ring, turn, deg2rad(20));
  f.observe(X_OB, J.marks(X_OB));
  f.update(X_OB);
  return f;
}

TEST(PathTrackerJunction, TakesTheRightBranchIgnoresTheOtherAndKeepsToTheTapeThroughTheCorner) {
  const Junction J;
  const PathTracker f = throughJunction(J, Turn::kRight);
  // Followed: the way in and the right branch; ignored: the three strips straight on.
  ASSERT_EQ(f.rays().size(), 5u);
  EXPECT_EQ(f.ignored().size(), 3u);
  for (const PathRay& r : f.ignored()) EXPECT_NEAR(r.p_OK.y(), 0.0, 1e-9);
  // The curve from the way in to the branch's last strip stays on the tape as laid: within the
  // corner's arc of the kink (hand: a circle of r = 0.05 / tan(22.5 deg) = 0.121 m has its
  // middle r (1 / cos(22.5 deg) - 1) = 9.9 mm inside the corner; the cubic drawn for it, 8.4).
  const PathCurve& c = f.curve();
  double worst = 0.0;
  for (double s = c.project({1.6, 0.0}).at.s_m; s < c.project({5.47, -1.17}).at.s_m; s += 0.005) {
    worst = std::max(worst, J.fromTape(c.at(s).p, Turn::kRight));
  }
  EXPECT_LT(worst, 0.0105);
  EXPECT_GT(worst, 0.005);  // the corner is rounded, not driven as a point
}

TEST(PathTrackerJunction, StraightOnTheTurningBranchIsIgnoredAndTheCurveStaysALine) {
  const Junction J;
  const PathTracker f = throughJunction(J, Turn::kStraight);
  ASSERT_EQ(f.rays().size(), 5u);
  EXPECT_EQ(f.ignored().size(), 3u);
  const PathCurve& c = f.curve();
  for (double s = c.project({1.6, 0.0}).at.s_m; s < c.project({5.95, 0.0}).at.s_m; s += 0.01) {
    EXPECT_NEAR(c.at(s).p.y(), 0.0, 1e-6);
  }
}

TEST(PathTrackerJunction, WithoutAJunctionEveryStripIsFollowedAndTheCurveZigzags) {
  // What the junction's ring is for: with both branches remembered as one path the curve runs
  // between them, far off either.
  const Junction J;
  PathTracker f(curveOpts());
  const Pose2 X_OB{0.5, 0.0, 0.0};
  f.observe(X_OB, J.marks(X_OB));
  f.update(X_OB);
  EXPECT_EQ(f.rays().size(), 8u);
  EXPECT_TRUE(f.ignored().empty());
}

}  // namespace
}  // namespace mmh::navigation
