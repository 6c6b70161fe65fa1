// Path tracking per control cycle: the curve model (fit through every remembered mark, closest
// point, speed cap) against the paper's ray model (the baseline: one ray, no fit), each with a
// mark sighting every cycle that moves the mark's mean (so the curve is refitted every cycle).
#include <benchmark/benchmark.h>

#include <cmath>

#include "mmh/common/geometry.hpp"
#include "mmh/navigation/path_tracker.hpp"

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

}  // namespace

BENCHMARK_MAIN();
