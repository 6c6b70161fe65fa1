#include "mmh/navigation/polar_histogram.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mmh/common/geometry.hpp"

namespace mmh::navigation {
namespace {

PolarHistogramOptions opts() {
  PolarHistogramOptions o;
  o.sectors = 72;
  o.window_m = 3.0;
  o.robot_radius_m = 0.5;
  o.safety_m = 0.05;
  return o;
}

/// Independent of the closed form: march the disc along the direction in 0.1 mm steps until it
/// touches the cell's point.
double marchToContact(const Eigen::Vector2d& c, double dir, double R, double window) {
  const Eigen::Vector2d u(std::cos(dir), std::sin(dir));
  for (double t = 0.0; t <= window; t += 1e-4) {
    if ((c - t * u).norm() <= R) return t;
  }
  return window;
}

TEST(PolarHistogram, FreeDistanceIsWhereTheSweptDiscFirstTouchesACell) {
  const auto o = opts();
  const double cell = 0.05, R = 0.5 + 0.05 + 0.5 * std::sqrt(2.0) * cell;
  const Eigen::Vector2d c(2.0, 0.3);
  const auto f = polarFreeDistance({c}, cell, o);
  ASSERT_EQ(f.size(), 72u);
  for (int k = 0; k < 72; ++k) {
    const double want = marchToContact(c, sectorDirection(k, 72), R, o.window_m);
    EXPECT_NEAR(f[static_cast<std::size_t>(k)], want, 2e-4) << "sector " << k;
  }
  // Straight ahead, by hand: the disc touches (2, 0.3) when x = 2 - sqrt(R^2 - 0.3^2).
  EXPECT_NEAR(f[0], 2.0 - std::sqrt(R * R - 0.09), 1e-9);
  // Behind the robot nothing: the window.
  EXPECT_DOUBLE_EQ(f[36], o.window_m);
}

TEST(PolarHistogram, AWallAheadBlocksTheFrontAtItsDistanceLessTheRadius) {
  const auto o = opts();
  const double cell = 0.05, R = 0.5 + 0.05 + 0.5 * std::sqrt(2.0) * cell;
  std::vector<Eigen::Vector2d> wall;
  for (double y = -2.0; y <= 2.0; y += cell) wall.emplace_back(1.025, y);
  const auto f = polarFreeDistance(wall, cell, o);
  EXPECT_NEAR(f[0], 1.025 - R, 1e-9);
  // 30 deg off: the wall at 1.025 / cos 30 along the ray, reached earlier by the disc's side.
  EXPECT_LT(f[6], 1.025 / std::cos(deg2rad(30.0)) - R + 1e-9);
  EXPECT_GT(f[6], 1.025 / std::cos(deg2rad(30.0)) - R / std::cos(deg2rad(30.0)) - 0.03);
  // Sideways (90 deg): the wall stands at x = 1.025 > R, so moving along +y never touches it.
  EXPECT_DOUBLE_EQ(f[18], o.window_m);
}

TEST(PolarHistogram, ACellInsideTheDiscBlocksEveryDirectionTowardsIt) {
  const auto o = opts();
  const auto f = polarFreeDistance({{0.3, 0.0}}, 0.05, o);
  EXPECT_EQ(f[0], 0.0);
  EXPECT_EQ(f[17], 0.0);         // 85 deg: still towards it (c . u > 0)
  EXPECT_EQ(f[36], o.window_m);  // straight away from it
  EXPECT_EQ(f[19], o.window_m);  // 95 deg: away
}

TEST(PolarHistogram, EqualsTheBruteForceOverEveryCellOfRandomGrids) {
  std::mt19937 rng(7);
  std::bernoulli_distribution occ(0.03);
  const auto o = opts();
  const int w = 120, h = 120;
  const double cell = 0.05;
  const Eigen::Vector2d origin(-3.0, -3.0);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<uint8_t> grid(static_cast<std::size_t>(w) * h, 0);
    std::vector<Eigen::Vector2d> cells;
    for (int j = 0; j < h; ++j) {
      for (int i = 0; i < w; ++i) {
        if (!occ(rng)) continue;
        grid[static_cast<std::size_t>(j) * w + i] = 1;
        cells.push_back(origin + cell * Eigen::Vector2d(i + 0.5, j + 0.5));
      }
    }
    const auto fast = polarFreeDistance(cells, cell, o);
    const auto brute = polarFreeDistanceBruteForce(grid, w, h, origin, cell, o);
    ASSERT_EQ(fast.size(), brute.size());
    for (std::size_t k = 0; k < fast.size(); ++k) EXPECT_NEAR(fast[k], brute[k], 1e-12) << k;
  }
}

TEST(SchmittTrigger, Eq8HoldsTheStateInsideTheBandWhereOneThresholdFlaps) {
  const SchmittThresholds t = schmittThresholds(0.4, 0.25, 0.3, 0.2);
  EXPECT_NEAR(t.tau_m, 0.16 / 0.5 + 0.3, 1e-12);  // v^2 / 2a + margin
  EXPECT_NEAR(t.high_m, t.tau_m + 0.1, 1e-12);
  EXPECT_NEAR(t.low_m, t.tau_m - 0.1, 1e-12);
  // A narrow opening whose free distance wobbles by +-5 cm about tau (sensor noise).
  SchmittHistogram schmitt, single;
  int flips_schmitt = 0, flips_single = 0;
  uint8_t last_schmitt = 2, last_single = 2;
  for (int i = 0; i < 20; ++i) {
    const double f = t.tau_m + (i % 2 ? 0.05 : -0.05);
    const uint8_t s = schmitt.update({f}, t.high_m, t.low_m)[0];
    const uint8_t o = single.update({f}, t.tau_m, t.tau_m)[0];
    if (last_schmitt != 2 && s != last_schmitt) ++flips_schmitt;
    if (last_single != 2 && o != last_single) ++flips_single;
    last_schmitt = s;
    last_single = o;
  }
  EXPECT_EQ(flips_schmitt, 0);
  EXPECT_EQ(flips_single, 19);
  // Beyond the band it switches, both ways.
  EXPECT_EQ(schmitt.update({t.high_m + 0.01}, t.high_m, t.low_m)[0], 1);
  EXPECT_EQ(schmitt.update({t.low_m + 0.01}, t.high_m, t.low_m)[0], 1);
  EXPECT_EQ(schmitt.update({t.low_m - 0.01}, t.high_m, t.low_m)[0], 0);
  EXPECT_EQ(schmitt.update({t.high_m - 0.01}, t.high_m, t.low_m)[0], 0);
}

TEST(OpenSectors, RunsWrapThroughSectorZeroAndShortOnesAreDropped) {
  //                      0  1  2  3  4  5  6  7  8  9
  std::vector<uint8_t> open{1, 1, 0, 1, 0, 0, 1, 1, 1, 1};
  const auto runs = openSectors(open, 1);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].first, 3);
  EXPECT_EQ(runs[0].count, 1);
  EXPECT_EQ(runs[1].first, 6);  // 6, 7, 8, 9, 0, 1
  EXPECT_EQ(runs[1].count, 6);
  EXPECT_EQ(openSectors(open, 2).size(), 1u);
  EXPECT_TRUE(openSectors(std::vector<uint8_t>(10, 0)).empty());
  const auto all = openSectors(std::vector<uint8_t>(10, 1));
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].count, 10);
}

