// The mmh command: run missions in the simulator, run the landmark pipeline on an image, a
// folder of images, a video file or a camera.
// Exit codes: 0 success, 1 mission failed, 2 bad input.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <thread>

#include "campaign_plot.hpp"
#include "campaign_report.hpp"
#include "map_tool.hpp"
#include "mmh/common/error.hpp"
#include "mmh/common/io.hpp"
#include "mmh/mission/plan.hpp"
#include "mmh/mission/robot_config.hpp"
#include "mmh/mission/task_file.hpp"
#include "mmh/navigation/avoidance_controller.hpp"
#include "mmh/navigation/polar_histogram.hpp"
#include "mmh/ros2/publisher.hpp"
#include "mmh/scenario/campaign.hpp"
#include "mmh/scenario/run.hpp"
#include "mmh/scenario/scenario.hpp"
#include "perceive.hpp"
#include "report.hpp"
#include "robot_link.hpp"
#include "ros2_glue.hpp"
#include "serve.hpp"
#include "version.hpp"

namespace {

std::atomic<bool> g_stop{false};
extern "C" void onInterrupt(int) { g_stop.store(true); }

constexpr int kExitOk = 0;
constexpr int kExitMissionFailed = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitInternal = 3;

/// The config folder the defaults come from: a checkout's `config/` in the working directory,
/// else the installed `share/mmh/config` beside the binary (PREFIX/bin/mmh), else the source
/// tree's the binary was built from. Each must hold robot.yaml to count.
const std::string& configDir() {
  static const std::string dir = [] {
    namespace fs = std::filesystem;
    std::vector<fs::path> candidates{"config"};
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
      // PREFIX/bin/mmh -> PREFIX/share/mmh/config (the bin folder may be nested, e.g. lib/x/bin).
      fs::path prefix = exe.parent_path();
      const fs::path bindir(MMH_INSTALL_BINDIR);
      for (auto it = bindir.begin(); it != bindir.end(); ++it) prefix = prefix.parent_path();
      candidates.push_back(prefix / MMH_INSTALL_DATADIR / "mmh" / "config");
    }
    candidates.emplace_back(MMH_CONFIG_DIR);
    for (const fs::path& c : candidates) {
      if (fs::is_regular_file(c / "robot.yaml", ec)) return c.string();
    }
    return std::string(MMH_CONFIG_DIR);
  }();
  return dir;
}

std::string defaultConfig(const std::string& name) { return configDir() + "/" + name; }

struct RunArgs {
  std::string scenario, out = "out", navigation, faults;
  bool quiet = false;
  bool varied = false;
  bool teach_once = false;  ///< with varied: on the commissioning seed's robot, taught once there
  int frame_every = 0;
  int map_every = 0;
  long long seed = -1;
  bool dds = false;    ///< publish the robot's ROS 2 topics over DDS while it runs
  int dds_domain = 0;  ///< ROS_DOMAIN_ID
};

/// mmh map info | render | diff.
struct MapArgs {
  std::string file, other, out, trajectory;
  std::vector<double> pose;  ///< map poh: x, y (m), yaw (deg) of the base in the map's frame
  std::string navigation = defaultConfig("navigation.yaml"), robot = defaultConfig("robot.yaml");
  bool json = false;
  int scale = 0;
  double cloud_resolution_m = 0.05;
};

struct CampaignArgs {
  std::vector<std::string> scenarios, navigation;
  std::string out = "out/campaign", faults;
  std::string shard;               ///< "I/N", or empty: the whole campaign
  std::vector<std::string> merge;  ///< `campaign merge DIR...`
  CLI::App* merge_cmd = nullptr;
  int seeds = 20;
  long long first_seed = 1;
  bool teach_once = false;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
};

/// perceive and replay share the camera, perception and output options.
struct PipelineArgs {
  std::string input, camera, perception, out, floor_model, save_floor_model, site;
  int max_frames = 0, annotate_every = 0;
};

void printProgress(const mmh::sim::RunSample& s, const mmh::sim::RunResult& r, bool tty) {
  std::fprintf(stderr,
               "%s[%6.1f s] %-8s x=%6.2f y=%6.2f yaw=%6.1f deg  v=%4.2f m/s  d=%+.3f m  in view "
               "%d  frame %d%s",
               tty ? "\r" : "", s.t_s, mmh::mission::toString(s.cycle.mode), s.X_WB_true.x,
               s.X_WB_true.y, mmh::rad2deg(s.X_WB_true.yaw), s.cycle.v_mps, s.d_true_m,
               s.cycle.marks_in_view, r.frames, tty ? "" : "\n");
}

