#include "campaign_report.hpp"

#include <cstdio>
#include <sstream>

namespace mmh::app {

std::string rerunCommand(const std::string& scenario_file, uint64_t seed, const std::string& out,
                         const std::string& navigation) {
  return "mmh run " + scenario_file + (navigation.empty() ? "" : " --navigation " + navigation) +
         " --seed " + std::to_string(seed) + " --varied --out " + out;
}

std::string safeName(const std::string& name) {
  // "curve_s [navigation_paper]" -> "curve_s_navigation_paper": a folder name without spaces.
  std::string out;
  for (const char c : name) {
    if (c == ']') continue;
    out += (c == ' ' || c == '[' || c == '/') ? '_' : c;
  }
  std::string squeezed;
  for (const char c : out) {
    if (!(c == '_' && !squeezed.empty() && squeezed.back() == '_')) squeezed += c;
  }
  return squeezed;
}

namespace {

std::string failedDir(const CampaignInfo& info, const std::string& name, uint64_t seed) {
  return info.out_dir + "/failed/" + safeName(name) + "_seed" + std::to_string(seed);
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof(b), f, v);
  return b;
}

}  // namespace

namespace {
nlohmann::json jobsJson(const sim::ScenarioStats& s) {
  nlohmann::json a = nlohmann::json::array();
  for (const sim::ScenarioStats::Job& j : s.jobs) {
    a.push_back(
        {{"pick_station", j.pick_station},
         {"place_station", j.place_station},
         {"runs", j.runs},
         {"placed", j.placed},
         {"position_error_m", {{"p50", j.pos_p50_m}, {"p95", j.pos_p95_m}, {"max", j.pos_max_m}}},
         {"angle_error_deg",
          {{"p50", j.ang_p50_deg}, {"p95", j.ang_p95_deg}, {"max", j.ang_max_deg}}}});
  }
  return a;
}
}  // namespace

nlohmann::json campaignJson(const std::vector<sim::ScenarioStats>& stats,
                            const CampaignInfo& info) {
  nlohmann::json j;
  j["seeds"] = info.seeds;
  j["first_seed"] = info.first_seed;
  j["jobs"] = info.jobs;
  j["wall_time_s"] = info.wall_time_s;
  int runs = 0, failed = 0, collided = 0;
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& s : stats) {
    runs += s.runs;
    failed += s.runs - s.successes;
    collided += s.runs_with_collision;
    nlohmann::json f = nlohmann::json::array();
    for (uint64_t seed : s.failed_seeds) {
      const std::string dir = failedDir(info, s.name, seed);
      f.push_back({{"seed", seed},
                   {"report", dir},
                   {"rerun", rerunCommand(s.file, seed, dir, s.navigation)}});
    }
    arr.push_back(
        {{"scenario", s.name},
         {"file", s.file},
         {"runs", s.runs},
         {"successes", s.successes},
         {"verdict_disagreements", s.verdict_disagreements},
         {"success_rate", s.runs ? static_cast<double>(s.successes) / s.runs : 0.0},
         {"success_ci95", {s.success_ci.lo, s.success_ci.hi}},
         {"outcomes", s.outcomes},
         {"runs_with_collision", s.runs_with_collision},
         {"collisions", s.collisions},
         {"min_clearance_m", {{"p5", s.clearance_p5_m}, {"p50", s.clearance_p50_m}}},
         {"rms_lateral_error_m",
          {{"p50", s.lateral_rms_p50_m},
           {"p95", s.lateral_rms_p95_m},
           {"max", s.lateral_rms_max_m}}},
         {"max_lateral_error_m", {{"p95", s.lateral_max_p95_m}}},
         {"after_first_metre",
          {{"rms_lateral_error_m",
            {{"p50", s.after1m_rms_p50_m},
             {"p95", s.after1m_rms_p95_m},
             {"max", s.after1m_rms_max_m}}},
           {"max_lateral_error_m", {{"p95", s.after1m_max_p95_m}, {"max", s.after1m_max_max_m}}}}},
         {"strips_unseen", s.strips_unseen},
         {"navigation_file", s.navigation},
         {"abs_stop_error_m",
          {{"p50", s.stop_error_p50_m}, {"p95", s.stop_error_p95_m}, {"max", s.stop_error_max_m}}},
         {"dock",
          {{"runs", s.dock_runs},
           {"docked", s.docked},
           {"retries", s.dock_retries},
           {"runs_with_retry", s.dock_runs_with_retry},
           {"abs_longitudinal_error_m",
            {{"p50", s.dock_long_p50_m}, {"p95", s.dock_long_p95_m}, {"max", s.dock_long_max_m}}},
           {"abs_lateral_error_m",
            {{"p50", s.dock_lat_p50_m}, {"p95", s.dock_lat_p95_m}, {"max", s.dock_lat_max_m}}},
           {"abs_yaw_error_deg",
            {{"p50", s.dock_yaw_p50_deg},
             {"p95", s.dock_yaw_p95_deg},
             {"max", s.dock_yaw_max_deg}}}}},
         {"grasp",
          {{"runs", s.grasp_runs},
           {"grasped", s.grasped},
           {"method", s.grasp_method},
           {"iterations",
            {{"p50", s.grasp_iter_p50}, {"p95", s.grasp_iter_p95}, {"max", s.grasp_iter_max}}},
           {"position_error_m",
            {{"p50", s.grasp_pos_p50_m}, {"p95", s.grasp_pos_p95_m}, {"max", s.grasp_pos_max_m}}},
           {"angle_error_deg",
            {{"p50", s.grasp_ang_p50_deg},
             {"p95", s.grasp_ang_p95_deg},
             {"max", s.grasp_ang_max_deg}}}}},
         {"place",
          {{"runs", s.place_runs},
           {"placed", s.placed},
           {"position_error_m",
            {{"p50", s.place_pos_p50_m}, {"p95", s.place_pos_p95_m}, {"max", s.place_pos_max_m}}},
           {"angle_error_deg",
            {{"p50", s.place_ang_p50_deg},
             {"p95", s.place_ang_p95_deg},
             {"max", s.place_ang_max_deg}}}}},
         {"jobs", jobsJson(s)},
         {"sim_time_s", {{"p50", s.sim_time_p50_s}}},
         {"wall_time_s", s.wall_time_s},
         {"failed_runs", f}});
  }
  j["scenarios"] = arr;
  j["runs"] = runs;
  j["failed"] = failed;
  j["collided"] = collided;
  j["success"] = failed == 0 && collided == 0;
  return j;
}

