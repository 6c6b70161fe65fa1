#include "mmh/navigation/path_curve.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mmh/common/geometry.hpp"
#include "mmh/navigation/path_tracker.hpp"

namespace mmh::navigation {
namespace {

/// Knots every `spacing_m` of arc length on a circle of radius r about (0, r) (a left turn from
/// the origin heading +x), over `angle_rad`.
std::vector<PathKnot> arcKnots(double r, double spacing_m, double angle_rad) {
  std::vector<PathKnot> k;
  for (double s = 0.0; s <= r * angle_rad + 1e-9; s += spacing_m) {
    const double a = s / r;
    k.push_back({{r * std::sin(a), r - r * std::cos(a)}, a});
  }
  return k;
}

TEST(PathCurve, ArcHandleIsAThirdOfTheChordOnALineAndTheCircleApproximationOnAQuarter) {
  EXPECT_NEAR(arcHandle(0.9, 0.0), 0.3, 1e-12);
  // The classic quarter circle: handle 0.5523 R for R = 1 (chord sqrt 2).
  EXPECT_NEAR(arcHandle(std::sqrt(2.0), kPi / 2), 4.0 / 3.0 * (std::sqrt(2.0) - 1.0), 1e-12);
  EXPECT_NEAR(arcHandle(std::sqrt(2.0), -kPi / 2), arcHandle(std::sqrt(2.0), kPi / 2), 1e-12);
}

TEST(PathCurve, MarksOnAnArcSixtyCentimetresApartGiveTheArcWithinTwoMillimetres) {
  for (const double r : {0.8, 1.0, 1.5}) {
    const auto knots = arcKnots(r, 0.6, kPi);
    const PathCurve c(knots, 1.0, 1.0);
    double worst = 0.0;
    // (The curvature steps between the lines' and the arc's at the end knots.)
    for (double s = c.firstKnotS() + 0.01; s <= c.lastKnotS() - 0.01; s += 0.005) {
      const CurvePoint p = c.at(s);
      worst = std::max(worst, std::abs((p.p - Eigen::Vector2d(0.0, r)).norm() - r));
      // Between the knots the curvature is the circle's (within 2%) and turns left.
      EXPECT_NEAR(p.curvature_per_m, 1.0 / r, 0.02 / r) << "r " << r << " s " << s;
    }
    EXPECT_LE(worst, 0.002) << "radius " << r;
    EXPECT_LE(worst, 3e-4 * r) << "radius " << r;  // the Bezier circle's own error
  }
}

TEST(PathCurve, MarksOnALineGiveTheLineAndItsStraightExtensions) {
  std::vector<PathKnot> k;
  for (int i = 0; i < 4; ++i) k.push_back({{1.0 + 0.6 * i, 0.5}, 0.0});
  const PathCurve c(k, 2.0, 3.0);
  EXPECT_NEAR(c.firstKnotS(), 2.0, 0.011);
  EXPECT_NEAR(c.length(), 2.0 + 1.8 + 3.0, 1e-6);
  for (double s = 0.0; s <= c.length(); s += 0.05) {
    const CurvePoint p = c.at(s);
    EXPECT_NEAR(p.p.y(), 0.5, 1e-9);
    EXPECT_NEAR(p.p.x(), -1.0 + s, 1e-6);
    EXPECT_NEAR(p.curvature_per_m, 0.0, 1e-9);
  }
  // The offset of a point: positive left, as eq. (5).
  const CurveProjection left = c.project({2.0, 0.8});
  EXPECT_NEAR(left.d_m, 0.3, 1e-9);
  EXPECT_NEAR(left.at.p.x(), 2.0, 1e-6);
  EXPECT_NEAR(c.project({2.0, 0.2}).d_m, -0.3, 1e-9);
  // Beyond the last mark: the line ahead along its direction.
  EXPECT_NEAR(c.project({5.5, 0.45}).d_m, -0.05, 1e-9);
}

TEST(PathCurve, AProjectionSeeksNearItsHintSoAnotherBranchOfTheCurveIsNotTaken) {
  // A half circle of radius 1: its centre is as far from every point of it.
  std::vector<PathKnot> k = arcKnots(1.0, 0.5, kPi);
  const PathCurve c(k, 1.0, 1.0);
  // The point (0, 1) is the circle's centre: every arc point lies 1 m away. Near the start hint,
  // the projection stays on the first half.
  const CurveProjection p = c.project({0.0, 1.0}, c.firstKnotS() + 0.2, 0.5);
  EXPECT_LE(p.at.s_m, c.firstKnotS() + 0.7 + 1e-9);
  EXPECT_NEAR(std::abs(p.d_m), 1.0, 0.003);
  // Exact on the circle.
  const CurveProjection q = c.project({std::sin(1.0) * 1.1, 1.0 - std::cos(1.0) * 1.1});
  EXPECT_NEAR(q.d_m, -0.1, 0.002);  // outside the left turn: right of the path
  EXPECT_NEAR(q.at.theta_rad, 1.0, 0.01);
}

TEST(PathCurve, AProjectionFindsTheClosestPointOfEverySample) {
  // Independent truth: the closest of 4001 points along the window (a brute force, no pruning). The
  // projection skips far blocks of samples.
  std::vector<PathKnot> k = arcKnots(0.8, 0.4, 1.5 * kPi);
  const PathCurve c(k, 1.0, 1.0);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> x(-1.5, 2.5), y(-1.0, 2.5), hint(0.0, c.length());
  for (int n = 0; n < 300; ++n) {
    const Eigen::Vector2d p(x(rng), y(rng));
    const double s_hint = n % 2 ? hint(rng) : -1.0;
    const CurveProjection got = c.project(p, s_hint, 0.8);
    // The window ends on samples (1 cm apart): it covers the inner range and no more than the
    // outer one (the brute force's own step, 0.4-1.5 mm, overestimates a near point's distance
    // by up to 0.1 mm).
    const auto closest = [&](double margin_m) {
      const double s_lo = s_hint < 0 ? 0.0 : std::max(0.0, s_hint - 0.8 - margin_m);
      const double s_hi = s_hint < 0 ? c.length() : std::min(c.length(), s_hint + 0.8 + margin_m);
      double best = 1e9;
      for (int i = 0; i <= 4000; ++i) {
        best = std::min(best, (c.at(s_lo + (s_hi - s_lo) * i / 4000.0).p - p).norm());
      }
      return best;
    };
    const double d = (got.at.p - p).norm();
    EXPECT_LE(d, closest(-0.02) + 1e-5) << "point " << p.transpose() << " hint " << s_hint;
    EXPECT_GE(d, closest(0.02) - 1e-4) << "point " << p.transpose() << " hint " << s_hint;
  }
}

/// Pose at arc length s of a line of `line_m` from the origin along +x, then an arc of radius r
/// (left when r > 0, right when r < 0).
PathKnot lineThenArc(double s, double line_m, double r) {
  if (s <= line_m) return {{s, 0.0}, 0.0};
  const double a = (s - line_m) / r;
  return {{line_m + r * std::sin(a), r - r * std::cos(a)}, a};
}

/// Distance of p from that path (by dense sampling, 1 mm apart, up to s_max).
double offLineThenArc(const Eigen::Vector2d& p, double line_m, double r, double s_max) {
  double best = 1e9;
  for (double s = 0.0; s <= s_max; s += 0.001) {
    best = std::min(best, (lineThenArc(s, line_m, r).p - p).norm());
  }
  return best;
}

TEST(PathCurve, KnotCurvaturesComeFromTheSegmentThatIsAnArc) {
  // Marks every 0.9 m over a line that turns into a 0.8 m arc between the second and third.
  std::vector<PathKnot> k;
  for (int i = 0; i < 5; ++i) k.push_back(lineThenArc(0.9 * i, 1.2, 0.8));
  estimateCurvatures(&k);
  EXPECT_NEAR(k[0].curvature_per_m, 0.0, 1e-12);
  EXPECT_NEAR(k[1].curvature_per_m, 0.0, 1e-9);        // on the line before the bend
  EXPECT_NEAR(k[2].curvature_per_m, 1.0 / 0.8, 1e-9);  // inside the bend
  EXPECT_NEAR(k[3].curvature_per_m, 1.0 / 0.8, 1e-9);
  EXPECT_NEAR(k[4].curvature_per_m, 1.0 / 0.8, 1e-9);
}

TEST(PathCurve, ALineRunningIntoAnArcBetweenMarksIsFollowedCloserThanWithOneArcPerSegment) {
  // Where between two marks the line turns into the arc is not in the marks: a third and half way
  // between two knots. Bounds: the measured worst over these radii with about 10% margin.
  for (const double spacing : {0.6, 0.9}) {
    double worst_g2 = 0.0, worst_arcs = 0.0;
    for (const double where : {1.0 / 3.0, 0.5}) {
      const double line = 0.9 + where * spacing;
      for (const double r : {0.8, -1.0, 1.5}) {
        std::vector<PathKnot> k;
        for (int i = 0; i < 5; ++i) k.push_back(lineThenArc(spacing * i, line, r));
        std::vector<PathKnot> arcs_only = k;
        estimateCurvatures(&k);
        const PathCurve g2(k, 1.0, 1.0), arcs(arcs_only, 1.0, 1.0);
        for (double s = g2.firstKnotS(); s <= g2.lastKnotS(); s += 0.01) {
          worst_g2 = std::max(worst_g2, offLineThenArc(g2.at(s).p, line, r, 4 * spacing + 0.1));
        }
        for (double s = arcs.firstKnotS(); s <= arcs.lastKnotS(); s += 0.01) {
          worst_arcs =
              std::max(worst_arcs, offLineThenArc(arcs.at(s).p, line, r, 4 * spacing + 0.1));
        }
      }
    }
    std::printf("marks %.1f m apart: G2 %.2f mm, one arc per segment %.2f mm\n", spacing,
                1e3 * worst_g2, 1e3 * worst_arcs);
    EXPECT_LE(worst_g2, spacing < 0.7 ? 0.0015 : 0.011) << spacing;  // 1.2 and 10.1 mm measured
    EXPECT_LT(worst_g2, 0.8 * worst_arcs) << spacing;
  }
}

TEST(PathCurve, TheExitTowardsTheRingIsTheTangentFromTheRingToTheBend) {
  // A left bend of radius 1 about (0, 1) from the origin; a ring at (1, 3) is reached along
  // x = 1, leaving the circle at (1, 1) heading +y.
  const PathKnot a{{0.0, 0.0}, 0.0, 1.0};
  EXPECT_NEAR(exitDirection(a, {1.0, 3.0}), kPi / 2, 1e-9);
  // A right bend about (0, -1) to a ring at (1, -3): heading -y.
  const PathKnot b{{0.0, 0.0}, 0.0, -1.0};
  EXPECT_NEAR(exitDirection(b, {1.0, -3.0}), -kPi / 2, 1e-9);
  // Straight, or the ring inside the circle: the chord.
  const PathKnot c{{0.0, 0.0}, 0.0, 0.0};
  EXPECT_NEAR(exitDirection(c, {2.0, 0.1}), std::atan2(0.1, 2.0), 1e-12);
  EXPECT_NEAR(exitDirection(a, {0.5, 1.0}), std::atan2(1.0, 0.5), 1e-12);
}

TEST(CurveSpeedCap, LateralAccelerationLimitAtItsEdges) {
  // A line: no cap.
  EXPECT_TRUE(std::isinf(lateralAccelSpeed(0.0, 0.12)));
  // v^2 kappa = a exactly.
  EXPECT_NEAR(lateralAccelSpeed(1.0 / 0.8, 0.12), std::sqrt(0.12 * 0.8), 1e-12);
  EXPECT_NEAR(lateralAccelSpeed(-2.0, 0.5), 0.5, 1e-12);  // either turn
  // Along a curve: a straight metre from the first knot, then an arc of radius 1 m.
  std::vector<PathKnot> k = {{{0.0, 0.0}, 0.0}, {{1.0, 0.0}, 0.0}};
  for (const auto& a : arcKnots(1.0, 0.3, kPi / 2)) {
    if (a.p.x() > 0.0) k.push_back({a.p + Eigen::Vector2d(1.0, 0.0), a.theta_rad});
  }
  const PathCurve c(k, 1.0, 1.0);
  CurveSpeedOptions o;
  o.lateral_accel_mps2 = 0.1;
  o.decel_mps2 = 0.2;
  o.preview_m = 0.6;
  const double s_arc = c.firstKnotS() + 1.0;
  // On the arc: sqrt(a R).
  EXPECT_NEAR(curveSpeedCap(c, s_arc + 0.5, o), std::sqrt(0.1), 0.01);
  // Further back than the preview: no cap.
  EXPECT_TRUE(std::isinf(curveSpeedCap(c, s_arc - 0.8, o)));
  // 0.4 m before the arc: braking to sqrt(a R) within those 0.4 m (within the 2 cm preview step).
  EXPECT_NEAR(curveSpeedCap(c, s_arc - 0.4, o), std::sqrt(0.1 + 2 * 0.2 * 0.4), 0.02);
}

}  // namespace
}  // namespace mmh::navigation
