// A detour's footprint against the map with FCL: sampled finely enough that nothing is jumped.
#include <gtest/gtest.h>

#include <cmath>

#include "mmh/common/geometry.hpp"
#include "mmh/mapping/obstacle_map.hpp"
#include "mmh/navigation/path_curve.hpp"

namespace mmh {
namespace {

/// A map whose floor was seen free over x in [0, 4], |y| <= 1.5, with feet at `feet` (each seen
/// twice).
mapping::ObstacleMap seenMap(const std::vector<Eigen::Vector2d>& feet) {
  mapping::ObstacleMap m;
  std::vector<mapping::FloorRay> rays;
  for (double y = -1.5; y <= 1.5; y += 0.02) rays.push_back({{0.0, y}, {4.0, y}, false});
  for (const auto& f : feet) rays.push_back({{f.x() - 0.3, f.y()}, f, true});
  m.insertFloorRays(rays);
  m.insertFloorRays(rays);
  return m;
}

TEST(DetourCollision, AOneCellWallAcrossACurveIsFoundNotTunnelled) {
  // A wall one 5 cm cell thick across x = 2.0, |y| <= 1.4.
  std::vector<Eigen::Vector2d> wall;
  for (double y = -1.4; y <= 1.4; y += 0.025) wall.push_back({2.02, y});
  const mapping::ObstacleMap m = seenMap(wall);
  // The map's inner nodes are kept up to date with every change: the root is occupied (an
  // OctoMap inner node holds its children's maximum), so FCL's traversal descends to the wall.
  EXPECT_GT(m.rootLogOdds(), 0.0f);
  // A curve through it: a quarter turn of radius 3 m from the origin, heading along x.
  std::vector<navigation::PathKnot> knots;
  for (int i = 0; i <= 6; ++i) {
    const double a = 0.25 * kPi * i / 6.0;
    knots.push_back({{3.0 * std::sin(a), 3.0 - 3.0 * std::cos(a)}, a});
  }
  const navigation::PathCurve curve(knots, 0.0, 0.0);
  const mapping::Footprint f{0.8, 0.6, 0.5, 0.0};
  // Half a cell and 2 deg apart: the footprint overlaps the wall at some pose.
  const auto fine = curve.poses(curve.firstKnotS(), curve.lastKnotS(), 0.025, deg2rad(2.0));
  const mapping::FootprintCheck c = m.checkFootprint(fine, f, 0.05);
  ASSERT_TRUE(c.collision);
  // The first pose in collision is where the front edge (0.4 m ahead of B) first reaches the wall
  // face at x = 2.0, to within one sampling step, by hand geometry of the rotated box.
  const Eigen::Vector3d& p = fine[static_cast<std::size_t>(c.first_collision)];
  const double front_x = p.x() + 0.4 * std::cos(p.z()) + 0.3 * std::abs(std::sin(p.z()));
  EXPECT_GE(front_x, 2.0 - 1e-3);
  EXPECT_LE(front_x, 2.0 + 0.025 + 1e-3);
  // Poses a footprint length apart would have jumped the wall: 0.8 m boxes centred 0.95 m apart
  // leave it between them.
  const std::vector<Eigen::Vector3d> coarse = {{1.5, 0.0, 0.0}, {2.45, 0.0, 0.0}};
  EXPECT_FALSE(m.checkFootprint(coarse, f, 0.0).collision);
}

}  // namespace
}  // namespace mmh
