#include "mmh/navigation/path_tracker.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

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

TEST(PathTracker, AMarkSeenBehindTheOnlyOneSoFarGoesBeforeIt) {
  // The nearer strip hidden at first (by the fingers): the one 0.3 m into a right arc of 1.5 m
  // radius is seen first, the straight one before the arc next. The path runs through the
  // straight one first, then the one on the arc, then on round the arc (curve_right_r15's seed 1
  // followed the order arc, arc, line and drove straight past the curve).
  PathTracker f(curveOpts());
  const Pose2 X{0, 0, 0};
  const auto onArc = [](double s) {
    const double a = s / 1.5;
    return std::make_pair(Eigen::Vector2d(1.6 + 1.5 * std::sin(a), -1.5 * (1.0 - std::cos(a))), -a);
  };
  const auto [p1, a1] = onArc(0.3);
  f.observe(X, {stripSeenFrom(X, p1, a1)});
  f.observe(X, {stripSeenFrom(X, {1.0, 0.0}, 0.0)});
  const auto [p2, a2] = onArc(1.2);
  f.observe(X, {stripSeenFrom(X, p2, a2)});
  ASSERT_EQ(f.rays().size(), 3u);
  EXPECT_NEAR(f.rays()[0].p_OK.x(), 1.0, 1e-9);
  EXPECT_NEAR(f.rays()[1].p_OK.x(), p1.x(), 1e-9);
  EXPECT_NEAR(f.rays()[2].p_OK.x(), p2.x(), 1e-9);
  // Between the straight strip and the arc's start, and on the arc between its strips: on the
  // designated path, the tracker's offset is within a centimetre and a half of none, and on the
  // arc the curve turns right.
  double worst = 0.0;
  for (double x = 1.0; x < 1.6; x += 0.05)
    worst = std::max(worst, std::abs(f.update({x, 0, 0}).d_m));
  TrackCommand cmd;
  for (double s = 0.0; s <= 0.75; s += 0.05) {
    const auto [p, a] = onArc(s);
    cmd = f.update({p.x(), p.y(), a});
    worst = std::max(worst, std::abs(cmd.d_m));
  }
  EXPECT_LT(worst, 0.015);
  EXPECT_LT(cmd.curvature_per_m, -0.2);
}