std::string campaignMarkdown(const std::vector<sim::ScenarioStats>& stats,
                             const CampaignInfo& info) {
  std::ostringstream os;
  os << "# mmh campaign: " << info.seeds << " seeds from " << info.first_seed << ", " << info.jobs
     << " jobs, " << fmt("%.0f", info.wall_time_s) << " s wall\n\n"
     << "| scenario | success (95% CI) | robot's verdict differs | outcomes | collisions | "
        "clearance p5 | lateral rms "
        "p50 / p95 | after 1 m: rms p50 / p95, max p95 / max | strips unseen | |stop error| p50 "
        "/ p95 / max | sim time p50 | wall |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& s : stats) {
    std::string outcomes;
    for (const auto& [k, n] : s.outcomes) {
      outcomes += (outcomes.empty() ? "" : ", ") + k + " " + std::to_string(n);
    }
    os << "| " << s.name << " | " << s.successes << "/" << s.runs << " ("
       << fmt("%.1f", 100.0 * s.success_ci.lo) << "–" << fmt("%.1f", 100.0 * s.success_ci.hi)
       << "%) | " << s.verdict_disagreements << " | " << outcomes << " | " << s.collisions << " | "
       << fmt("%.2f m", s.clearance_p5_m) << " | " << fmt("%.1f", 1e3 * s.lateral_rms_p50_m)
       << " / " << fmt("%.1f mm", 1e3 * s.lateral_rms_p95_m) << " | "
       << fmt("%.1f", 1e3 * s.after1m_rms_p50_m) << " / " << fmt("%.1f", 1e3 * s.after1m_rms_p95_m)
       << ", " << fmt("%.1f", 1e3 * s.after1m_max_p95_m) << " / "
       << fmt("%.1f mm", 1e3 * s.after1m_max_max_m) << " | " << s.strips_unseen << " | "
       << fmt("%.1f", 1e3 * s.stop_error_p50_m) << " / " << fmt("%.1f", 1e3 * s.stop_error_p95_m)
       << " / " << fmt("%.1f mm", 1e3 * s.stop_error_max_m) << " | "
       << fmt("%.1f s", s.sim_time_p50_s) << " | " << fmt("%.0f s", s.wall_time_s) << " |\n";
  }
  bool docking = false;
  for (const auto& s : stats) docking = docking || s.dock_runs > 0;
  if (docking) {
    os << "\nDocking, against the designated pose (ground truth), over the docked runs:\n\n"
       << "| scenario | docked | runs with a back-up (back-ups) | |longitudinal| p50 / p95 / max | "
          "|lateral| p50 / p95 / max | |yaw| p50 / p95 / max |\n"
       << "|---|---|---|---|---|---|\n";
    for (const auto& s : stats) {
      if (s.dock_runs == 0) continue;
      os << "| " << s.name << " | " << s.docked << "/" << s.dock_runs << " | "
         << s.dock_runs_with_retry << " (" << s.dock_retries << ") | "
         << fmt("%.2f", 1e3 * s.dock_long_p50_m) << " / " << fmt("%.2f", 1e3 * s.dock_long_p95_m)
         << " / " << fmt("%.2f mm", 1e3 * s.dock_long_max_m) << " | "
         << fmt("%.2f", 1e3 * s.dock_lat_p50_m) << " / " << fmt("%.2f", 1e3 * s.dock_lat_p95_m)
         << " / " << fmt("%.2f mm", 1e3 * s.dock_lat_max_m) << " | "
         << fmt("%.3f", s.dock_yaw_p50_deg) << " / " << fmt("%.3f", s.dock_yaw_p95_deg) << " / "
         << fmt("%.3f deg", s.dock_yaw_max_deg) << " |\n";
    }
  }
  bool picking = false;
  for (const auto& s : stats) picking = picking || s.grasp_runs > 0;
  if (picking) {
    os << "\nPick, the tool point at the close against the true grasp pose, over the grasped "
          "runs:\n\n"
       << "| scenario | servo | grasped | looks p50 / p95 / max | position error p50 / p95 / max | "
          "angle error p50 / p95 / max |\n"
       << "|---|---|---|---|---|---|\n";
    for (const auto& s : stats) {
      if (s.grasp_runs == 0) continue;
      os << "| " << s.name << " | " << s.grasp_method << " | " << s.grasped << "/" << s.grasp_runs
         << " | " << fmt("%.0f", s.grasp_iter_p50) << " / " << fmt("%.0f", s.grasp_iter_p95)
         << " / " << fmt("%.0f", s.grasp_iter_max) << " | " << fmt("%.2f", 1e3 * s.grasp_pos_p50_m)
         << " / " << fmt("%.2f", 1e3 * s.grasp_pos_p95_m) << " / "
         << fmt("%.2f mm", 1e3 * s.grasp_pos_max_m) << " | " << fmt("%.2f", s.grasp_ang_p50_deg)
         << " / " << fmt("%.2f", s.grasp_ang_p95_deg) << " / "
         << fmt("%.2f deg", s.grasp_ang_max_deg) << " |\n";
    }
  }
  bool placing = false;
  for (const auto& s : stats) placing = placing || s.place_runs > 0;
  if (placing) {
    os << "\nPlace (transfer jobs), the workpiece at rest against the fixture's designated pose, "
          "over the placed runs:\n\n"
       << "| scenario | placed | position error p50 / p95 / max | yaw error p50 / p95 / max |\n"
       << "|---|---|---|---|\n";
    for (const auto& s : stats) {
      if (s.place_runs == 0) continue;
      os << "| " << s.name << " | " << s.placed << "/" << s.place_runs << " | "
         << fmt("%.2f", 1e3 * s.place_pos_p50_m) << " / " << fmt("%.2f", 1e3 * s.place_pos_p95_m)
         << " / " << fmt("%.2f mm", 1e3 * s.place_pos_max_m) << " | "
         << fmt("%.2f", s.place_ang_p50_deg) << " / " << fmt("%.2f", s.place_ang_p95_deg) << " / "
         << fmt("%.2f deg", s.place_ang_max_deg) << " |\n";
    }
  }
  bool several = false;
  for (const auto& s : stats) several = several || s.jobs.size() > 1;
  if (several) {
    os << "\nPer job (tasks of several jobs), the workpiece at rest against that job's fixture, "
          "over the runs that placed it:\n\n"
       << "| scenario | job | placed | position error p50 / p95 / max | "
          "yaw error p50 / p95 / max |\n"
       << "|---|---|---|---|---|\n";
    for (const auto& s : stats) {
      if (s.jobs.size() < 2) continue;
      for (std::size_t i = 0; i < s.jobs.size(); ++i) {
        const sim::ScenarioStats::Job& j = s.jobs[i];
        os << "| " << s.name << " | " << i + 1 << ": " << j.pick_station << " → " << j.place_station
           << " | " << j.placed << "/" << j.runs << " | " << fmt("%.2f", 1e3 * j.pos_p50_m) << " / "
           << fmt("%.2f", 1e3 * j.pos_p95_m) << " / " << fmt("%.2f mm", 1e3 * j.pos_max_m) << " | "
           << fmt("%.2f", j.ang_p50_deg) << " / " << fmt("%.2f", j.ang_p95_deg) << " / "
           << fmt("%.2f deg", j.ang_max_deg) << " |\n";
      }
    }
  }
  bool any = false;
  for (const auto& s : stats) {
    for (uint64_t seed : s.failed_seeds) {
      if (!any) os << "\nFailed runs (reports kept; each re-runs with its command):\n\n";
      any = true;
      const std::string dir = failedDir(info, s.name, seed);
      os << "- `" << rerunCommand(s.file, seed, dir, s.navigation) << "`\n";
    }
  }
  return os.str();
}

}  // namespace mmh::app
