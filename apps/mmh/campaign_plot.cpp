#include "campaign_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace mmh::app {

namespace {

using Value = std::optional<double>;

constexpr int kLabelWidth = 230;  ///< the scenario names' column
constexpr int kCellWidth = 210, kCellHeight = 86, kHeader = 34;

std::string label(double v) {
  char t[32];
  std::snprintf(t, sizeof(t), "%.3g", v);
  return t;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// One cell: the runs' values as dots along x (from 0 to a little past the largest of the values
/// and the tolerance), each on its own height within the cell so that equal values stay apart.
void drawCell(cv::Mat& img, const cv::Rect& box, const std::vector<std::pair<double, bool>>& dots,
              Value tolerance) {
  const cv::Scalar ink(40, 40, 40), grid(215, 215, 215);
  cv::rectangle(img, box, grid, 1);
  if (dots.empty()) return;
  double top = tolerance ? *tolerance : 0.0;
  std::vector<double> values;
  for (const auto& d : dots) {
    top = std::max(top, d.first);
    values.push_back(d.first);
  }
  top = top > 0.0 ? 1.15 * top : 1.0;
  const int x0 = box.x + 6, x1 = box.x + box.width - 6;
  const int y0 = box.y + 8, y1 = box.y + box.height - 20;
  const auto px = [&](double v) {
    return x0 + static_cast<int>(std::lround(std::clamp(v / top, 0.0, 1.0) * (x1 - x0)));
  };
  cv::line(img, {x0, y1 + 2}, {x1, y1 + 2}, ink, 1);
  cv::putText(img, "0", {x0 - 2, y1 + 15}, cv::FONT_HERSHEY_SIMPLEX, 0.35, ink, 1, cv::LINE_AA);
  const std::string end = label(top);
  cv::putText(img, end, {x1 - 7 * static_cast<int>(end.size()), y1 + 15}, cv::FONT_HERSHEY_SIMPLEX,
              0.35, ink, 1, cv::LINE_AA);
  if (tolerance) {
    const int x = px(*tolerance);
    for (int y = y0; y < y1; y += 6)
      cv::line(img, {x, y}, {x, std::min(y + 3, y1)}, {200, 90, 0}, 2);
    cv::putText(img, label(*tolerance), {x + 3, y0 + 8}, cv::FONT_HERSHEY_SIMPLEX, 0.35,
                {200, 90, 0}, 1, cv::LINE_AA);
  }
  const int n = static_cast<int>(dots.size());
  for (int i = 0; i < n; ++i) {
    // Heights by the golden ratio's multiples: spread evenly, whatever the number of runs.
    const double f = std::fmod(0.5 + i * 0.6180339887, 1.0);
    const int y = y0 + 3 + static_cast<int>(std::lround(f * (y1 - y0 - 6)));
    const cv::Scalar c = dots[static_cast<std::size_t>(i)].second ? cv::Scalar(40, 150, 40)
                                                                  : cv::Scalar(30, 30, 210);
    cv::circle(img, {px(dots[static_cast<std::size_t>(i)].first), y}, 3, c, cv::FILLED,
               cv::LINE_AA);
  }
  const int xm = px(median(values));
  cv::line(img, {xm, y1 - 4}, {xm, y1 + 6}, ink, 2);
}

}  // namespace

const std::vector<CampaignFigure>& campaignFigures() {
  static const std::vector<CampaignFigure> figures = {
      {"lateral rms after 1 m, mm",
       [](const sim::RunResult& r) -> Value { return 1e3 * r.scores.rms_lateral_error_after_1m_m; },
       [](const sim::Tolerances&) -> Value { return std::nullopt; }},
      {"|stop error|, mm",
       [](const sim::RunResult& r) -> Value {
         if (r.outcome != "arrived") return std::nullopt;
         return 1e3 * std::abs(r.scores.stop_error_m);
       },
       [](const sim::Tolerances& t) -> Value { return 1e3 * t.stop_m; }},
      {"|stop lateral|, mm",
       [](const sim::RunResult& r) -> Value {
         if (r.outcome != "arrived") return std::nullopt;
         return 1e3 * std::abs(r.scores.stop_lateral_offset_m);
       },
       [](const sim::Tolerances& t) -> Value { return 1e3 * t.stop_m; }},
      {"dock |longitudinal|, mm",
       [](const sim::RunResult& r) -> Value {
         if (!r.dock.success) return std::nullopt;
         return 1e3 * std::abs(r.dock.longitudinal_error_m);
       },
       [](const sim::Tolerances& t) -> Value { return 1e3 * t.dock_longitudinal_m; }},
      {"dock |lateral|, mm",
       [](const sim::RunResult& r) -> Value {
         if (!r.dock.success) return std::nullopt;
         return 1e3 * std::abs(r.dock.lateral_error_m);
       },
       [](const sim::Tolerances& t) -> Value { return 1e3 * t.dock_lateral_m; }},
      {"dock |yaw|, deg",
       [](const sim::RunResult& r) -> Value {
         if (!r.dock.success) return std::nullopt;
         return std::abs(r.dock.yaw_error_deg);
       },
       [](const sim::Tolerances& t) -> Value { return t.dock_yaw_deg; }},
      {"pick position, mm",
       [](const sim::RunResult& r) -> Value {
         if (!r.grasp.success) return std::nullopt;
         return 1e3 * r.grasp.position_error_m;
       },
       [](const sim::Tolerances& t) -> Value { return 1e3 * t.grasp_position_m; }},
      {"pick angle, deg",
       [](const sim::RunResult& r) -> Value {
         if (!r.grasp.success) return std::nullopt;
         return r.grasp.angle_error_deg;
       },
       [](const sim::Tolerances& t) -> Value { return t.grasp_angle_deg; }},
      {"pick looks",
       [](const sim::RunResult& r) -> Value {
         if (!r.grasp.attempted) return std::nullopt;
         return static_cast<double>(r.grasp.iterations);
       },
       [](const sim::Tolerances&) -> Value { return std::nullopt; }},
      {"place position, mm",
       [](const sim::RunResult& r) -> Value {
         if (!r.place.success) return std::nullopt;
         return 1e3 * r.place.position_error_m;
       },
       [](const sim::Tolerances& t) -> Value { return 1e3 * t.place_position_m; }},
      {"place yaw, deg",
       [](const sim::RunResult& r) -> Value {
         if (!r.place.success) return std::nullopt;
         return std::abs(r.place.yaw_error_deg);
       },
       [](const sim::Tolerances& t) -> Value { return t.place_angle_deg; }},
      {"sim time, s", [](const sim::RunResult& r) -> Value { return r.sim_time_s; },
       [](const sim::Tolerances&) -> Value { return std::nullopt; }},
  };
  return figures;
}

cv::Mat campaignPlot(const std::vector<sim::CampaignRun>& runs,
                     const std::vector<std::string>& order,
                     const std::map<std::string, sim::Tolerances>& tolerances) {
  const auto& figures = campaignFigures();
  // The columns: the figures some run has.
  std::vector<std::size_t> columns;
  for (std::size_t f = 0; f < figures.size(); ++f) {
    for (const sim::CampaignRun& run : runs) {
      if (figures[f].value(run.result)) {
        columns.push_back(f);
        break;
      }
    }
  }
  const int rows = static_cast<int>(order.size());
  const int width = kLabelWidth + static_cast<int>(columns.size()) * kCellWidth + 10;
  const int height = kHeader + std::max(1, rows) * kCellHeight + 24;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar ink(40, 40, 40);
  for (std::size_t c = 0; c < columns.size(); ++c) {
    cv::putText(img, figures[columns[c]].title,
                {kLabelWidth + static_cast<int>(c) * kCellWidth + 4, kHeader - 12},
                cv::FONT_HERSHEY_SIMPLEX, 0.42, ink, 1, cv::LINE_AA);
  }
  for (int row = 0; row < rows; ++row) {
    const std::string& name = order[static_cast<std::size_t>(row)];
    const int y = kHeader + row * kCellHeight;
    int n = 0, ok = 0;
    for (const sim::CampaignRun& run : runs) {
      if (run.scenario != name) continue;
      ++n;
      ok += run.result.success ? 1 : 0;
    }
    cv::putText(img, name.substr(0, 30), {6, y + kCellHeight / 2 - 4}, cv::FONT_HERSHEY_SIMPLEX,
                0.45, ink, 1, cv::LINE_AA);
    cv::putText(img, std::to_string(ok) + "/" + std::to_string(n) + " succeeded",
                {6, y + kCellHeight / 2 + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {110, 110, 110}, 1,
                cv::LINE_AA);
    const auto t = tolerances.find(name);
    const sim::Tolerances tol = t == tolerances.end() ? sim::Tolerances{} : t->second;
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const CampaignFigure& fig = figures[columns[c]];
      std::vector<std::pair<double, bool>> dots;
      for (const sim::CampaignRun& run : runs) {
        if (run.scenario != name) continue;
        if (const Value v = fig.value(run.result)) dots.emplace_back(*v, run.result.success);
      }
      const cv::Rect box(kLabelWidth + static_cast<int>(c) * kCellWidth, y, kCellWidth - 6,
                         kCellHeight - 6);
      drawCell(img, box, dots, dots.empty() ? std::nullopt : fig.tolerance(tol));
    }
  }
  cv::putText(img,
              "one dot per run (green: succeeded, red: not); black tick: median; blue dashes: "
              "the task's tolerance",
              {6, height - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {110, 110, 110}, 1, cv::LINE_AA);
  return img;
}

}  // namespace mmh::app