TEST(SectorChoice, TheTargetInsideAWideRunElseTheCheapestEdgeOrNarrowCentre) {
  const int n = 72;  // 5 deg sectors
  // A wide run from -60 to +60 deg (sectors 60..71, 0..12): the target at 20 deg is inside.
  std::vector<uint8_t> open(n, 0);
  for (int k = -12; k <= 12; ++k) open[static_cast<std::size_t>((k + n) % n)] = 1;
  const auto runs = openSectors(open);
  const auto d = chooseDirection(runs, n, deg2rad(20.0), 0.0, std::nullopt);
  ASSERT_TRUE(d.has_value());
  EXPECT_NEAR(*d, deg2rad(20.0), 1e-12);
  // Target at 90 deg, outside: the run's left edge moved in by half the wide count (4 sectors).
  const auto e = chooseDirection(runs, n, deg2rad(90.0), 0.0, std::nullopt);
  EXPECT_NEAR(*e, deg2rad(60.0 - 4 * 5.0), 1e-12);
  // Two narrow runs at -30 and +30 deg (3 sectors each), target straight ahead, heading 0: a tie
  // that the previous choice breaks.
  std::vector<uint8_t> two(n, 0);
  for (const int c : {-6, 6}) {
    for (int k = c - 1; k <= c + 1; ++k) two[static_cast<std::size_t>((k + n) % n)] = 1;
  }
  const auto r2 = openSectors(two);
  EXPECT_NEAR(*chooseDirection(r2, n, 0.0, 0.0, deg2rad(-30.0)), deg2rad(-30.0), 1e-12);
  EXPECT_NEAR(*chooseDirection(r2, n, 0.0, 0.0, deg2rad(30.0)), deg2rad(30.0), 1e-12);
  EXPECT_FALSE(chooseDirection({}, n, 0.0, 0.0, std::nullopt).has_value());
}

}  // namespace
}  // namespace mmh::navigation
