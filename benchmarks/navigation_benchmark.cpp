// Path tracking per control cycle: the curve model (fit through every remembered mark, closest
// point, speed cap) against the paper's ray model (the baseline: one ray, no fit), each with a
// mark sighting every cycle that moves the mark's mean (so the curve is refitted every cycle).
#include <benchmark/benchmark.h>

#include <cmath>

#include "mmh/common/geometry.hpp"
#include "mmh/mapping/obstacle_map.hpp"
#include "mmh/navigation/avoidance.hpp"
#include "mmh/navigation/path_tracker.hpp"
#include "mmh/navigation/polar_histogram.hpp"

namespace {

using mmh::Pose2;
using mmh::navigation::MarkObservation;
using mmh::navigation::PathModel;
using mmh::navigation::PathTracker;
using mmh::navigation::PathTrackerOptions;

/// A strip of a 1 m left arc about (0, 1) at angle a, as seen from X_OB.
MarkObservation stripOnArc(const Pose2& X_OB, double a) {
  MarkObservation m;
  m.p_BK = X_OB.inverse().apply({std::sin(a), 1.0 - std::cos(a)});
  m.orientation_B_rad = mmh::wrapAngle(a - X_OB.yaw);
  if (m.orientation_B_rad > 0.5 * mmh::kPi) m.orientation_B_rad -= mmh::kPi;
  if (m.orientation_B_rad <= -0.5 * mmh::kPi) m.orientation_B_rad += mmh::kPi;
  return m;
}

void BM_TrackerCycle(benchmark::State& state) {
  PathTrackerOptions o;
  o.model = state.range(0) == 0 ? PathModel::kCurve : PathModel::kRays;
  const int marks = static_cast<int>(state.range(1));
  PathTracker t(o);
  const Pose2 X0{0.0, 0.0, 0.0};
  for (int i = 0; i < marks; ++i) t.observe(X0, {stripOnArc(X0, 0.3 * i)});
  int k = 0;
  for (auto _ : state) {
    const double a = 0.001 * (k++ % 1000);
    const Pose2 X{std::sin(a), 1.0 - std::cos(a), a};
    // The last mark seen again, 2 mm off either way: its mean moves, the curve is refitted.
    MarkObservation m = stripOnArc(X, 0.3 * (marks - 1));
    m.p_BK.x() += (k % 2 ? 0.002 : -0.002);
    t.observe(X, {m});
    benchmark::DoNotOptimize(t.update(X));
  }
  state.SetLabel(state.range(0) == 0 ? "curve" : "rays (paper)");
}
BENCHMARK(BM_TrackerCycle)->Args({0, 8})->Args({1, 8})->Args({0, 16})->Args({1, 16});

/// A 6 x 6 m window of 5 cm cells around the robot with a box, a cylinder and a wall segment
/// (about 300 occupied cells, as the obstacle scenarios' maps hold near the robot).
struct Scene {
  int w = 120, h = 120;
  double cell = 0.05;
  Eigen::Vector2d origin{-3.0, -3.0};
  std::vector<uint8_t> grid;
  std::vector<Eigen::Vector2d> cells;
  Scene() {
    grid.assign(static_cast<std::size_t>(w) * h, 0);
    for (int j = 0; j < h; ++j) {
      for (int i = 0; i < w; ++i) {
        const Eigen::Vector2d c = origin + cell * Eigen::Vector2d(i + 0.5, j + 0.5);
        const bool box = std::abs(c.x() - 1.5) < 0.25 && std::abs(c.y() - 0.1) < 0.2 &&
                         (std::abs(c.x() - 1.5) > 0.2 || std::abs(c.y() - 0.1) > 0.15);
        const bool drum = std::abs((c - Eigen::Vector2d(1.0, -0.9)).norm() - 0.2) < 0.03;
        const bool wall = std::abs(c.y() - 1.2) < 0.03 && c.x() > 0.5 && c.x() < 2.5;
        if (box || drum || wall) {
          grid[static_cast<std::size_t>(j) * w + i] = 1;
          cells.push_back(c);
        }
      }
    }
  }
};

void BM_PolarHistogram(benchmark::State& state) {
  const Scene s;
  mmh::navigation::PolarHistogramOptions o;
  for (auto _ : state)
    benchmark::DoNotOptimize(mmh::navigation::polarFreeDistance(s.cells, s.cell, o));
  state.SetLabel(std::to_string(s.cells.size()) + " occupied cells");
}
BENCHMARK(BM_PolarHistogram);

void BM_PolarHistogramBruteForce(benchmark::State& state) {
  const Scene s;
  mmh::navigation::PolarHistogramOptions o;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        mmh::navigation::polarFreeDistanceBruteForce(s.grid, s.w, s.h, s.origin, s.cell, o));
  }
  state.SetLabel("every cell x every sector");
}
BENCHMARK(BM_PolarHistogramBruteForce);

