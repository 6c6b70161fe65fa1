#pragma once

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "mission.hpp"

namespace mmh::app {

/// Writes `text` to `path` through a temporary file and a rename, so a reader never sees half a
/// file. Throws InputError when the folder is not writable.
void writeFileAtomic(const std::string& path, const std::string& text);
void writeImageAtomic(const std::string& path, const cv::Mat& image);
/// Creates `dir` (and parents); InputError when that fails.
void ensureDir(const std::string& dir);

nlohmann::json summaryJson(const Scenario& sc, const MissionResult& r);
std::string trajectoryCsv(const MissionResult& r);
/// Path in the world with the marks (left) and heading and lateral error over time (right), as the
/// paper's Fig. 8-9.
cv::Mat trajectoryPlot(const Scenario& sc, const MissionResult& r);

}  // namespace mmh::app
