// The mmh command: run missions in the simulator, run the landmark pipeline on an image, a
// folder of images, a video file or a camera.
// Exit codes: 0 success, 1 mission failed, 2 bad input.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "mission.hpp"
#include "mmh/common/error.hpp"
#include "perceive.hpp"
#include "report.hpp"
#include "scenario.hpp"

namespace {

std::atomic<bool> g_stop{false};
extern "C" void onInterrupt(int) { g_stop.store(true); }

constexpr int kExitOk = 0;
constexpr int kExitMissionFailed = 1;
constexpr int kExitBadInput = 2;

std::string defaultConfig(const std::string& name) {
  // A checkout's config/ beside the working directory first, then the one the binary was built
  // from.
  const std::string local = "config/" + name;
  if (std::filesystem::exists(local)) return local;
  return std::string(MMH_CONFIG_DIR) + "/" + name;
}

int runCommand(const std::string& scenario_file, const std::string& out_dir, bool quiet,
               int frame_every, long long seed) {
  mmh::app::Scenario sc = mmh::app::loadScenario(scenario_file);
  if (seed >= 0) sc.sim.seed = static_cast<uint64_t>(seed);
  mmh::app::ensureDir(out_dir);
  const bool tty = isatty(fileno(stderr)) != 0;
  mmh::app::MissionOptions opt;
  double next_report = 0.0;
  opt.on_cycle = [&](const mmh::app::Sample& s, const mmh::app::MissionResult& r) {
    if (quiet || s.t_s < next_report) return;
    next_report = s.t_s + (tty ? 0.5 : 5.0);
    std::fprintf(stderr,
                 "%s[%6.1f s] %-8s x=%6.2f y=%6.2f yaw=%6.1f deg  v=%4.2f m/s  d=%+.3f m  in view "
                 "%d  frame %d%s",
                 tty ? "\r" : "", s.t_s, mmh::navigation::toString(s.mode), s.X_WB_true.x,
                 s.X_WB_true.y, mmh::rad2deg(s.X_WB_true.yaw), s.v_mps, s.d_true_m, s.marks_in_view,
                 r.frames, tty ? "" : "\n");
  };
  if (frame_every > 0) {
    mmh::app::ensureDir(out_dir + "/frames");
    opt.frame_every = frame_every;
    opt.on_frame = [&](int n, const cv::Mat& img) {
      char name[64];
      std::snprintf(name, sizeof(name), "/frames/frame_%05d.png", n);
      mmh::app::writeImageAtomic(out_dir + name, img);
    };
  }
  if (!quiet)
    std::fprintf(stderr, "mmh: running %s (%s)\n", sc.name.c_str(), scenario_file.c_str());
  const mmh::app::MissionResult r = mmh::app::runMission(sc, opt);
  if (!quiet && tty) std::fprintf(stderr, "\n");
  const auto summary = mmh::app::summaryJson(sc, r);
  mmh::app::writeFileAtomic(out_dir + "/trajectory.csv", mmh::app::trajectoryCsv(r));
  mmh::app::writeImageAtomic(out_dir + "/trajectory.png", mmh::app::trajectoryPlot(sc, r));
  mmh::app::writeFileAtomic(out_dir + "/summary.json", summary.dump(2) + "\n");
  std::printf("%s: %s (%s) in %.1f s simulated, %.2f s wall (%.0fx real time), %d frames\n",
              sc.name.c_str(), r.success ? "SUCCESS" : "FAILED", r.outcome.c_str(), r.sim_time_s,
              r.wall_time_s, r.wall_time_s > 0 ? r.sim_time_s / r.wall_time_s : 0.0, r.frames);
  std::printf("  collisions %d, marks seen %d, lateral error rms %.1f mm (max %.1f mm)\n",
              r.collisions, r.marks_seen, 1e3 * r.rms_lateral_error_m, 1e3 * r.max_lateral_error_m);
  std::printf(
      "  stopped %.3f m before ring '%s' (designated %.2f m, error %+.1f mm, lateral %+.1f mm)\n",
      r.stop_distance_m, sc.goal_ring.c_str(), sc.system.path.stop_distance_m, 1e3 * r.stop_error_m,
      1e3 * r.stop_lateral_offset_m);
  std::printf("  report: %s/summary.json, trajectory.csv, trajectory.png\n", out_dir.c_str());
  return r.success ? kExitOk : kExitMissionFailed;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mmh: vision-guided mobile manipulator (simulator, perception, navigation)"};
  app.require_subcommand(1);
  app.footer("Exit codes: 0 success, 1 mission failed, 2 bad input. Docs: README.md.");

  auto* run = app.add_subcommand("run", "Run a scenario's mission in the built-in simulator");
  std::string scenario, out_dir = "out";
  bool quiet = false;
  int frame_every = 0;
  run->add_option("scenario", scenario, "Scenario YAML (config/scenarios/*.yaml)")->required();
  run->add_option("--out", out_dir, "Output folder for summary.json, trajectory.csv/.png")
      ->capture_default_str();
  run->add_flag("--quiet", quiet, "No progress display");
  run->add_option("--save-frames", frame_every, "Save every N-th camera frame as PNG (0: none)")
      ->check(CLI::NonNegativeNumber);
  long long seed = -1;
  run->add_option("--seed", seed, "Override the scenario's seed (noise and slip)")
      ->check(CLI::NonNegativeNumber);

  // perceive and replay share the camera, perception and output options.
  struct PipelineArgs {
    std::string input, camera, perception, out;
  };
  const auto addPipeline = [&](const char* name, const char* help, const char* input_help,
                               const char* out_help, PipelineArgs& a) {
    auto* sub = app.add_subcommand(name, help);
    sub->add_option(name == std::string("perceive") ? "image" : "source", a.input, input_help)
        ->required();
    sub->add_option("--camera", a.camera, "Camera file: intrinsics and pose in the base frame")
        ->required();
    sub->add_option("--perception", a.perception, "Perception thresholds")->capture_default_str();
    sub->add_option("--out", a.out, out_help)->capture_default_str();
    return sub;
  };
  PipelineArgs pa{"", "", defaultConfig("perception.yaml"), "out/perceive"};
  PipelineArgs ra{"", "", defaultConfig("perception.yaml"), "out/replay"};
  auto* perceive = addPipeline("perceive", "Detect ring and strip marks in one image",
                               "Colour image (png, jpg, ...)",
                               "Output folder for detections.json, annotated.png, mask.png", pa);
  auto* replay = addPipeline(
      "replay", "Detect marks in every frame of an image folder, a video file or a camera device",
      "Image folder, video file, or device index (0, 1, ...)", "Output folder for detections.jsonl",
      ra);
  int max_frames = 0, annotate_every = 0;
  replay->add_option("--max-frames", max_frames, "Stop after N frames (0: until the source ends)")
      ->check(CLI::NonNegativeNumber);
  replay
      ->add_option("--annotate-every", annotate_every, "Save every N-th frame annotated (0: none)")
      ->check(CLI::NonNegativeNumber);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }

  try {
    if (*run) return runCommand(scenario, out_dir, quiet, frame_every, seed);
    if (*perceive) {
      const auto out = mmh::app::perceiveImage(pa.input, pa.camera, pa.perception, pa.out);
      std::printf("%zu landmark(s); wrote %s/detections.json and annotated.png\n",
                  out["detections"].size(), pa.out.c_str());
      return kExitOk;
    }
    if (*replay) {
      // Ctrl-C ends a live replay cleanly: the frames so far are written.
      std::signal(SIGINT, onInterrupt);
      const int n = mmh::app::replaySource(ra.input, ra.camera, ra.perception, ra.out, max_frames,
                                           annotate_every, &g_stop);
      std::printf("%d frame(s); wrote %s/detections.jsonl\n", n, ra.out.c_str());
      return kExitOk;
    }
  } catch (const mmh::InputError& e) {
    std::fprintf(stderr, "mmh: error: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mmh: internal error: %s\n", e.what());
    return 3;
  }
  return kExitOk;
}