void printReport(const mmh::sim::Scenario& sc, const mmh::sim::RunResult& r,
                 const std::string& out_dir) {
  const mmh::sim::Scores& m = r.scores;
  std::printf("%s: %s (%s) in %.1f s simulated, %.2f s wall (%.0fx real time), %d frames\n",
              sc.name.c_str(), r.success ? "SUCCESS" : "FAILED", r.outcome.c_str(), r.sim_time_s,
              r.wall_time_s, r.wall_time_s > 0 ? r.sim_time_s / r.wall_time_s : 0.0, r.frames);
  if (!r.out_of_tolerance.empty()) {
    std::printf("  out of the task's tolerance in ground truth: %s (the robot reported %s)\n",
                r.out_of_tolerance.c_str(), r.robot_success ? "success" : "failure");
  }
  std::printf(
      "  collisions %d, marks seen %d (%d strips unseen), lateral error rms %.1f mm (max %.1f mm), "
      "after the first metre rms %.1f mm (max %.1f mm)\n",
      r.collisions, r.marks_seen, r.strips_unseen, 1e3 * m.rms_lateral_error_m,
      1e3 * m.max_lateral_error_m, 1e3 * m.rms_lateral_error_after_1m_m,
      1e3 * m.max_lateral_error_after_1m_m);
  std::printf(
      "  stopped %.3f m before the ring of '%s' (designated %.2f m, error %+.1f mm, lateral "
      "%+.1f mm)\n",
      m.stop_distance_m, sc.task.goal_station.c_str(), sc.robot.navigation.approach.stop_distance_m,
      1e3 * m.stop_error_m, 1e3 * m.stop_lateral_offset_m);
  if (m.obstacles_on_path > 0) {
    std::printf(
        "  %d obstacle(s) on the path, true clearance %.3f m, lateral error 1.5 m past them max "
        "%.1f mm\n",
        m.obstacles_on_path, m.min_clearance_m, 1e3 * m.max_lateral_error_past_obstacles_m);
  }
  const bool jobs = !sc.task.jobs.empty();
  if ((sc.task.dock || jobs) && r.dock.attempted) {
    const mmh::sim::DockResult& d = r.dock;
    std::printf(
        "  %s at '%s' after %d retr%s: longitudinal %+.2f mm, lateral %+.2f mm, yaw %+.3f deg "
        "(ground truth)%s%s\n",
        d.success ? "docked" : "dock failed", sc.task.goal_station.c_str(), d.retries,
        d.retries == 1 ? "y" : "ies", 1e3 * d.longitudinal_error_m, 1e3 * d.lateral_error_m,
        d.yaw_error_deg, d.failure.empty() ? "" : ": ", d.failure.c_str());
  }
  if ((sc.task.pick || jobs) && r.grasp.attempted) {
    const mmh::sim::GraspResult& g = r.grasp;
    std::printf(
        "  %s after %d looks (%s servo; approach %d, surround %d): tool point %.2f mm and %.2f deg "
        "from the true grasp pose (ground truth)%s%s\n",
        g.success ? "grasped" : "grasp failed", g.iterations, g.method.c_str(),
        g.approach_iterations, g.surround_iterations, 1e3 * g.position_error_m, g.angle_error_deg,
        g.failure.empty() ? "" : ": ", g.failure.c_str());
    if (g.taught_in_run || g.taught_once) {
      std::printf(
          "  %s: the person left the fingers %.2f mm and %.2f deg from the "
          "true target location (included above)\n",
          g.taught_once ? "taught once before the runs, on this robot" : "taught in this run",
          1e3 * g.teaching_position_error_m, g.teaching_angle_error_deg);
    }
  }
  if (jobs) {
    std::printf("  plan: %s\n", mmh::mission::describe(r.plan).c_str());
    if (r.jobs.size() > 1) {
      for (std::size_t i = 0; i < r.jobs.size(); ++i) {
        const auto& jr = r.jobs[i];
        std::printf("  job %zu, %s -> %s: %s", i + 1, jr.pick_station.c_str(),
                    jr.place_station.c_str(), jr.placed ? "placed" : "not placed");
        if (jr.placed) {
          std::printf(" %.2f mm and %.2f deg from the fixture's designated pose",
                      1e3 * jr.position_error_m, jr.yaw_error_deg);
        }
        std::printf("\n");
      }
    }
    for (const auto& b : r.branches) {
      std::printf("  junction '%s' identified at %.1f s: took the %s branch\n",
                  b.turn.junction.c_str(), b.t_s, mmh::navigation::toString(b.turn.turn));
    }
    const mmh::sim::PlaceResult& p = r.place;
    std::printf(
        "  %s on '%s' after %d looks (the deck's and the fixture's): at rest on %s, %.2f mm and "
        "%.2f deg from the fixture's designated pose (ground truth)%s%s\n",
        p.success ? "placed" : "place failed", p.station.c_str(), p.looks,
        p.support.empty() ? "nothing" : p.support.c_str(), 1e3 * p.position_error_m,
        std::abs(p.yaw_error_deg), p.failure.empty() ? "" : ": ", p.failure.c_str());
  }
  std::printf("  report: %s/summary.json, trajectory.csv, trajectory.png%s%s\n", out_dir.c_str(),
              sc.task.dock || jobs ? ", dock.png" : "",
              sc.task.pick || jobs ? ", approach.png, features.png" : "");
}

void writeRunReport(const mmh::sim::Scenario& sc, const mmh::sim::RunResult& r,
                    const std::string& dir) {
  mmh::writeFileAtomic(dir + "/trajectory.csv", mmh::app::trajectoryCsv(r));
  mmh::app::writeImageAtomic(dir + "/trajectory.png", mmh::app::trajectoryPlot(sc, r));
  // The POH at each switch to avoidance (the paper's Fig. 4).
  for (std::size_t i = 0; i < r.detours.size(); ++i) {
    const auto& d = r.detours[i];
    char name[64];
    std::snprintf(name, sizeof(name), "/poh_%02zu.png", i + 1);
    char title[128];
    std::snprintf(title, sizeof(title), "polar obstacle histogram at t = %.1f s (detour %zu)",
                  d.t_s, i + 1);
    mmh::app::writeImageAtomic(
        dir + name,
        mmh::app::pohPlot(d.free_B, d.open, d.tau_high_m, d.tau_low_m,
                          sc.robot.navigation.avoidance.poh.window_m, d.direction_B_rad, title));
  }
  const bool jobs = !sc.task.jobs.empty();
  if (sc.task.dock || jobs) {
    mmh::app::writeImageAtomic(dir + "/dock.png", mmh::app::dockPlot(sc, r));
  }
  if ((sc.task.pick || jobs) && r.grasp.attempted) {
    mmh::app::writeImageAtomic(dir + "/approach.png", mmh::app::approachSheet(r));
    mmh::app::writeImageAtomic(dir + "/features.png", mmh::app::featureErrorPlot(r));
  }
  mmh::writeFileAtomic(dir + "/summary.json", mmh::app::summaryJson(sc, r).dump(2) + "\n");
}

