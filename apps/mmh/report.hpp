#pragma once

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "mmh/common/io.hpp"
#include "mmh/scenario/run.hpp"
#include "mmh/scenario/scenario.hpp"

namespace mmh::app {

/// Encodes `image` as PNG and writes it atomically (see writeFileAtomic).
void writeImageAtomic(const std::string& path, const cv::Mat& image);

nlohmann::json summaryJson(const sim::Scenario& sc, const sim::RunResult& r);
std::string trajectoryCsv(const sim::RunResult& r);
/// Path in the world with the marks (left) and heading and lateral error over time (right), as the
/// paper's Fig. 8-9.
cv::Mat trajectoryPlot(const sim::Scenario& sc, const sim::RunResult& r);

/// Docking (the paper's Fig. 9): the last look-down frame with the docking mark and the measured
/// pose, B's path in the designated docking frame (back-ups in red), heading and lateral error
/// over the positioning time with its stages.
cv::Mat dockPlot(const sim::Scenario& sc, const sim::RunResult& r);

/// The pick's approach as the paper's Fig. 10(a)-(f): six views from the servo's looks (first,
/// evenly between, converged) and the view before the fingers closed, with the behaviour and
/// look number on each.
cv::Mat approachSheet(const sim::RunResult& r);
/// The six feature errors over the looks, each relative to its fine threshold's scale.
cv::Mat featureErrorPlot(const sim::RunResult& r);
/// A serving robot's resident memory (MB) after each order it finished: the soak's plot.
cv::Mat memoryPlot(const std::vector<double>& rss_mb);

/// The paper's Fig. 4: the polar obstacle histogram's free distance per sector (base frame,
/// -180..180 deg, 0 ahead), the Schmitt trigger's tau_high and tau_low, the binary state below
/// (open green, blocked red) and the chosen direction (when there is one).
cv::Mat pohPlot(const std::vector<double>& free_m, const std::vector<uint8_t>& open,
                double tau_high_m, double tau_low_m, double window_m,
                std::optional<double> chosen_B_rad, const std::string& title);

}  // namespace mmh::app
