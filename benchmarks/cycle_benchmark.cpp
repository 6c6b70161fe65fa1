// The whole driving cycle of the robot loop (grab -> perceive -> map -> track -> avoid ->
// command), on a recorded run: obstacle_on_path in the simulator with its realistic camera (the
// crate on the path in view, a detour planned and driven). The run is recorded once at the
// drivers' interfaces (every frame, odometry and joint reading the loop took); the timed loop gets
// the same readings back in the same order, so it makes the same decisions (checked: every base
// command must equal the recorded one) and nothing but the robot's own work is timed.
// Run with: ./build/benchmarks/cycle_benchmark
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <opencv2/core/utility.hpp>

#include "mmh/mission/executor.hpp"
#include "mmh/mission/robot_loop.hpp"
#include "mmh/scenario/run.hpp"
#include "mmh/scenario/scenario.hpp"
#include "mmh/scenario/sim_clock.hpp"
#include "mmh/sim/simulator.hpp"

namespace {

using mmh::drivers::Frame;
using mmh::drivers::JointState;
using mmh::drivers::Odometry;

/// What the loop read from its drivers and what it commanded, in call order.
struct Tape {
  std::vector<Frame> frames;
  std::vector<bool> grabbed;
  std::vector<Odometry> odometry;
  std::vector<JointState> joints;
  std::vector<bool> moving;
  std::vector<std::pair<double, double>> commands;
};

class RecordingCamera final : public mmh::drivers::Camera {
 public:
  RecordingCamera(mmh::drivers::Camera& c, Tape& t) : c_(c), t_(t) {}
  bool grab(Frame& f) override {
    const bool ok = c_.grab(f);
    t_.grabbed.push_back(ok);
    t_.frames.push_back({f.bgr.clone(), f.stamp_s, f.zoom});
    return ok;
  }
  mmh::CameraIntrinsics intrinsics() const override { return c_.intrinsics(); }
  void setZoom(double z) override { c_.setZoom(z); }
  double zoom() const override { return c_.zoom(); }

 private:
  mmh::drivers::Camera& c_;
  Tape& t_;
};

class RecordingBase final : public mmh::drivers::MobileBase {
 public:
  RecordingBase(mmh::drivers::MobileBase& b, Tape& t) : b_(b), t_(t) {}
  void command(double v, double w) override {
    t_.commands.emplace_back(v, w);
    b_.command(v, w);
  }
  Odometry odometry() const override {
    t_.odometry.push_back(b_.odometry());
    return t_.odometry.back();
  }

 private:
  mmh::drivers::MobileBase& b_;
  Tape& t_;
};

class RecordingArm final : public mmh::drivers::Manipulator {
 public:
  RecordingArm(mmh::drivers::Manipulator& a, Tape& t) : a_(a), t_(t) {}
  JointState state() const override {
    t_.joints.push_back(a_.state());
    return t_.joints.back();
  }
  void commandJoints(const Eigen::VectorXd& q) override { a_.commandJoints(q); }
  bool moving() const override {
    t_.moving.push_back(a_.moving());
    return t_.moving.back();
  }
  const mmh::drivers::ArmModel& model() const override { return a_.model(); }

 private:
  mmh::drivers::Manipulator& a_;
  Tape& t_;
};

/// The drivers of the replay: each reading comes off the tape; commands are compared with it.
struct Replay {
  const Tape& t;
  std::size_t frame = 0, odo = 0, joint = 0, mov = 0, cmd = 0;
  bool diverged = false;
};

class ReplayCamera final : public mmh::drivers::Camera {
 public:
  ReplayCamera(mmh::drivers::Camera& model, Replay& r) : model_(model), r_(r) {}
  bool grab(Frame& f) override {
    const std::size_t i = std::min(r_.frame++, r_.t.frames.size() - 1);
    f = r_.t.frames[i];  // shares the pixels: no copy is timed
    return r_.t.grabbed[i];
  }
  mmh::CameraIntrinsics intrinsics() const override { return model_.intrinsics(); }
  void setZoom(double z) override { model_.setZoom(z); }
  double zoom() const override { return model_.zoom(); }

 private:
  mmh::drivers::Camera& model_;
  Replay& r_;
};

class ReplayBase final : public mmh::drivers::MobileBase {
 public:
  explicit ReplayBase(Replay& r) : r_(r) {}
  void command(double v, double w) override {
    const std::size_t i = r_.cmd++;
    if (i >= r_.t.commands.size() || r_.t.commands[i] != std::make_pair(v, w)) r_.diverged = true;
  }
  Odometry odometry() const override {
    return r_.t.odometry[std::min(r_.odo++, r_.t.odometry.size() - 1)];
  }