int runCommand(const RunArgs& a) {
  mmh::sim::Scenario sc = mmh::sim::loadScenario(a.scenario);
  if (a.seed >= 0) sc.sim.seed = static_cast<uint64_t>(a.seed);
  if (a.teach_once && !a.varied) {
    throw mmh::InputError(
        "--teach-once: only with --varied (the robot and its teaching drawn from "
        "seed " +
        std::to_string(mmh::sim::kCommissioningSeed) + ", the run's conditions from --seed)");
  }
  const mmh::sim::Scenario nominal = sc;
  if (a.varied) sc = mmh::sim::varied(sc, sc.sim.seed);
  if (!a.faults.empty()) {
    sc = mmh::sim::withFaults(sc, mmh::sim::loadFaultProfile(a.faults), sc.sim.seed);
  }
  if (!a.navigation.empty()) sc = mmh::sim::withNavigationFile(sc, a.navigation);
  mmh::sim::RunOptions opt;
  // As `mmh campaign --teach-once` runs it: on the commissioning seed's robot, taught there.
  std::optional<mmh::sim::TaughtRobot> once;
  if (a.teach_once) {
    once = mmh::sim::teachOnce(nominal);
    sc = mmh::sim::onRobot(sc, once->robot);
    opt.commissioning = &once->taught;
  }
  mmh::ensureDir(a.out);
  const bool tty = isatty(fileno(stderr)) != 0;
  double next_report = 0.0;
  opt.on_cycle = [&](const mmh::sim::RunSample& s, const mmh::sim::RunResult& r) {
    if (a.quiet || s.t_s < next_report) return;
    next_report = s.t_s + (tty ? 0.5 : 5.0);
    printProgress(s, r, tty);
  };
  if (a.frame_every > 0) {
    mmh::ensureDir(a.out + "/frames");
    opt.frame_every = a.frame_every;
    opt.on_frame = [&](int n, const cv::Mat& img) {
      char name[64];
      std::snprintf(name, sizeof(name), "/frames/frame_%05d.png", n);
      mmh::app::writeImageAtomic(a.out + name, img);
    };
  }
  if (a.map_every > 0) {
    mmh::ensureDir(a.out + "/maps");
    opt.map_every = a.map_every;
    opt.on_map = [&](int cycle, const mmh::mission::RobotLoop& loop) {
      char stem[64];
      std::snprintf(stem, sizeof(stem), "/maps/cycle_%05d", cycle);
      mmh::app::writeMapDumps(loop.map(), a.out + stem);
    };
  }
  std::optional<mmh::ros2::Ros2Publisher> dds;
  if (a.dds) {
    dds.emplace(a.dds_domain);
    opt.on_loop = [&](const mmh::mission::RobotLoop& loop, const mmh::mission::CycleReport& c,
                      const mmh::drivers::Odometry& odom, const mmh::drivers::JointState& js) {
      mmh::app::publishCycle(*dds, loop, c, odom, js, sc.robot.camera.atZoom(loop.lastFrame().zoom),
                             sc.robot.arm);
    };
  }
  std::vector<std::string> map_files;
  opt.on_finish = [&](const mmh::mission::RobotLoop& loop) {
    map_files = mmh::app::writeMapDumps(loop.map(), a.out + "/map");
  };
  if (!a.quiet) std::fprintf(stderr, "mmh: running %s (%s)\n", sc.name.c_str(), a.scenario.c_str());
  const mmh::sim::RunResult r = mmh::sim::runScenario(sc, opt);
  if (!a.quiet && tty) std::fprintf(stderr, "\n");
  writeRunReport(sc, r, a.out);
  printReport(sc, r, a.out);
  std::string names;
  for (const auto& f : map_files) {
    names += (names.empty() ? "" : ", ") + std::filesystem::path(f).filename().string();
  }
  std::printf("  map (frame %s): %ld occupied, %ld free cells; %s\n", sc.robot.map.frame_id.c_str(),
              r.map_occupied_cells, r.map_free_cells, names.c_str());
  return r.success ? kExitOk : kExitMissionFailed;
}

void printCampaignProgress(int done, int total, int failed, double elapsed_s, bool tty) {
  const int width = 30, filled = total ? width * done / total : width;
  const double eta = done ? elapsed_s / done * (total - done) : 0.0;
  std::fprintf(stderr, "%s[%s%s] %d/%d runs, %d failed, %.0f s elapsed, about %.0f s left%s",
               tty ? "\r" : "", std::string(static_cast<std::size_t>(filled), '=').c_str(),
               std::string(static_cast<std::size_t>(width - filled), ' ').c_str(), done, total,
               failed, elapsed_s, eta, tty ? "" : "\n");
}

/// "I/N" with 0 <= I < N: the shard's index and count.
std::pair<int, int> parseShard(const std::string& text) {
  int i = -1, n = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &i, &n, &tail) != 2 || n < 1 || i < 0 || i >= n) {
    throw mmh::InputError("--shard: '" + text + "' is not I/N with 0 <= I < N");
  }
  return {i, n};
}

/// `mmh campaign merge DIR... --out DIR`: the shards' run records as one campaign's table.
int campaignMergeCommand(const CampaignArgs& a) {
  if (a.merge.empty()) throw mmh::InputError("campaign merge: no shard folders given");
  nlohmann::json first;
  std::vector<mmh::sim::CampaignRun> runs;
  std::vector<int> seen;
  nlohmann::json timing = nlohmann::json::array();
  std::map<std::string, mmh::sim::Tolerances> tolerances;
  for (const std::string& dir : a.merge) {
    const std::string file = dir + "/campaign.json";
    std::ifstream in(file);
    if (!in) throw mmh::InputError(file + ": cannot open file");
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
      throw mmh::InputError(file + ": not valid JSON: " + e.what());
    }
    if (!j.contains("shard") || !j.contains("run_records")) {
      throw mmh::InputError(file + ": shard: not a shard's campaign.json (run with --shard I/N)");
    }
    if (first.is_null()) first = j;
    for (const char* key : {"seeds", "first_seed", "scenario_order", "teach_once"}) {
      if (j.value(key, nlohmann::json()) != first.value(key, nlohmann::json())) {
        throw mmh::InputError(file + ": " + key + ": differs from " + a.merge.front() +
                              "'s (not a shard of the same campaign)");
      }
    }
    const int index = j["shard"].value("index", -1), count = j["shard"].value("count", 0);
    if (count != static_cast<int>(a.merge.size())) {
      throw mmh::InputError(file + ": shard.count: " + std::to_string(count) + " shards, but " +
                            std::to_string(a.merge.size()) + " folders given");
    }
    if (std::find(seen.begin(), seen.end(), index) != seen.end()) {
      throw mmh::InputError(file + ": shard.index: shard " + std::to_string(index) +
                            " given twice");
    }
    seen.push_back(index);
    for (auto& r : mmh::app::runRecordsFromJson(j["run_records"], file)) runs.push_back(r);
    for (const auto& [name, tol] : mmh::app::tolerancesFromJson(j, file)) tolerances[name] = tol;
    std::ifstream t(dir + "/timing.json");
    if (t) timing.push_back(nlohmann::json::parse(t, nullptr, false));
  }
  // In the one-piece campaign's order: scenario, then seed.
  mmh::app::CampaignInfo info;
  info.seeds = first["seeds"].get<int>();
  info.first_seed = first["first_seed"].get<uint64_t>();
  info.scenarios = first["scenario_order"].get<std::vector<std::string>>();
  info.faults_file = first.value("faults_file", std::string());
  info.teach_once = first.contains("teach_once");
  info.tolerances = tolerances;
  info.out_dir = a.out;
  const auto rank = [&](const mmh::sim::CampaignRun& r) {
    const auto it = std::find(info.scenarios.begin(), info.scenarios.end(), r.scenario);
    return std::make_pair(it - info.scenarios.begin(), r.seed);
  };
  std::stable_sort(runs.begin(), runs.end(),
                   [&](const auto& x, const auto& y) { return rank(x) < rank(y); });
  for (std::size_t i = 1; i < runs.size(); ++i) {
    if (rank(runs[i]) == rank(runs[i - 1])) {
      throw mmh::InputError(a.merge.front() + ": run_records: seed " +
                            std::to_string(runs[i].seed) + " of '" + runs[i].scenario +
                            "' is in two shards");
    }
  }
  const auto stats = mmh::sim::summarize(runs);
  mmh::ensureDir(a.out);
  for (const std::string& dir : a.merge) {
    std::error_code ec;
    if (std::filesystem::is_directory(dir + "/failed")) {
      std::filesystem::copy(dir + "/failed", a.out + "/failed",
                            std::filesystem::copy_options::recursive |
                                std::filesystem::copy_options::overwrite_existing,
                            ec);
    }
  }
  const auto j = mmh::app::campaignJson(stats, info, runs);
  const std::string md = mmh::app::campaignMarkdown(stats, info);
  // The shards' cost together: their CPU times summed, their wall times as if run one after the
  // other on one machine.
  double cpu_s = 0.0, wall_s = 0.0;
  for (const nlohmann::json& t : timing) {
    if (!t.is_object()) continue;
    cpu_s += t.value("cpu_time_s", 0.0);
    wall_s += t.value("wall_time_s", 0.0);
  }
  const nlohmann::json cost = mmh::app::campaignCost(static_cast<int>(runs.size()), cpu_s, wall_s);
  mmh::writeFileAtomic(a.out + "/timing.json",
                       nlohmann::json{{"shards", timing}, {"cost", cost}}.dump(2) + "\n");
  mmh::writeFileAtomic(a.out + "/campaign.json", j.dump(2) + "\n");
  mmh::writeFileAtomic(a.out + "/campaign.md", md);
  mmh::app::writeImageAtomic(a.out + "/campaign.png",
                             mmh::app::campaignPlot(runs, info.scenarios, info.tolerances));
  std::printf("%s\n  merged %zu shards: %s/campaign.json, campaign.md, campaign.png\n  %s\n",
              md.c_str(), a.merge.size(), a.out.c_str(), mmh::app::campaignCostLine(cost).c_str());
  return j["success"].get<bool>() ? kExitOk : kExitMissionFailed;
}

