#pragma once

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
};

/// The command that re-runs one campaign run, with the same seed and variations.
std::string rerunCommand(const std::string& scenario_file, uint64_t seed, const std::string& out,
                         const std::string& navigation = "");
/// A scenario's name as a folder name: "curve_s [navigation_paper]" -> "curve_s_navigation_paper".
std::string safeName(const std::string& name);

nlohmann::json campaignJson(const std::vector<sim::ScenarioStats>& stats, const CampaignInfo& info);
/// A Markdown table per scenario, as in the README.
std::string campaignMarkdown(const std::vector<sim::ScenarioStats>& stats,
                             const CampaignInfo& info);

}  // namespace mmh::app
