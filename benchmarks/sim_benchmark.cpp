// Simulator speed: one 640x480 ray-cast frame, and whole missions as a real-time factor.
// Run with: ./build/sim_benchmark
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>

#include "mmh/sim/renderer.hpp"
#include "mmh/sim/run.hpp"
#include "mmh/sim/scenario.hpp"

namespace {

const mmh::sim::Scenario& turn90() {
  static const mmh::sim::Scenario sc =
      mmh::sim::loadScenario(std::string(MMH_CONFIG_DIR) + "/scenarios/turn90.yaml");
  return sc;
}

void BM_RenderFrame(benchmark::State& state) {
  cv::setNumThreads(static_cast<int>(state.range(0)));
  const auto& sc = turn90();
  mmh::sim::Renderer r(sc.world);
  const Eigen::Isometry3d X_WC = mmh::Pose2{2.2, 0.0, 0.0}.to3d() *
                                 sc.robot.arm.cameraPose(sc.robot.arm.namedPose("navigate"));
  cv::Mat img;
  uint64_t i = 0;
  for (auto _ : state) r.render(X_WC, sc.robot.camera.atZoom(1.0), 2.0, 1, i++, img);
  cv::setNumThreads(-1);
}
BENCHMARK(BM_RenderFrame)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->ArgName("threads");

void BM_Mission(benchmark::State& state) {
  const auto& sc = turn90();
  double sim = 0, wall = 0;
  for (auto _ : state) {
    const auto r = mmh::sim::runScenario(sc);
    sim += r.sim_time_s;
    wall += r.wall_time_s;
  }
  state.counters["realtime_factor"] = sim / wall;
}
BENCHMARK(BM_Mission)->Unit(benchmark::kSecond)->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