int campaignCommand(const CampaignArgs& a) {
  if (a.merge_cmd && *a.merge_cmd) return campaignMergeCommand(a);
  if (a.scenarios.empty()) throw mmh::InputError("campaign: no scenario files given");
  const auto [shard_index, shard_count] =
      a.shard.empty() ? std::make_pair(0, 1) : parseShard(a.shard);
  std::vector<mmh::sim::Scenario> scenarios;
  for (const auto& f : a.scenarios) {
    const mmh::sim::Scenario sc = mmh::sim::loadScenario(f);
    if (a.navigation.empty()) scenarios.push_back(sc);
    // Each scenario under each navigation file, named after it: the table compares them.
    for (const auto& nav : a.navigation) {
      scenarios.push_back(mmh::sim::withNavigationFile(sc, nav));
      scenarios.back().name += " [" + std::filesystem::path(nav).stem().string() + "]";
    }
  }
  mmh::ensureDir(a.out);
  std::error_code ec;
  std::filesystem::remove_all(a.out + "/failed", ec);  // the last campaign's failures
  const bool tty = isatty(fileno(stderr)) != 0;
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  std::optional<mmh::sim::FaultProfile> faults;
  if (!a.faults.empty()) faults = mmh::sim::loadFaultProfile(a.faults);
  mmh::sim::CampaignOptions o;
  o.faults = faults ? &*faults : nullptr;
  o.seeds = a.seeds;
  o.first_seed = static_cast<uint64_t>(a.first_seed);
  o.jobs = a.jobs;
  o.shard_index = shard_index;
  o.shard_count = shard_count;
  o.teach_once = a.teach_once;
  o.on_result = [&](const mmh::sim::Scenario& sc, const mmh::sim::RunResult& r) {
    if (r.success) return;
    const std::string dir =
        a.out + "/failed/" + mmh::app::safeName(sc.name) + "_seed" + std::to_string(sc.sim.seed);
    mmh::ensureDir(dir);
    writeRunReport(sc, r, dir);
  };
  double next = 0.0;
  o.on_progress = [&](int done, int total, int failed) {
    if (elapsed() < next && done < total) return;
    next = elapsed() + (tty ? 0.5 : 10.0);
    printCampaignProgress(done, total, failed, elapsed(), tty);
  };
  const double cpu0 = mmh::app::processCpuSeconds();
  const auto runs = mmh::sim::runCampaign(scenarios, o);
  const double cpu_s = mmh::app::processCpuSeconds() - cpu0;
  if (tty) std::fprintf(stderr, "\n");
  for (const auto& r : runs) {
    if (r.error.empty()) continue;
    std::fprintf(stderr, "mmh: %s seed %llu: %s: %s\n", r.scenario.c_str(),
                 static_cast<unsigned long long>(r.seed), r.result.outcome.c_str(),
                 r.error.c_str());
  }
  const auto stats = mmh::sim::summarize(runs);
  mmh::app::CampaignInfo info;
  info.seeds = a.seeds;
  info.first_seed = o.first_seed;
  info.jobs = a.jobs;
  info.wall_time_s = elapsed();
  info.out_dir = a.out;
  for (const auto& sc : scenarios) info.scenarios.push_back(sc.name);
  info.shard_index = shard_index;
  info.shard_count = shard_count;
  info.faults_file = a.faults;
  info.teach_once = a.teach_once;
  info.cpu_time_s = cpu_s;
  for (const auto& sc : scenarios) info.tolerances[sc.name] = sc.tolerances;
  const auto j = mmh::app::campaignJson(stats, info, runs);
  const std::string md = mmh::app::campaignMarkdown(stats, info);
  const nlohmann::json timing = mmh::app::timingJson(stats, info);
  mmh::writeFileAtomic(a.out + "/timing.json", timing.dump(2) + "\n");
  mmh::writeFileAtomic(a.out + "/campaign.json", j.dump(2) + "\n");
  mmh::writeFileAtomic(a.out + "/campaign.md", md);
  mmh::app::writeImageAtomic(a.out + "/campaign.png",
                             mmh::app::campaignPlot(runs, info.scenarios, info.tolerances));
  std::printf(
      "%s\n  %d jobs, %.0f s wall\n  %s\n  report: %s/campaign.json, campaign.md, campaign.png, "
      "timing.json\n",
      md.c_str(), a.jobs, info.wall_time_s, mmh::app::campaignCostLine(timing["cost"]).c_str(),
      a.out.c_str());
  return j["success"].get<bool>() ? kExitOk : kExitMissionFailed;
}

