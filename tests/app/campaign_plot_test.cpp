// campaign.png and a campaign's cost, against values worked out by hand: the columns a campaign's
// figures need, the tolerance drawn where its value lies on the cell's axis, a failed run's dot
// red; missions per CPU-hour and the cost of 10 000 missions.
#include "campaign_plot.hpp"

#include <gtest/gtest.h>

#include "campaign_report.hpp"

namespace mmh::app {
namespace {

sim::CampaignRun arrived(const std::string& scenario, uint64_t seed, double stop_error_m,
                         bool success) {
  sim::CampaignRun run;
  run.scenario = scenario;
  run.seed = seed;
  run.result.outcome = "arrived";
  run.result.success = success;
  run.result.scores.stop_error_m = stop_error_m;
  run.result.scores.rms_lateral_error_after_1m_m = 0.004;
  run.result.sim_time_s = 20.0;
  return run;
}

TEST(CampaignPlot, AColumnPerFigureTheRunsHaveTheToleranceWhereItsValueLies) {
  // Three arrived runs, one out of tolerance (60 mm against 50): the columns are the lateral rms,
  // the stop error along and across and the simulated time (no dock, pick or place).
  const std::vector<sim::CampaignRun> runs = {
      arrived("a", 1, 0.010, true), arrived("a", 2, -0.020, true), arrived("a", 3, 0.060, false)};
  const cv::Mat img = campaignPlot(runs, {"a"}, {{"a", sim::Tolerances{}}});
  EXPECT_EQ(img.cols, 230 + 4 * 210 + 10);
  EXPECT_EQ(img.rows, 34 + 86 + 24);
  // The stop error's cell (the second column): its axis runs from 0 to 1.15 x 60 mm = 69 mm over
  // the cell's width less 12 px; the 50 mm tolerance's dashes lie at 50 / 69 of it.
  const int x0 = 230 + 210 + 6, x1 = 230 + 210 + (210 - 6) - 6;
  const int x_tol = x0 + static_cast<int>(std::lround(50.0 / 69.0 * (x1 - x0)));
  int blue = 0, red = 0;
  for (int y = 34; y < 34 + 86; ++y) {
    const cv::Vec3b p = img.at<cv::Vec3b>(y, x_tol);
    if (p[0] > 150 && p[2] < 60) ++blue;  // BGR (200, 90, 0)
  }
  for (int y = 34; y < 34 + 86; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      if (p[2] > 180 && p[1] < 80 && p[0] < 80) ++red;  // BGR (30, 30, 210)
    }
  }
  EXPECT_GT(blue, 20);
  EXPECT_GT(red, 10);  // the failed run's dot
  // The same runs, the same pixels.
  const cv::Mat again = campaignPlot(runs, {"a"}, {{"a", sim::Tolerances{}}});
  EXPECT_EQ(cv::norm(img, again, cv::NORM_INF), 0.0);
}

TEST(CampaignCost, MissionsPerCpuHourAndTenThousandMissions) {
  // 100 missions in 3600 s of CPU and 1800 s of wall time: 100 per CPU-hour; 10 000 missions are
  // 100 CPU-hours, 10 000 x 18 s = 50 h on one machine, 5 h on ten, 0.5 h on a hundred.
  const nlohmann::json c = campaignCost(100, 3600.0, 1800.0);
  EXPECT_DOUBLE_EQ(c["missions_per_cpu_hour"].get<double>(), 100.0);
  EXPECT_DOUBLE_EQ(c["ten_thousand_missions"]["cpu_hours"].get<double>(), 100.0);
  EXPECT_DOUBLE_EQ(c["ten_thousand_missions"]["wall_hours_on_machines"]["1"].get<double>(), 50.0);
  EXPECT_DOUBLE_EQ(c["ten_thousand_missions"]["wall_hours_on_machines"]["10"].get<double>(), 5.0);
  EXPECT_DOUBLE_EQ(c["ten_thousand_missions"]["wall_hours_on_machines"]["100"].get<double>(), 0.5);
  EXPECT_FALSE(campaignCost(0, 0.0, 0.0).contains("ten_thousand_missions"));
  EXPECT_NE(campaignCostLine(c).find("100 missions per CPU-hour"), std::string::npos);
}

}  // namespace
}  // namespace mmh::app
