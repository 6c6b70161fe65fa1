#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mmh/scenario/campaign.hpp"

namespace mmh::app {

struct CampaignInfo {
  int seeds = 0;
  uint64_t first_seed = 1;
  int jobs = 1;
  double wall_time_s = 0.0;
  std::string out_dir;
  std::vector<std::string> scenarios;  ///< the scenario names, in the campaign's order
  int shard_index = 0, shard_count = 1;
  std::string faults_file;  ///< the fault profile (--faults), or empty
  bool teach_once = false;  ///< one robot taught once for all seeds (--teach-once)
  /// Each scenario's grading tolerances (by name): in campaign.json, and drawn in campaign.png.
  std::map<std::string, sim::Tolerances> tolerances;
  double cpu_time_s = 0.0;  ///< the process's user + system time over the runs
};

/// The process's CPU time so far (user + system, every thread), s.
double processCpuSeconds();
/// What a campaign costs: its missions, CPU time and missions per CPU-hour, and what 10 000
/// missions would take in CPU-hours and in hours on 1, 10 and 100 machines like this one (at the
/// campaign's wall time per mission, with its jobs).
nlohmann::json campaignCost(int missions, double cpu_time_s, double wall_time_s);
/// campaignCost as one line for the console.
std::string campaignCostLine(const nlohmann::json& cost);
/// The tolerances of each scenario in a campaign.json (`scenarios[].tolerances`).
std::map<std::string, sim::Tolerances> tolerancesFromJson(const nlohmann::json& campaign,
                                                          const std::string& file);

/// The command that re-runs one campaign run, with the same seed and variations (`out`: where it
/// writes its report).
std::string rerunCommand(const std::string& scenario_file, uint64_t seed, const std::string& out,
                         const std::string& navigation = "", const std::string& faults = "",
                         bool teach_once = false);
/// A scenario's name as a folder name: "curve_s [navigation_paper]" -> "curve_s_navigation_paper".
std::string safeName(const std::string& name);

/// campaign.json: the table's figures and every run's record (what the table is computed from),
/// nothing of the machine it ran on (jobs, wall times: timingJson), so that the shards of a
/// campaign merge into the same file, byte for byte, as the campaign run in one piece.
nlohmann::json campaignJson(const std::vector<sim::ScenarioStats>& stats, const CampaignInfo& info,
                            const std::vector<sim::CampaignRun>& runs);
/// timing.json: the jobs and the wall times (the campaign's, each scenario's summed over its runs).
nlohmann::json timingJson(const std::vector<sim::ScenarioStats>& stats, const CampaignInfo& info);
/// The run records of a campaign.json read back (`mmh campaign merge`); InputError naming the
/// file and the key for anything missing or of the wrong type.
std::vector<sim::CampaignRun> runRecordsFromJson(const nlohmann::json& records,
                                                 const std::string& file);
/// A Markdown table per scenario, as in the README.
std::string campaignMarkdown(const std::vector<sim::ScenarioStats>& stats,
                             const CampaignInfo& info);

}  // namespace mmh::app
