#pragma once
// campaign.png: per scenario, the distributions of a campaign's figures, one dot per run, with
// the task's tolerance drawn in.

#include <map>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "mmh/scenario/campaign.hpp"
#include "mmh/scenario/scenario.hpp"

namespace mmh::app {

/// One figure of a run, as campaign.png plots it.
struct CampaignFigure {
  std::string title;  ///< with its unit, e.g. "|stop error| mm"
  /// The value in the plotted unit, or nullopt where the run has none (no dock, not arrived).
  std::optional<double> (*value)(const sim::RunResult& r);
  /// The tolerance the grade holds it to (the scenario's `tolerances:`) in the plotted unit, or
  /// nullopt where there is none.
  std::optional<double> (*tolerance)(const sim::Tolerances& t);
};

/// The figures campaign.png can show, in its columns' order: lateral rms after the first metre,
/// |stop error| along and across (arrived runs), docking |longitudinal|, |lateral|, |yaw| (docked
/// runs), pick position and angle and looks (grasped runs), place position and angle (placed runs),
/// simulated time.
const std::vector<CampaignFigure>& campaignFigures();

/// The sheet: a row per scenario (in `order`), a column per figure any run of the campaign has; in
/// each cell one dot per run at its value (green when the run succeeded, red when not), the median
/// as a black tick and the scenario's tolerance as a blue line. `tolerances` by scenario name
/// (the defaults for a name not in it). Deterministic: the same runs give the same pixels.
cv::Mat campaignPlot(const std::vector<sim::CampaignRun>& runs,
                     const std::vector<std::string>& order,
                     const std::map<std::string, sim::Tolerances>& tolerances);

}  // namespace mmh::app