CLI::App* addCampaign(CLI::App& app, CampaignArgs& a) {
  auto* c = app.add_subcommand("campaign",
                               "Run scenarios over many seeds; success rates and "
                               "error percentiles");
  c->add_option("scenarios", a.scenarios, "Scenario YAML files");
  c->add_option("--shard", a.shard,
                "Run the I-th of N disjoint slices of the seeds (I/N, from 0/N); `campaign merge` "
                "joins the shards' folders into the one-piece campaign's table");
  c->add_option("--seeds", a.seeds, "Seeds per scenario")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  c->add_option("--first-seed", a.first_seed, "First seed")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  c->add_option("--jobs", a.jobs, "Missions in parallel")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  c->add_option("--out", a.out, "Output folder for campaign.json, campaign.md, failed/")
      ->capture_default_str();
  c->add_option("--navigation", a.navigation,
                "Run each scenario with this navigation file instead of its own (repeatable: "
                "one table row per file)")
      ->check(CLI::ExistingFile);
  c->add_option("--faults", a.faults,
                "Fault profile (config/faults.yaml): faults drawn per seed into every scenario")
      ->check(CLI::ExistingFile);
  c->add_flag("--teach-once", a.teach_once,
              "One robot (seed 0's camera mount and plant) taught once per scenario, every "
              "seed's conditions run on it; without it each seed is a robot of its own, taught "
              "in its run");
  a.merge_cmd = c->add_subcommand(
      "merge", "Merge the folders of a sharded campaign's shards into one campaign's table");
  a.merge_cmd->add_option("shards", a.merge, "The shards' output folders")->required();
  a.merge_cmd->add_option("--out", a.out, "Output folder for the merged campaign.json, .md")
      ->capture_default_str();
  return c;
}

CLI::App* addSimRobot(CLI::App& app, mmh::app::SimRobotArgs& a) {
  auto* sub = app.add_subcommand(
      "sim-robot",
      "Be a ROS 2 robot on DDS: the built-in simulator's drivers on rt/odom, rt/joint_states, "
      "rt/camera/*, rt/gripper/state, rt/clock, its commands from rt/cmd_vel, "
      "rt/forward_position_controller/commands, rt/gripper/command, rt/camera/zoom; writes the "
      "commissioning's taught views and OUT/task.yaml for mmh drive, and OUT/truth.json");
  sub->add_option("scenario", a.scenario, "Scenario YAML: the world, the robot and its task")
      ->required();
  sub->add_option("--out", a.out, "Output folder (task.yaml, taught views, truth.json)")
      ->capture_default_str();
  sub->add_option("--seed", a.seed, "Override the scenario's seed")->check(CLI::NonNegativeNumber);
  sub->add_flag("--varied", a.varied, "Draw the scenario's variations from the seed");
  sub->add_option("--domain", a.domain, "DDS domain (ROS_DOMAIN_ID)")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  sub->add_flag("--lockstep", a.lockstep,
                "Step the world only when the robot asks (rt/mmh/sim/step): deterministic, as "
                "fast as both processes go");
  sub->add_option("--timeout", a.timeout_s,
                  "Lock-step: seconds to wait for the robot before ending")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_flag("--every-station", a.every_station,
                "Teach every station with a fixture (OUT/hardware.yaml: for mmh serve --hardware)");
  sub->add_option("--max-time", a.max_time_s,
                  "Real time: end after this much simulated time (0: at SIGINT / SIGTERM)")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--quiet", a.quiet, "No progress lines");
  return sub;
}

CLI::App* addDrive(CLI::App& app, mmh::app::DriveArgs& a) {
  auto* sub = app.add_subcommand(
      "drive",
      "Run a task on a robot's drivers (a hardware file: a ROS 2 robot's topics over DDS), no "
      "simulator in this process; writes OUT/summary.json with the robot's own verdict");
  sub->add_option("--hardware", a.hardware,
                  "Hardware file: the system files and `drivers:` (config/hardware/*.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--task", a.task, "Task file (task: jobs or goal_station, taught views)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--out", a.out, "Output folder for summary.json")->capture_default_str();
  sub->add_flag("--quiet", a.quiet, "No progress lines");
  return sub;
}

CLI::App* addServe(CLI::App& app, mmh::app::ServeArgs& a) {
  auto* serve = app.add_subcommand(
      "serve",
      "Be a VDA 5050 v2.0 AGV on an MQTT broker: take transport orders (pick, drop) from a fleet "
      "manager, publish state, visualization, connection and factsheet; the robot runs in the "
      "built-in simulator (--sim)");
  serve->add_option("--broker", a.broker, "MQTT broker URI")->capture_default_str();
  serve->add_option("--manufacturer", a.manufacturer, "VDA 5050 manufacturer (topic and header)")
      ->capture_default_str();
  serve->add_option("--serial", a.serial, "VDA 5050 serialNumber (topic and header)")
      ->capture_default_str();
  serve->add_option("--sim", a.sim,
                    "Scenario YAML: the simulated robot, its world and site graph; its task's "
                    "start_before is the node the robot meets first, its jobs' stations are "
                    "commissioned (plus every station with a fixture)");
  serve->add_option("--hardware", a.hardware,
                    "Hardware file: a robot's drivers (a ROS 2 robot over DDS), system files, "
                    "taught views and first node (config/hardware/*.yaml; mmh sim-robot "
                    "--every-station writes one)");
  serve->add_option("--site", a.site,
                    "The robot's site file (stations, junctions, graph, map_id, ring positions) "
                    "in place of the scenario's site_file");
  serve->add_option("--out", a.out, "Output folder: serve.json, orders/ORDER.json")
      ->capture_default_str();
  serve->add_option("--schemas", a.schemas, "Folder of the VDA 5050 JSON Schemas (CONFIG/vda5050)");
  serve->add_option("--seed", a.seed, "Override the scenario's seed")
      ->check(CLI::NonNegativeNumber);
  serve->add_flag("--varied", a.varied, "Draw the scenario's variations from the seed");
  serve->add_flag("--realtime", a.realtime,
                  "Run the simulated robot no faster than the wall clock");
  serve
      ->add_option("--max-orders", a.max_orders,
                   "Exit (OFFLINE) after N orders ended (0: on SIGINT/SIGTERM)")
      ->check(CLI::NonNegativeNumber);
  serve->add_option("--connect-timeout", a.connect_timeout_s, "Seconds to wait for the broker")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  serve->add_option("--state-every", a.state_every_s, "State at least every S seconds")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  serve->add_flag("--quiet", a.quiet, "No progress lines");
  serve->add_flag("--dds", a.dds,
                  "Also publish ROS 2 topics over DDS (rt/odom, rt/tf, rt/joint_states, "
                  "rt/cmd_vel; Cyclone DDS, ROS 2's names and types on the wire)");
  serve->add_option("--dds-domain", a.dds_domain, "DDS domain (ROS_DOMAIN_ID)")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  return serve;
}