void BM_SchmittAndSectorChoice(benchmark::State& state) {
  const Scene s;
  mmh::navigation::PolarHistogramOptions o;
  const auto free = mmh::navigation::polarFreeDistance(s.cells, s.cell, o);
  mmh::navigation::SchmittHistogram schmitt;
  const auto t = mmh::navigation::schmittThresholds(0.4, 0.25, 0.3, 0.2);
  std::optional<double> previous;
  for (auto _ : state) {
    const auto& open = schmitt.update(free, t.high_m, t.low_m);
    previous = mmh::navigation::chooseDirection(mmh::navigation::openSectors(open), o.sectors, 0.0,
                                                0.0, previous);
    benchmark::DoNotOptimize(previous);
  }
}
BENCHMARK(BM_SchmittAndSectorChoice);

/// One avoidance decision as the loop makes it when a box blocks the path 1.2 m ahead: the POH
/// from the map's occupied cells, the Schmitt trigger and the sector choice, the corridor check,
/// the Bezier detours, and the FCL check of the chosen one against the map's octree (poses
/// 2.5 cm / 2 deg apart).
void BM_AvoidanceDecision(benchmark::State& state) {
  using namespace mmh::navigation;
  mmh::mapping::ObstacleMap map;
  std::vector<mmh::mapping::FloorRay> rays;
  std::vector<Eigen::Vector2d> cells;
  for (double y = -0.2; y <= 0.2; y += 0.025) {  // the box's front face, 0.4 m wide
    rays.push_back({{0.3, y}, {1.2, y}, true});
    cells.push_back({1.225, 0.05 * std::floor(y / 0.05) + 0.025});
  }
  for (double y = -1.5; y <= 1.5; y += 0.02) {
    if (std::abs(y) > 0.25) rays.push_back({{0.3, y}, {3.0, y}, false});
  }
  for (int k = 0; k < 3; ++k) map.insertFloorRays(rays);
  std::vector<PathKnot> knots;
  for (int i = 0; i < 8; ++i) knots.push_back({{-1.0 + 0.6 * i, 0.0}, 0.0});
  const PathCurve path(knots, 0.5, 2.0);
  AvoidanceOptions o;
  o.poh.robot_radius_m = 0.30;
  const mmh::Pose2 X_OB{0.0, 0.0, 0.0};
  const mmh::mapping::Footprint footprint{0.8, 0.6, 0.5, 0.0};
  const auto t = schmittThresholds(0.4, 0.25, 0.35, 0.2);
  std::size_t poses = 0;
  for (auto _ : state) {
    const auto occupied = map.occupiedCells({0.0, 0.0}, 3.3, 1.5);
    SchmittHistogram schmitt;
    const auto free = polarFreeDistance(occupied, 0.05, o.poh);  // B = O here
    const auto& open = schmitt.update(free, t.high_m, t.low_m);
    benchmark::DoNotOptimize(chooseDirection(openSectors(open), o.poh.sectors, 0.0, 0.0, {}));
    const double s_robot = path.project({0.0, 0.0}, -1.0).at.s_m;
    const Blockage b = corridorBlockage(path, s_robot, occupied, o);
    const auto detours = planDetours(path, X_OB, b, free, open, std::nullopt, o);
    if (!b.blocked || detours.empty()) {
      state.SkipWithError(b.blocked ? "no detour" : "not blocked");
      break;
    }
    const Detour& d = detours.front();
    const auto p = d.curve.poses(d.s_start_m, d.s_rejoin_m, 0.025, mmh::deg2rad(2.0));
    poses = p.size();
    benchmark::DoNotOptimize(map.checkFootprint(p, footprint, 0.05, false));
  }
  state.SetLabel(std::to_string(cells.size()) + " cells, " + std::to_string(poses) +
                 " poses checked");
}
BENCHMARK(BM_AvoidanceDecision);

}  // namespace

BENCHMARK_MAIN();
