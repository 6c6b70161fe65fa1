#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "mmh/scenario/faults.hpp"
#include "mmh/scenario/run.hpp"
#include "mmh/scenario/scenario.hpp"

namespace mmh::sim {

/// The scenario copy a campaign runs for one seed: the seed, and every variation the scenario
/// declares drawn from it (start pose, obstacles, illumination, slip, noise, hand-eye error).
/// Deterministic: the same scenario and seed give the same copy.
Scenario varied(const Scenario& scenario, uint64_t seed);

/// One robot, commissioned once (CampaignOptions::teach_once, `mmh run --varied --teach-once`):
/// the robot is the one seed kCommissioningSeed draws (its camera mount and its plant: arm,
/// wheels, lens), taught once on it under that seed's conditions (light, start, noise, the
/// person's placing error); each seed's run keeps its own conditions (start, light, slip, noise,
/// frame drops, obstacles, wear, faults) on that robot.
inline constexpr uint64_t kCommissioningSeed = 0;
/// `run` on the robot of `robot`: its hand-eye error and plant in place of the run's.
Scenario onRobot(const Scenario& run, const Scenario& robot);
/// A scenario's one robot (varied by kCommissioningSeed) and what commissioning taught it there.
struct TaughtRobot {
  Scenario robot;
  Commissioning taught;
};
TaughtRobot teachOnce(const Scenario& scenario);

/// A binomial proportion's 95% confidence interval (Wilson score), for k successes of n.
struct Interval {
  double lo = 0.0, hi = 1.0;
};
Interval wilson(int k, int n, double z = 1.959964);

/// The p-th percentile (0..100) with linear interpolation between order statistics; 0 when empty.
double percentile(std::vector<double> values, double p);

struct CampaignRun {
  std::string scenario;  ///< name
  std::string file;
  std::string navigation;  ///< the navigation file given in place of the scenario's own, if any
  uint64_t seed = 0;
  RunResult result;   ///< without its per-cycle samples (they are handed to on_result)
  std::string error;  ///< what the run threw (outcome input_refused / internal_error)
};

struct CampaignOptions {
  int seeds = 20;
  uint64_t first_seed = 1;
  int jobs = 2;  ///< missions run in parallel
  /// One of shard_count disjoint slices of the seeds: the i-th seed of each scenario (from 0)
  /// runs when i % shard_count == shard_index. Shards of one campaign merge into its table.
  int shard_index = 0, shard_count = 1;
  /// Faults drawn per seed into every scenario (on top of its variations); nullptr: none.
  const FaultProfile* faults = nullptr;
  /// One robot taught once per scenario for all the seeds (kCommissioningSeed), not a robot of
  /// its own taught in each run.
  bool teach_once = false;
  /// After each run (from the worker that ran it, one call at a time): the run's varied scenario
  /// and its full result, e.g. to keep the reports of failed runs.
  std::function<void(const Scenario&, const RunResult&)> on_result;
  /// Progress: runs done, runs in all, runs failed so far.
  std::function<void(int, int, int)> on_progress;
};

/// Runs every scenario over `seeds` seeds (the shard's slice of them); the runs come back
/// ordered by scenario, then seed.
std::vector<CampaignRun> runCampaign(const std::vector<Scenario>& scenarios,
                                     const CampaignOptions& options);

/// What a campaign says about one scenario.
struct ScenarioStats {
  std::string name, file, navigation;
  int runs = 0, successes = 0;
  /// Runs where the robot's own verdict and the ground-truth grade differ (the robot reported
  /// success out of tolerance, or the other way).
  int verdict_disagreements = 0;
  Interval success_ci;
  std::map<std::string, int> outcomes;
  int runs_with_collision = 0;
  int collisions = 0;
  int walked_into = 0;         ///< contacts people made that the robot's motion did not cause
  int walked_into_moving = 0;  ///< of those, with the robot closing in too (slower than them)
  int protective_stops = 0;    ///< summed over the runs
  int runs_with_faults = 0;    ///< runs a fault profile injected something into
  /// Percentiles over the runs: p5/p50 of clearance; p50/p95/max of the others.
  double clearance_p5_m = 0, clearance_p50_m = 0;
  double lateral_rms_p50_m = 0, lateral_rms_p95_m = 0, lateral_rms_max_m = 0;
  double lateral_max_p95_m = 0;
  /// After the first metre (the curve scores): rms p50 / p95 / max, max p95 / max.
  double after1m_rms_p50_m = 0, after1m_rms_p95_m = 0, after1m_rms_max_m = 0;
  double after1m_max_p95_m = 0, after1m_max_max_m = 0;
  int strips_unseen = 0;  ///< summed over the runs
  double stop_error_p50_m = 0, stop_error_p95_m = 0, stop_error_max_m = 0;  ///< |error|, arrived
  /// Docking (runs that started positioning): docked runs, back-ups, and over the docked runs
  /// the |errors| against the designated pose (ground truth): p50 / p95 / max.
  int dock_runs = 0, docked = 0, dock_retries = 0, dock_runs_with_retry = 0;
  double dock_long_p50_m = 0, dock_long_p95_m = 0, dock_long_max_m = 0;
  double dock_lat_p50_m = 0, dock_lat_p95_m = 0, dock_lat_max_m = 0;
  double dock_yaw_p50_deg = 0, dock_yaw_p95_deg = 0, dock_yaw_max_deg = 0;
  /// The pick (runs that started it): grasped runs, and over them the looks and the tool point's
  /// error against the true grasp pose: p50 / p95 / max.
  int grasp_runs = 0, grasped = 0;
  double grasp_iter_p50 = 0, grasp_iter_p95 = 0, grasp_iter_max = 0;
  double grasp_pos_p50_m = 0, grasp_pos_p95_m = 0, grasp_pos_max_m = 0;
  double grasp_ang_p50_deg = 0, grasp_ang_p95_deg = 0, grasp_ang_max_deg = 0;
  std::string grasp_method;
  /// The place of a transfer job (runs that started it): placed runs, and over them the
  /// workpiece's rest against the fixture's designated pose: p50 / p95 / max.
  int place_runs = 0, placed = 0;
  double place_pos_p50_m = 0, place_pos_p95_m = 0, place_pos_max_m = 0;
  double place_ang_p50_deg = 0, place_ang_p95_deg = 0, place_ang_max_deg = 0;
  /// Per job of the task, in order (several jobs: the place figures above are the last job's).
  struct Job {
    std::string pick_station, place_station;
    int runs = 0, placed = 0;
    double pos_p50_m = 0, pos_p95_m = 0, pos_max_m = 0;
    double ang_p50_deg = 0, ang_p95_deg = 0, ang_max_deg = 0;
  };
  std::vector<Job> jobs;
  double sim_time_p50_s = 0;
  double wall_time_s = 0;  ///< summed over the runs
  std::vector<uint64_t> failed_seeds;
};

std::vector<ScenarioStats> summarize(const std::vector<CampaignRun>& runs);

}  // namespace mmh::sim