TEST(PathTracker, AStripSeenFarAlongABendTakesItsDirectionFromTheStripBeforeIt) {
  // Marks on a right arc of radius 0.8 m about (0, -0.8) turning by 109 deg, all seen from the
  // start: the last strip's axis lies 109 deg from the heading, and the end of it nearer the
  // heading (+71 deg) runs back along the arc. Its direction of travel is the end that turns
  // least from the strip before it (-109 deg); taken the other way, the curve ran back on itself
  // there (the fault campaign's curve_right_r15 seed 4: the robot turned about before the ring).
  PathTracker f(curveOpts());
  const Pose2 X0{0, 0, 0};
  const double r = 0.8;
  const auto onArc = [&](double a) {
    return Eigen::Vector2d(r * std::sin(a), -r + r * std::cos(a));
  };
  const std::vector<double> angles = {0.0, 0.5, 1.0, 1.5, 1.9};
  std::vector<MarkObservation> seen;
  for (const double a : angles) seen.push_back(stripSeenFrom(X0, onArc(a), -a));
  f.observe(X0, seen);
  ASSERT_EQ(f.rays().size(), angles.size());
  for (std::size_t i = 0; i < angles.size(); ++i) {
    EXPECT_NEAR(wrapAngle(f.rays()[i].theta_O_rad + angles[i]), 0.0, 1e-9) << "strip " << i;
  }
  // On the arc between the last two strips, heading along it: on the path, no heading error.
  const double a = 1.7;
  const TrackCommand cmd = f.update({onArc(a).x(), onArc(a).y(), -a});
  ASSERT_EQ(cmd.status, TrackStatus::kTracking);
  EXPECT_NEAR(cmd.d_m, 0.0, 0.01);
  EXPECT_NEAR(cmd.theta_err_rad, 0.0, deg2rad(5.0));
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

TEST(PathTrackerJunction, ARingJustPastACornerIsMetAlongTheLineLeavingTheCorner) {
  // The loop site's junction: the way in is a 90 deg corner of r 0.8 (strips at 22.5, 45 and
  // 67.5 deg of it, centre (0, 0.8)), the corner ends at (0.8, 0.8) heading 90 deg and the ring
  // lies 0.6 m on. Straight on: strips at y = 2.25 and 2.85; right: 45 deg at the split (0.8,
  // 1.8). The way in at the ring is the corner's exit (90 deg), not the last strip's 67.5 deg:
  // taken from it, the straight branch's strips (at 90 deg) would be 22.5 deg to the left, past
  // the 20 deg split, and ignored.
  PathTracker f(curveOpts());
  const Pose2 X_OB{0.0, 0.0, 0.0};
  std::vector<MarkObservation> corner;
  for (const double phi : {22.5, 45.0, 67.5}) {
    const double a = deg2rad(phi);
    corner.push_back(stripSeenFrom(X_OB, {0.8 * std::sin(a), 0.8 * (1 - std::cos(a))}, a));
  }
  f.observe(X_OB, corner);
  f.update(X_OB);
  f.takeBranch({0.8, 1.4}, Turn::kStraight, deg2rad(20));
  const Eigen::Vector2d right(std::cos(deg2rad(45)), std::sin(deg2rad(45)));
  f.observe(X_OB,
            {stripSeenFrom(X_OB, {0.8, 2.25}, kPi / 2), stripSeenFrom(X_OB, {0.8, 2.85}, kPi / 2),
             stripSeenFrom(X_OB, Eigen::Vector2d(0.8, 1.8) + 0.45 * right, deg2rad(45))});
  f.update(X_OB);
  ASSERT_EQ(f.rays().size(), 5u);
  EXPECT_NEAR(f.rays()[4].p_OK.y(), 2.85, 1e-9);
  ASSERT_EQ(f.ignored().size(), 1u);
  EXPECT_NEAR(f.ignored()[0].theta_O_rad, deg2rad(45), 1e-9);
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

/// Distance of p from a tape laid as a polyline.
double fromPolyline(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& tape) {
  double best = 1e9;
  for (std::size_t i = 0; i + 1 < tape.size(); ++i) {
    const Eigen::Vector2d ab = tape[i + 1] - tape[i];
    const double t = std::clamp((p - tape[i]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (p - (tape[i] + t * ab)).norm());
  }
  return best;
}

/// The worst distance from the tape of the tracker's curve between two points on it.
double worstFromTape(const PathCurve& c, const Eigen::Vector2d& from, const Eigen::Vector2d& to,
                     const std::vector<Eigen::Vector2d>& tape) {
  double worst = 0.0;
  for (double s = c.project(from).at.s_m; s < c.project(to).at.s_m; s += 0.005) {
    worst = std::max(worst, fromPolyline(c.at(s).p, tape));
  }
  return worst;
}

TEST(PathTrackerMerge, AStripOfALineMergingFromTheSideIsNotFollowed) {
  // The way on along x (strips every 0.6 m); a line comes in from the right at 45 deg and joins
  // it at (2.6, 0): its last strip lies 0.45 m before the join along its line, pointing onto the
  // way on (as the loop site's spur, seen while passing it on the loop). A line of strips runs
  // parallel 0.7 m to the left. All of it in view of a robot at the origin.
  const Eigen::Vector2d u(std::cos(deg2rad(45)), std::sin(deg2rad(45)));
  const Pose2 X_OB{0.0, 0.0, 0.0};
  std::vector<MarkObservation> m;
  for (const double x : {0.6, 1.2, 1.8, 2.4, 3.0}) m.push_back(stripSeenFrom(X_OB, {x, 0}, 0));
  m.push_back(stripSeenFrom(X_OB, Eigen::Vector2d(2.6, 0.0) - 0.45 * u, deg2rad(45)));
  for (const double x : {1.3, 1.9, 2.5}) m.push_back(stripSeenFrom(X_OB, {x, 0.7}, 0));
  PathTracker f(curveOpts());
  f.observe(X_OB, m);
  f.update(X_OB);
  ASSERT_EQ(f.rays().size(), 5u);
  for (const PathRay& r : f.rays()) EXPECT_NEAR(r.p_OK.y(), 0.0, 1e-9);
  EXPECT_EQ(f.ignored().size(), 4u);
  const PathCurve& c = f.curve();
  for (double s = c.project({0.6, 0.0}).at.s_m; s < c.project({3.0, 0.0}).at.s_m; s += 0.01) {
    EXPECT_NEAR(c.at(s).p.y(), 0.0, 1e-6);
  }
}

TEST(PathTrackerMerge, ContinuesSmoothlyTakesArcsAndLinesAndRefusesStripsOffTheirFan) {
  const auto ray = [](double x, double y, double theta_deg) {
    PathRay r;
    r.p_OK = {x, y};
    r.theta_O_rad = deg2rad(theta_deg);
    return r;
  };
  const PathRay a = ray(0.0, 0.0, 0.0);
  // On a circle of r 0.8 through a, 22.5 and 64 deg on (hand: (r sin phi, r (1 - cos phi))).
  EXPECT_TRUE(continuesSmoothly(a, ray(0.306, 0.061, 22.5)));
  EXPECT_TRUE(continuesSmoothly(a, ray(0.719, 0.449, 64.0)));
  EXPECT_TRUE(continuesSmoothly(a, ray(0.6, 0.0, 0.0)));  // a line
  // A line, then a 45 deg arc of r 0.8: the chord (0.6 + 0.566, 0.234) runs at 11.3 deg.
  EXPECT_TRUE(continuesSmoothly(a, ray(1.166, 0.234, 45.0)));
  // Parallel, 0.7 m to the side, 1.2 m on: the chord at 30 deg, outside [-15, 15] deg.
  EXPECT_FALSE(continuesSmoothly(a, ray(1.2, 0.7, 0.0)));
  // Turning left but lying to the right (a line merging onto the path): chord -33 deg.
  EXPECT_FALSE(continuesSmoothly(a, ray(0.482, -0.318, 45.0)));
  // Within 5 cm across the fan's edge: a short chord's noise.
  EXPECT_TRUE(continuesSmoothly(a, ray(0.3, -0.12, 0.0)));
}

TEST(PathTrackerMerge, MergingTheWayOnKinksOntoTheLineItJoinsAndKeepsToTheTape) {
  // The way on runs at -45 deg and joins a line along x at J = (2, 0) (the loop site's spur
  // running into the loop): its strips 1.05 and 0.45 m before J, the joined line's strips at
  // x = 1.4 (beside the way on, before J) and 2.5, 3.1 (after it). The tape as laid: the way on
  // to J, then along x.
  const Eigen::Vector2d u(std::cos(deg2rad(-45)), std::sin(deg2rad(-45)));
  const Eigen::Vector2d J(2.0, 0.0), p1 = J - 1.05 * u, p2 = J - 0.45 * u;
  const Pose2 X_OB{p1.x() - 0.5 * u.x(), p1.y() - 0.5 * u.y(), deg2rad(-45)};
  std::vector<MarkObservation> m = {stripSeenFrom(X_OB, p1, deg2rad(-45)),
                                    stripSeenFrom(X_OB, p2, deg2rad(-45))};
  for (const double x : {1.4, 2.5, 3.1}) m.push_back(stripSeenFrom(X_OB, {x, 0.0}, 0.0));
  const std::vector<Eigen::Vector2d> tape = {p1, J, {3.1, 0.0}};
  for (const bool merging : {true, false}) {
    PathTracker f(curveOpts());
    f.setMerging(merging);
    f.observe(X_OB, m);
    f.update(X_OB);
    // Followed: the way on and the joined line after J; the strip beside the way on is not.
    ASSERT_EQ(f.rays().size(), 4u);
    ASSERT_EQ(f.ignored().size(), 1u);
    EXPECT_NEAR(f.ignored()[0].p_OK.x(), 1.4, 1e-9);
    const double worst = worstFromTape(f.curve(), p1, {3.1, 0.0}, tape);
    if (merging) {
      // The join at the lines' crossing, the kink rounded by the corner's arc (hand, as at a
      // junction: r = 0.05 / tan(22.5 deg), its middle 9.9 mm inside the corner).
      ASSERT_TRUE(f.rays()[2].join_before);
      EXPECT_NEAR((f.rays()[2].join_before->p - J).norm(), 0.0, 1e-9);
      EXPECT_LT(worst, 0.0105);
    } else {
      // Not told it merges: a smooth curve from the way on into the line, cutting the kink.
      EXPECT_FALSE(f.rays()[2].join_before);
      EXPECT_GT(worst, 0.02);
    }
  }
}

TEST(PathTrackerMerge, AKinkBetweenUnevenlySpacedStripsIsTurnedWhereTheirLinesCross) {
  // Strips along x at 0.4 and 1.0, the tape kinking right by 45 deg at K = (1.9, 0), strips
  // 0.45 and 1.05 m past K along the new line (0.9 against 0.45 m to the crossing: no arc is
  // tangent to both lines there).
  const Eigen::Vector2d u(std::cos(deg2rad(-45)), std::sin(deg2rad(-45)));
  const Eigen::Vector2d K(1.9, 0.0);
  const Pose2 X_OB{0.0, 0.0, 0.0};
  PathTracker f(curveOpts());
  f.observe(X_OB, {stripSeenFrom(X_OB, {0.4, 0.0}, 0.0), stripSeenFrom(X_OB, {1.0, 0.0}, 0.0),
                   stripSeenFrom(X_OB, K + 0.45 * u, deg2rad(-45)),
                   stripSeenFrom(X_OB, K + 1.05 * u, deg2rad(-45))});
  f.update(X_OB);
  ASSERT_EQ(f.rays().size(), 4u);
  const double worst =
      worstFromTape(f.curve(), {0.4, 0.0}, K + 1.05 * u, {{0.4, 0.0}, K, K + 1.05 * u});
  EXPECT_LT(worst, 0.0105);
  EXPECT_GT(worst, 0.005);  // rounded, not a point
}

}  // namespace
}  // namespace mmh::navigation