CLI::App* addRun(CLI::App& app, RunArgs& a) {
  auto* run = app.add_subcommand("run", "Run a scenario's mission in the built-in simulator");
  run->add_option("scenario", a.scenario, "Scenario YAML (config/scenarios/*.yaml)")->required();
  run->add_option("--out", a.out, "Output folder for summary.json, trajectory.csv/.png")
      ->capture_default_str();
  run->add_flag("--quiet", a.quiet, "No progress display");
  run->add_option("--save-frames", a.frame_every, "Save every N-th camera frame as PNG (0: none)")
      ->check(CLI::NonNegativeNumber);
  run->add_option("--seed", a.seed, "Override the scenario's seed (noise and slip)")
      ->check(CLI::NonNegativeNumber);
  run->add_option("--map-every", a.map_every,
                  "Also dump the map every N control cycles into OUT/maps/ (0: only at the end)")
      ->check(CLI::NonNegativeNumber);
  run->add_option("--navigation", a.navigation,
                  "Navigation file to use instead of the scenario's (path model, gaze, speeds)")
      ->check(CLI::ExistingFile);
  run->add_option("--faults", a.faults,
                  "Fault profile (config/faults.yaml): the seed's faults drawn into the scenario")
      ->check(CLI::ExistingFile);
  run->add_flag("--varied", a.varied,
                "Draw the scenario's variations from the seed, as mmh campaign does");
  run->add_flag("--teach-once", a.teach_once,
                "With --varied: on seed 0's robot (mount and plant), taught there under seed 0's "
                "conditions, as mmh campaign --teach-once runs each seed");
  run->add_flag("--dds", a.dds,
                "Publish the robot's ROS 2 topics over DDS (rt/odom, rt/tf, rt/joint_states, "
                "rt/cmd_vel, rt/camera/*, rt/map, rt/mmh/status)");
  run->add_option("--dds-domain", a.dds_domain, "DDS domain (ROS_DOMAIN_ID) for --dds")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  return run;
}

CLI::App* addPipeline(CLI::App& app, const std::string& name, const char* help,
                      const char* input_help, const char* out_help, PipelineArgs& a) {
  auto* sub = app.add_subcommand(name, help);
  sub->add_option(name == "perceive" ? "image" : "source", a.input, input_help)->required();
  sub->add_option(
         "--camera", a.camera,
         "Camera file: intrinsics (inline or a ROS camera_info) and pose in the base frame")
      ->required();
  sub->add_option("--perception", a.perception, "Perception thresholds")->capture_default_str();
  sub->add_option("--site", a.site, "Site file: the marks' geometry and the stations' ring codes")
      ->capture_default_str();
  sub->add_option("--out", a.out, out_help)->capture_default_str();
  return sub;
}

int perceiveCommand(const PipelineArgs& a) {
  const auto out = mmh::app::perceiveImage(a.input, a.camera, a.perception, a.out, a.floor_model,
                                           a.save_floor_model, a.site);
  std::printf(
      "%zu landmark(s), %d column(s) with an obstacle foot; wrote %s/detections.json, "
      "annotated.png, mask.png, obstacles.json, obstacle_mask.png\n",
      out["detections"].size(), out["columns_with_foot"].get<int>(), a.out.c_str());
  return kExitOk;
}

mmh::mapping::MapFile readMap(const std::string& path, const MapArgs& a) {
  mmh::mapping::MapReadOptions o;
  o.cloud_resolution_m = a.cloud_resolution_m;
  return mmh::mapping::readMapFile(path, o);
}

int mapInfoCommand(const MapArgs& a) {
  const auto m = readMap(a.file, a);
  if (a.json) {
    std::printf("%s\n", mmh::app::mapInfoJson(m).dump(2).c_str());
  } else {
    std::printf("%s", mmh::app::mapInfoText(m).c_str());
  }
  return kExitOk;
}

int mapRenderCommand(const MapArgs& a) {
  const auto m = readMap(a.file, a);
  std::vector<Eigen::Vector2d> path;
  if (!a.trajectory.empty()) path = mmh::app::readOdometryPath(a.trajectory);
  mmh::app::writeImageAtomic(
      a.out, mmh::app::renderMap(m.grid, a.trajectory.empty() ? nullptr : &path, a.scale));
  std::printf("wrote %s (%d x %d cells)\n", a.out.c_str(), m.grid.width, m.grid.height);
  return kExitOk;
}

int mapDiffCommand(const MapArgs& a) {
  const auto ma = readMap(a.file, a);
  const auto mb = readMap(a.other, a);
  const auto d = mmh::app::diffMaps(ma, mb);
  if (!a.out.empty()) mmh::app::writeImageAtomic(a.out, mmh::app::renderDiff(d, a.scale));
  if (a.json) {
    std::printf("%s\n", mmh::app::mapDiffJson(d).dump(2).c_str());
  } else {
    std::printf(
        "%ld of %ld cells changed: %ld free->occupied, %ld occupied->free, %ld unknown->free, "
        "%ld unknown->occupied, %ld free->unknown, %ld occupied->unknown%s%s\n",
        d.changed, d.compared, d.free_to_occupied, d.occupied_to_free, d.unknown_to_free,
        d.unknown_to_occupied, d.free_to_unknown, d.occupied_to_unknown,
        a.out.empty() ? "" : "; wrote ", a.out.c_str());
  }
  return kExitOk;
}

