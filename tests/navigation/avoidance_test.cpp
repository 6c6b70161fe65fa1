// The vision VFH's decisions against hand geometry: when the path is blocked, and the detours.
#include "mmh/navigation/avoidance.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "mmh/common/geometry.hpp"

namespace mmh::navigation {
namespace {

AvoidanceOptions options() {
  AvoidanceOptions o;
  o.poh.sectors = 72;
  o.poh.window_m = 3.0;
  o.poh.robot_radius_m = 0.30;
  o.poh.safety_m = 0.05;
  o.robot_half_width_m = 0.30;
  o.corridor_margin_m = 0.02;
  o.corridor_half_width_m = 0.32;
  o.look_ahead_m = 1.6;
  o.detour_clearance_m = 0.10;
  o.max_detour_offset_m = 1.2;
  o.max_curvature_1pm = 4.0;
  o.rejoin_after_m = 1.0;
  return o;
}

/// A straight path along x through marks 0.6 m apart (frame O).
PathCurve straightPath() {
  std::vector<PathKnot> k;
  for (int i = 0; i < 10; ++i) k.push_back({{0.6 * i, 0.0}, 0.0});
  return PathCurve(k, 0.5, 2.0);
}

/// Cell centres (5 cm) filling a rectangle.
std::vector<Eigen::Vector2d> block(double x0, double x1, double y0, double y1) {
  std::vector<Eigen::Vector2d> c;
  for (double x = x0 + 0.025; x < x1; x += 0.05) {
    for (double y = y0 + 0.025; y < y1; y += 0.05) c.push_back({x, y});
  }
  return c;
}

TEST(CorridorBlockage, ACellInTheRobotsLaneBlocksOneBesideItDoesNot) {
  const PathCurve path = straightPath();
  const AvoidanceOptions o = options();
  const double s0 = path.project({1.0, 0.0}).at.s_m;  // the robot at x = 1
  // 0.31 m beside the centreline: within half the width (0.30) + the margin (0.02).
  const Blockage in = corridorBlockage(path, s0, {{2.0, 0.31}}, o);
  EXPECT_TRUE(in.blocked);
  EXPECT_NEAR(in.s_first_m - s0, 1.0, 0.01);
  EXPECT_NEAR(in.d_min_m, 0.31, 1e-3);
  // 0.34 m beside: the robot passes it (the paper's second chair).
  EXPECT_FALSE(corridorBlockage(path, s0, {{2.0, -0.34}}, o).blocked);
  // Beyond the look-ahead, behind the robot, or past the goal's stop point: no blockage.
  EXPECT_FALSE(corridorBlockage(path, s0, {{2.7, 0.0}}, o).blocked);
  EXPECT_FALSE(corridorBlockage(path, s0, {{0.8, 0.0}}, o).blocked);
  EXPECT_FALSE(corridorBlockage(path, s0, {{2.0, 0.0}}, o, s0 + 0.8).blocked);
}

TEST(Detours, LeaveAlongTheHeadingPassAtTheClearanceAndRejoinAlongThePath) {
  const PathCurve path = straightPath();
  const AvoidanceOptions o = options();
  const Pose2 X_OB{1.0, 0.0, 0.0};
  const auto cells_O = block(2.4, 2.8, -0.15, 0.25);  // a box on the path, more of it left
  const double s0 = path.project({1.0, 0.0}).at.s_m;
  const Blockage b = corridorBlockage(path, s0, cells_O, o);
  ASSERT_TRUE(b.blocked);
  EXPECT_NEAR(b.d_min_m, -0.125, 1e-6);
  EXPECT_NEAR(b.d_max_m, 0.225, 1e-6);
  const std::vector<double> free_B = polarFreeDistance(cells_O, 0.05, o.poh);  // B == O here
  SchmittHistogram schmitt;
  schmitt.update(free_B, 0.7, 0.5);
  const auto detours = planDetours(path, X_OB, b, free_B, schmitt.open(), std::nullopt, o);
  ASSERT_EQ(detours.size(), 2u);  // one per side
  for (const Detour& d : detours) {
    const CurvePoint start = d.curve.at(d.s_start_m), end = d.curve.at(d.s_rejoin_m);
    EXPECT_LT((start.p - Eigen::Vector2d(1.0, 0.0)).norm(), 1e-4);  // sampled every 1 cm
    EXPECT_NEAR(start.theta_rad, 0.0, 0.005);                       // the robot's heading
    EXPECT_NEAR(end.p.y(), 0.0, 1e-4);                              // on the path ...
    EXPECT_NEAR(end.theta_rad, 0.0, 0.005);                         // ... along it
    EXPECT_GE(end.p.x(), 2.8 + o.rejoin_after_m - 0.05);
    EXPECT_LE(d.curve.maxCurvature(d.s_start_m, d.s_rejoin_m), o.max_curvature_1pm);
    // Beside the box the robot's side keeps the clearance from every cell centre.
    const bool left = d.curve.at(0.5 * (d.s_start_m + d.s_rejoin_m)).p.y() > 0.0;
    for (double s = d.s_start_m; s <= d.s_rejoin_m; s += 0.01) {
      const Eigen::Vector2d p = d.curve.at(s).p;
      if (p.x() < 2.4 || p.x() > 2.8) continue;
      const double gap = left ? p.y() - 0.225 : -0.125 - p.y();
      EXPECT_GE(gap, o.robot_half_width_m + o.detour_clearance_m - 1e-3) << "s=" << s;
    }
  }
  // The right side passes closer to the path (0.125 m of box there, 0.225 m on the left), but
  // the cost is VFH+'s on directions: both are offered, cheapest first, each once.
  const double y0 = detours[0].curve.at(0.5 * (detours[0].s_start_m + detours[0].s_rejoin_m)).p.y();
  const double y1 = detours[1].curve.at(0.5 * (detours[1].s_start_m + detours[1].s_rejoin_m)).p.y();
  EXPECT_LT(y0 * y1, 0.0);
}

TEST(Detours, AnObstacleWiderThanTheAisleLeavesNoDetour) {
  const PathCurve path = straightPath();
  const AvoidanceOptions o = options();
  const auto cells_O = block(2.4, 2.6, -1.5, 1.5);  // a wall: every detour leaves > 1.2 m
  const Blockage b = corridorBlockage(path, path.project({1.0, 0.0}).at.s_m, cells_O, o);
  ASSERT_TRUE(b.blocked);
  std::vector<uint8_t> open(72, 1);  // even with every sector called open
  const std::vector<double> free_B(72, 3.0);
  EXPECT_TRUE(planDetours(path, {1.0, 0.0, 0.0}, b, free_B, open, std::nullopt, o).empty());
}

TEST(ClusteredCells, AnIsolatedCellIsDroppedAnOutlineKept) {
  // A face of three cells in a row, and a lone speck two cells away from it.
  const std::vector<Eigen::Vector2d> cells = {
      {2.025, 0.025}, {2.025, 0.075}, {2.025, 0.125}, {2.125, 0.325}};
  const auto kept = clusteredCells(cells, 0.05);
  ASSERT_EQ(kept.size(), 3u);
  for (const auto& c : kept) EXPECT_NEAR(c.x(), 2.025, 1e-12);
  // Diagonal neighbours count (8-connected); negative coordinates index correctly.
  EXPECT_EQ(clusteredCells({{-0.025, -0.025}, {0.025, 0.025}}, 0.05).size(), 2u);
  EXPECT_TRUE(clusteredCells({{-0.025, -0.025}, {0.075, 0.025}}, 0.05).empty());
}

TEST(StoppingSpeed, StopsTheMarginShortOfTheFreeDistance) {
  AvoidanceOptions o = options();
  o.decel_mps2 = 0.25;
  o.stop_margin_m = 0.10;
  EXPECT_NEAR(stoppingSpeed(0.6, o), 0.5, 1e-12);  // v^2 = 2 a (0.6 - 0.1)
  EXPECT_EQ(stoppingSpeed(0.05, o), 0.0);
}

}  // namespace
}  // namespace mmh::navigation