 private:
  Replay& r_;
};

class ReplayArm final : public mmh::drivers::Manipulator {
 public:
  ReplayArm(const mmh::drivers::ArmModel& model, Replay& r) : model_(model), r_(r) {}
  JointState state() const override {
    return r_.t.joints[std::min(r_.joint++, r_.t.joints.size() - 1)];
  }
  void commandJoints(const Eigen::VectorXd&) override {}
  bool moving() const override {
    return r_.t.moving.empty() ? false : r_.t.moving[std::min(r_.mov++, r_.t.moving.size() - 1)];
  }
  const mmh::drivers::ArmModel& model() const override { return model_; }

 private:
  const mmh::drivers::ArmModel& model_;
  Replay& r_;
};

struct Recording {
  mmh::sim::Scenario sc;
  Tape tape;
  int cycles = 0;
  double zoom0 = 1.0;                        ///< the camera's zoom when the run started
  std::unique_ptr<mmh::sim::Simulator> sim;  ///< its camera and arm model serve the replay
  Recording()
      : sc(mmh::sim::loadScenario(std::string(MMH_CONFIG_DIR) +
                                  "/scenarios/obstacle_on_path.yaml")) {
    const mmh::mission::RobotConfig& robot = sc.robot;
    sim =
        std::make_unique<mmh::sim::Simulator>(sc.world, robot.base, robot.arm, robot.camera, sc.sim,
                                              sc.X_WB0, robot.arm.namedPose(sc.start_arm_pose));
    zoom0 = sim->camera().zoom();
    RecordingCamera camera(sim->camera(), tape);
    RecordingBase base(sim->base(), tape);
    RecordingArm arm(sim->arm(), tape);
    mmh::mission::RobotLoop loop(robot, sc.task, camera, base, arm);
    mmh::sim::commission(sc).apply(loop);
    mmh::sim::SimulatorClock clock(*sim);
    mmh::mission::execute(loop, clock, 1.0 / robot.camera.frame_rate_hz, sc.max_time_s,
                          [&](const mmh::mission::CycleReport&) { ++cycles; });
  }
};

Recording& recording() {
  static Recording r;
  return r;
}

/// One iteration = one cycle of the loop on the tape; the loop starts again at the tape's end.
/// Counters: the median, 99th percentile and maximum of the cycles' own (wall) times. Argument:
/// threads the OpenCV pool may use (2: the fused pass splits a frame's rows over both cores).
void BM_Cycle(benchmark::State& state) {
  cv::setNumThreads(static_cast<int>(state.range(0)));
  Recording& rec = recording();
  std::unique_ptr<Replay> replay;
  std::unique_ptr<ReplayCamera> camera;
  std::unique_ptr<ReplayBase> base;
  std::unique_ptr<ReplayArm> arm;
  std::unique_ptr<mmh::mission::RobotLoop> loop;
  int cycle = 0;
  const auto restart = [&] {
    loop.reset();
    rec.sim->camera().setZoom(rec.zoom0);
    replay = std::make_unique<Replay>(Replay{rec.tape});
    camera = std::make_unique<ReplayCamera>(rec.sim->camera(), *replay);
    base = std::make_unique<ReplayBase>(*replay);
    arm = std::make_unique<ReplayArm>(rec.sim->arm().model(), *replay);
    loop =
        std::make_unique<mmh::mission::RobotLoop>(rec.sc.robot, rec.sc.task, *camera, *base, *arm);
    mmh::sim::commission(rec.sc).apply(*loop);
    cycle = 0;
  };
  restart();
  std::vector<double> times_ms;
  for (auto _ : state) {
    if (cycle >= rec.cycles || loop->finished()) {
      state.PauseTiming();
      restart();
      state.ResumeTiming();
    }
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(&loop->cycle());
    times_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    ++cycle;
    if (replay->diverged) {
      state.SkipWithError("the replayed loop commanded other than the recorded one");
      break;
    }
  }
  std::sort(times_ms.begin(), times_ms.end());
  const auto at = [&](double q) {
    return times_ms.empty()
               ? 0.0
               : times_ms[std::min(
                     times_ms.size() - 1,
                     static_cast<std::size_t>(q * static_cast<double>(times_ms.size())))];
  };
  state.counters["p50_ms"] = at(0.50);
  state.counters["p99_ms"] = at(0.99);
  state.counters["max_ms"] = times_ms.empty() ? 0.0 : times_ms.back();
  state.counters["tape_cycles"] = rec.cycles;
  state.counters["cv_threads"] = cv::getNumThreads();
  cv::setNumThreads(1);
}
BENCHMARK(BM_Cycle)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
