// Simulator speed: one 640x480 frame (the fast floor, the per-pixel ray cast it replaced, and the
// realistic camera), and whole missions as a real-time factor.
// Run with: ./build/benchmarks/sim_benchmark --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>

#include "mmh/scenario/run.hpp"
#include "mmh/scenario/scenario.hpp"
#include "mmh/sim/renderer.hpp"

namespace {

const mmh::sim::Scenario& turn90() {
  static const mmh::sim::Scenario sc =
      mmh::sim::loadScenario(std::string(MMH_CONFIG_DIR) + "/scenarios/turn90.yaml");
  return sc;
}

/// The navigation view 2.2 m down the path, as a still (mode 0: the fast floor, 1: the per-pixel
/// ray cast) or with the default camera effects while driving at 0.4 m/s (mode 2).
void BM_RenderFrame(benchmark::State& state) {
  cv::setNumThreads(static_cast<int>(state.range(0)));
  const auto& sc = turn90();
  const int mode = static_cast<int>(state.range(1));
  mmh::sim::RenderEffects fx;
  fx.reference = mode == 1;
  if (mode == 2) {
    fx.supersampling = sc.sim.sensor.supersampling;
    fx.vignetting = sc.sim.sensor.vignetting;
    fx.soft_shadows = sc.sim.sensor.soft_shadows;
  }
  mmh::sim::Renderer r(sc.world, fx);
  const Eigen::Isometry3d X_BC = sc.robot.arm.cameraPose(sc.robot.arm.namedPose("navigate"));
  mmh::sim::RenderRequest req;
  req.X_WC = mmh::Pose2{2.2, 0.0, 0.0}.to3d() * X_BC;
  if (mode == 2) req.X_WC_start = mmh::Pose2{2.2 - 0.4 * 0.008, 0.0, 0.0}.to3d() * X_BC;
  req.k = sc.robot.camera.atZoom(1.0);
  req.noise_sigma = 2.0;
  req.p_W_pivot = {2.2, 0.0};
  cv::Mat img;
  for (auto _ : state) {
    r.render(req, img);
    ++req.frame_index;
  }
  state.counters["subframes"] = r.lastSubframes();
  cv::setNumThreads(-1);
}
BENCHMARK(BM_RenderFrame)
    ->ArgsProduct({{1, 2}, {0, 1, 2}})
    ->ArgNames({"threads", "fast0_raycast1_realistic2"})
    ->Unit(benchmark::kMillisecond);

/// turn90 as `mmh run` runs it (mode 0: the default realistic camera), with an ideal camera on
/// the fast floor (1), with the ideal camera on the per-pixel ray cast (2, the old renderer), and
/// the realistic camera with one frame of latency, each frame drawn on the render thread while
/// the loop perceives the one before (3) or at its exposure on OpenCV's pool (4).
mmh::sim::Scenario missionScenario(const mmh::sim::Scenario& base, int mode) {
  mmh::sim::Scenario sc = base;
  if (mode == 1 || mode == 2) {
    mmh::sim::SensorOptions& s = sc.sim.sensor;
    s.supersampling = 1;
    s.exposure_s = 0.0;
    s.auto_exposure_tau_s = 0.0;
    s.vignetting = 0.0;
    s.soft_shadows = false;
  }
  sc.sim.reference_renderer = mode == 2;
  if (mode >= 3) {
    sc.sim.plant.camera.latency_frames = 1;
    sc.sim.render_thread = mode == 3;
  }
  return sc;
}

void runMissions(benchmark::State& state, const mmh::sim::Scenario& sc) {
  double sim = 0, wall = 0;
  for (auto _ : state) {
    const auto r = mmh::sim::runScenario(sc);
    sim += r.sim_time_s;
    wall += r.wall_time_s;
  }
  state.counters["realtime_factor"] = sim / wall;
}

void BM_Mission(benchmark::State& state) {
  runMissions(state, missionScenario(turn90(), static_cast<int>(state.range(0))));
}
BENCHMARK(BM_Mission)
    ->DenseRange(0, 4)
    ->ArgName("realistic0_ideal1_oldrenderer2_latencythread3_latencyinline4")
    ->Unit(benchmark::kSecond)
    ->Iterations(2);

/// obstacles_beside (boxes and cylinders beside the path, their contact shadows) with the
/// realistic camera (mode 0) and with the ideal camera on the per-pixel ray cast (2), as
/// BM_Mission.
void BM_MissionObstacles(benchmark::State& state) {
  static const mmh::sim::Scenario sc =
      mmh::sim::loadScenario(std::string(MMH_CONFIG_DIR) + "/scenarios/obstacles_beside.yaml");
  runMissions(state, missionScenario(sc, static_cast<int>(state.range(0))));
}
BENCHMARK(BM_MissionObstacles)
    ->Arg(0)
    ->Arg(2)
    ->ArgName("realistic0_oldrenderer2")
    ->Unit(benchmark::kSecond)
    ->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