/// The POH of a dumped map at a pose, as the loop computes it (eq. 8 on a first update: tau).
int mapPohCommand(const MapArgs& a) {
  const auto m = readMap(a.file, a);
  const mmh::drivers::RobotDescription robot = mmh::drivers::loadRobotFile(a.robot);
  const mmh::navigation::NavigationConfig nav =
      mmh::navigation::loadNavigationFile(a.navigation, mmh::mission::robotShapeOf(robot.base));
  const mmh::navigation::AvoidanceOptions& o = nav.avoidance;
  const mmh::Pose2 X_OB{a.pose[0], a.pose[1], mmh::deg2rad(a.pose[2])};
  const mmh::Pose2 X_BO = X_OB.inverse();
  const mmh::mapping::OccupancySlice& s = m.grid;
  std::vector<Eigen::Vector2d> cells_B;
  for (int row = 0; row < s.height; ++row) {
    for (int col = 0; col < s.width; ++col) {
      if (s.at(col, row) != 100) continue;
      cells_B.push_back(X_BO.apply({s.origin_x_m + (col + 0.5) * s.resolution_m,
                                    s.origin_y_m + (s.height - 1 - row + 0.5) * s.resolution_m}));
    }
  }
  // The same code as the loop's avoidance controller, for a robot at rest looking ahead.
  const mmh::navigation::PohDecision poh =
      mmh::navigation::pohAt(cells_B, s.resolution_m, o, nav.tracking.steering.v_max_mps);
  const std::vector<double>& free_B = poh.free_B;
  const std::vector<uint8_t>& open = poh.open;
  const mmh::navigation::SchmittThresholds& th = poh.thresholds;
  const std::optional<double>& chosen = poh.direction_B_rad;
  char title[160];
  std::snprintf(title, sizeof(title), "polar obstacle histogram at x %.2f, y %.2f, yaw %.0f deg",
                a.pose[0], a.pose[1], a.pose[2]);
  mmh::app::writeImageAtomic(
      a.out, mmh::app::pohPlot(free_B, open, th.high_m, th.low_m, o.poh.window_m, chosen, title));
  int n_open = 0;
  for (const uint8_t b : open) n_open += b;
  std::printf(
      "%zu occupied cells; free ahead %.2f m; %d of %d sectors open (tau_high %.2f m, tau_low "
      "%.2f m); %s; wrote %s\n",
      cells_B.size(), free_B.front(), n_open, o.poh.sectors, th.high_m, th.low_m,
      chosen ? ("chosen " + std::to_string(static_cast<int>(std::lround(mmh::rad2deg(*chosen)))) +
                " deg")
                   .c_str()
             : "nothing open",
      a.out.c_str());
  return kExitOk;
}

void addMap(CLI::App& app, MapArgs& a, CLI::App** info, CLI::App** render, CLI::App** diff,
            CLI::App** poh) {
  auto* map =
      app.add_subcommand("map", "Inspect map dumps: OctoMap .bt, PCD .pcd, map_server .yaml/.pgm");
  map->require_subcommand(1);
  const auto common = [&](CLI::App* c) {
    c->add_option("--cloud-resolution", a.cloud_resolution_m,
                  "Cell size for a PCD cloud's points, m")
        ->check(CLI::Range(0.001, 100.0))
        ->capture_default_str();
  };
  *info = map->add_subcommand("info", "Format, frame, resolution, bounds, cell and point counts");
  (*info)->add_option("file", a.file, "Map file")->required();
  (*info)->add_flag("--json", a.json, "Print JSON");
  common(*info);
  *render = map->add_subcommand("render", "Top view PNG: free white, occupied black, unknown grey");
  (*render)->add_option("file", a.file, "Map file")->required();
  (*render)->add_option("--out", a.out, "PNG to write")->required();
  (*render)->add_option("--trajectory", a.trajectory,
                        "A run's trajectory.csv: its odometry path is drawn over the map");
  (*render)
      ->add_option("--scale", a.scale, "Pixels per cell (0: automatic)")
      ->check(CLI::Range(0, 100));
  common(*render);
  *diff = map->add_subcommand("diff", "Cells that changed state from map A to map B");
  (*diff)->add_option("a", a.file, "Map A")->required();
  (*diff)->add_option("b", a.other, "Map B")->required();
  (*diff)->add_option("--out", a.out, "PNG of the changes");
  (*diff)->add_flag("--json", a.json, "Print JSON");
  (*diff)
      ->add_option("--scale", a.scale, "Pixels per cell (0: automatic)")
      ->check(CLI::Range(0, 100));
  common(*diff);
  *poh = map->add_subcommand(
      "poh", "The polar obstacle histogram of a map at a pose (the paper's Fig. 4) as a PNG");
  (*poh)->add_option("file", a.file, "Map file")->required();
  (*poh)
      ->add_option("--pose", a.pose, "x,y,yaw_deg of the base in the map's frame")
      ->delimiter(',')
      ->expected(3)
      ->required();
  (*poh)->add_option("--out", a.out, "PNG to write")->required();
  (*poh)
      ->add_option("--navigation", a.navigation, "Navigation file (its avoidance section)")
      ->capture_default_str();
  (*poh)->add_option("--robot", a.robot, "Robot file (the footprint)")->capture_default_str();
  common(*poh);
}

int replayCommand(const PipelineArgs& a) {
  // Ctrl-C ends a live replay cleanly: the frames so far are written.
  std::signal(SIGINT, onInterrupt);
  const int n = mmh::app::replaySource(a.input, a.camera, a.perception, a.out, a.max_frames,
                                       a.annotate_every, &g_stop, a.site);
  std::printf("%d frame(s); wrote %s/detections.jsonl\n", n, a.out.c_str());
  return kExitOk;
}

