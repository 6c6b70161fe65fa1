#pragma once

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "mmh/common/io.hpp"
#include "mmh/sim/run.hpp"
#include "mmh/sim/scenario.hpp"

namespace mmh::app {

/// Encodes `image` as PNG and writes it atomically (see writeFileAtomic).
void writeImageAtomic(const std::string& path, const cv::Mat& image);

nlohmann::json summaryJson(const sim::Scenario& sc, const sim::RunResult& r);
std::string trajectoryCsv(const sim::RunResult& r);
/// Path in the world with the marks (left) and heading and lateral error over time (right), as the
/// paper's Fig. 8-9.
cv::Mat trajectoryPlot(const sim::Scenario& sc, const sim::RunResult& r);

}  // namespace mmh::app