/// `mmh teach`: one taught view of a scenario's workpiece, written atomically.
int teachCommand(const std::string& file, const std::string& view, std::string station,
                 const std::string& out) {
  const mmh::sim::Scenario sc = mmh::sim::loadScenario(file);
  if (view == "dock") {
    if (station.empty())
      station = sc.task.jobs.empty() ? sc.task.goal_station : sc.task.jobs.front().pick_station;
    const mmh::sim::DockTeaching t = mmh::sim::teachDockOffset(sc, station);
    if (!t.offset_B) throw mmh::InputError(file + ": teach: " + t.failure);
    mmh::writeFileAtomic(out, mmh::mission::dockOffsetYaml(*t.offset_B));
    std::printf("mmh: taught the docking's offset at '%s': (%.2f, %.2f) mm in B, written to %s\n",
                station.c_str(), 1e3 * t.offset_B->x(), 1e3 * t.offset_B->y(), out.c_str());
    return kExitOk;
  }
  if (view == "check") {
    const auto r = mmh::sim::teachCheckView(sc);
    if (!r) throw mmh::InputError(file + ": teach: the robot has no carry.check_plate");
    mmh::writeFileAtomic(out, mmh::mission::referenceYaml(*r));
    std::printf(
        "mmh: taught the camera check's view of the deck's check plate: %.1f px at "
        "(%.1f, %.1f) px, written to %s\n",
        r->features[2], r->features[0], r->features[1], out.c_str());
    return kExitOk;
  }
  if (view != "pick" && view != "deck" && station.empty()) {
    if (sc.task.jobs.empty()) {
      throw mmh::InputError(file + ": task: a " + view + " view needs --station (no jobs)");
    }
    station = sc.task.jobs.front().place_station;
  }
  const mmh::manipulation::ServoReference r = view == "pick"   ? mmh::sim::teachReference(sc)
                                              : view == "deck" ? mmh::sim::teachDeckView(sc)
                                              : view == "place"
                                                  ? mmh::sim::teachPlaceView(sc, station)
                                                  : mmh::sim::teachFixturePickView(sc, station);
  mmh::writeFileAtomic(out, mmh::mission::referenceYaml(r));
  std::printf(
      "mmh: taught the %s view of '%s'%s%s: face of %.1f px at (%.1f, %.1f) px, written to %s\n",
      view.c_str(), sc.name.c_str(), station.empty() ? "" : " at ", station.c_str(), r.features[2],
      r.features[0], r.features[1], out.c_str());
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mmh: vision-guided mobile manipulator (simulator, perception, navigation)"};
  app.set_help_all_flag("--help-all", "Help for every subcommand");
  app.require_subcommand(1);
  app.footer("Exit codes: 0 success, 1 mission failed, 2 bad input. Docs: README.md.");
  app.set_version_flag("--version", std::string("mmh ") + mmh::app::version() + " (commit " +
                                        mmh::app::commit() + "), config " + configDir());
  RunArgs ra;
  auto* run = addRun(app, ra);
  CampaignArgs ca;
  auto* campaign = addCampaign(app, ca);
  PipelineArgs pa{"", "", defaultConfig("perception.yaml"), "out/perceive",
                  "", "", defaultConfig("site.yaml")};
  PipelineArgs la{"", "", defaultConfig("perception.yaml"), "out/replay",
                  "", "", defaultConfig("site.yaml")};
  auto* perceive = addPipeline(app, "perceive", "Detect ring and strip marks in one image",
                               "Colour image (png, jpg, ...)",
                               "Output folder for detections.json, annotated.png, mask.png", pa);
  perceive->add_option("--floor-model", pa.floor_model,
                       "Saved floor model (YAML) instead of learning it from the image");
  perceive->add_option("--save-floor-model", pa.save_floor_model,
                       "Write the floor model used to this YAML file");
  auto* replay = addPipeline(
      app, "replay", "Detect marks in every frame of an image folder, a video file or a camera",
      "Image folder, video file, or device index (0, 1, ...)", "Output folder for detections.jsonl",
      la);
  replay->add_option("--max-frames", la.max_frames, "Stop after N frames (0: until the end)")
      ->check(CLI::NonNegativeNumber);
  replay
      ->add_option("--annotate-every", la.annotate_every,
                   "Save every N-th frame annotated (0: none)")
      ->check(CLI::NonNegativeNumber);
  std::string teach_scenario, teach_out = "reference.yaml", teach_view = "pick", teach_station;
  auto* teach = app.add_subcommand(
      "teach",
      "Record a taught view: the camera at the true target location in the simulator (the "
      "paper's teaching box); the scenario's task.reference_file (the pick) or "
      "task.taught_views (a job's views) reads it");
  teach->add_option("scenario", teach_scenario, "Scenario YAML with a workpiece")->required();
  teach->add_option("--out", teach_out, "The reference file to write")->capture_default_str();
  teach
      ->add_option(
          "--view", teach_view,
          "pick (the workpiece on its station), deck (on the base's deck), place (held "
          "over a station's fixture), fixture-pick (resting on a station's fixture), dock (the "
          "docking's look-down offset, the base on a station's docking pose), check (the deck's "
          "check plate from the deck's look: the camera check before each pick and place)")
      ->check(CLI::IsMember({"pick", "deck", "place", "fixture-pick", "dock", "check"}))
      ->capture_default_str();
  teach->add_option("--station", teach_station,
                    "The station of a place, fixture-pick or dock view (default: the first job's "
                    "place; for dock, the first station the task docks at)");
  mmh::app::ServeArgs sa;
  auto* serve = addServe(app, sa);
  mmh::app::SimRobotArgs sra;
  auto* sim_robot = addSimRobot(app, sra);
  mmh::app::DriveArgs da;
  auto* drive = addDrive(app, da);
  MapArgs ma;
  CLI::App *map_info = nullptr, *map_render = nullptr, *map_diff = nullptr, *map_poh = nullptr;
  addMap(app, ma, &map_info, &map_render, &map_diff, &map_poh);
  if (argc >= 2 && argv[1][0] != '-') {
    // A word that is no subcommand: name the ones there are (CLI11 would say one is required).
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands({})) {
      known = known || sub->get_name() == argv[1];
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      std::fprintf(stderr, "mmh: error: unknown subcommand '%s'; the subcommands are: %s\n",
                   argv[1], names.c_str());
      return kExitBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitBadInput;
  }
  try {
    if (*run) return runCommand(ra);
    if (*teach) return teachCommand(teach_scenario, teach_view, teach_station, teach_out);
    if (*campaign) return campaignCommand(ca);
    if (*perceive) return perceiveCommand(pa);
    if (*replay) return replayCommand(la);
    if (*map_info) return mapInfoCommand(ma);
    if (*map_render) return mapRenderCommand(ma);
    if (*map_diff) return mapDiffCommand(ma);
    if (*map_poh) return mapPohCommand(ma);
    if (*serve) return mmh::app::serveCommand(sa, configDir());
    if (*sim_robot) return mmh::app::simRobotCommand(sra);
    if (*drive) return mmh::app::driveCommand(da, configDir());
  } catch (const mmh::InputError& e) {
    std::fprintf(stderr, "mmh: error: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mmh: internal error: %s\n", e.what());
    return kExitInternal;
  }
  return kExitOk;
}
