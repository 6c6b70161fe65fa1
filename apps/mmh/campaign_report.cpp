#include "campaign_report.hpp"

#include <sys/resource.h>

#include <cstdio>
#include <sstream>

#include "mmh/common/error.hpp"
#include "version.hpp"

namespace mmh::app {

std::string rerunCommand(const std::string& scenario_file, uint64_t seed, const std::string& out,
                         const std::string& navigation, const std::string& faults,
                         bool teach_once) {
  return "mmh run " + scenario_file + (navigation.empty() ? "" : " --navigation " + navigation) +
         (faults.empty() ? "" : " --faults " + faults) + " --seed " + std::to_string(seed) +
         " --varied" + (teach_once ? " --teach-once" : "") + " --out " + out;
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

/// A failed run's kept report, relative to the campaign's folder.
std::string failedDir(const std::string& name, uint64_t seed) {
  return "failed/" + safeName(name) + "_seed" + std::to_string(seed);
}

/// Where its re-run command writes (relative to where it is run).
std::string rerunDir(const std::string& name, uint64_t seed) {
  return "out/rerun/" + safeName(name) + "_seed" + std::to_string(seed);
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof(b), f, v);
  return b;
}

/// What the table is computed from, per run (summarize's inputs), and back.
nlohmann::json runRecordJson(const sim::CampaignRun& run) {
  const sim::RunResult& r = run.result;
  nlohmann::json jobs = nlohmann::json::array();
  for (const sim::JobResult& jr : r.jobs) {
    jobs.push_back({{"pick_station", jr.pick_station},
                    {"place_station", jr.place_station},
                    {"placed", jr.placed},
                    {"position_error_m", jr.position_error_m},
                    {"yaw_error_deg", jr.yaw_error_deg}});
  }
  return {{"scenario", run.scenario},
          {"file", run.file},
          {"navigation", run.navigation},
          {"seed", run.seed},
          {"success", r.success},
          {"robot_success", r.robot_success},
          {"outcome", r.outcome},
          {"collisions", r.collisions},
          {"walked_into", r.walked_into},
          {"walked_into_moving", r.walked_into_moving},
          {"protective_stops", r.protective_stops},
          {"faults", r.faults},
          {"sim_time_s", r.sim_time_s},
          {"strips_unseen", r.strips_unseen},
          {"scores",
           {{"min_clearance_m", r.scores.min_clearance_m},
            {"rms_lateral_error_m", r.scores.rms_lateral_error_m},
            {"max_lateral_error_m", r.scores.max_lateral_error_m},
            {"stop_error_m", r.scores.stop_error_m},
            {"stop_lateral_offset_m", r.scores.stop_lateral_offset_m},
            {"rms_lateral_error_after_1m_m", r.scores.rms_lateral_error_after_1m_m},
            {"max_lateral_error_after_1m_m", r.scores.max_lateral_error_after_1m_m}}},
          {"dock",
           {{"attempted", r.dock.attempted},
            {"success", r.dock.success},
            {"retries", r.dock.retries},
            {"longitudinal_error_m", r.dock.longitudinal_error_m},
            {"lateral_error_m", r.dock.lateral_error_m},
            {"yaw_error_deg", r.dock.yaw_error_deg}}},
          {"grasp",
           {{"attempted", r.grasp.attempted},
            {"success", r.grasp.success},
            {"method", r.grasp.method},
            {"iterations", r.grasp.iterations},
            {"position_error_m", r.grasp.position_error_m},
            {"angle_error_deg", r.grasp.angle_error_deg}}},
          {"place",
           {{"attempted", r.place.attempted},
            {"success", r.place.success},
            {"position_error_m", r.place.position_error_m},
            {"yaw_error_deg", r.place.yaw_error_deg}}},
          {"jobs", jobs}};
}

sim::CampaignRun runRecordFromJson(const nlohmann::json& j) {
  sim::CampaignRun run;
  run.scenario = j.at("scenario").get<std::string>();
  run.file = j.at("file").get<std::string>();
  run.navigation = j.at("navigation").get<std::string>();
  run.seed = j.at("seed").get<uint64_t>();
  sim::RunResult& r = run.result;
  r.success = j.at("success").get<bool>();
  r.robot_success = j.at("robot_success").get<bool>();
  r.outcome = j.at("outcome").get<std::string>();
  r.collisions = j.at("collisions").get<int>();
  r.walked_into = j.at("walked_into").get<int>();
  r.walked_into_moving = j.at("walked_into_moving").get<int>();
  r.protective_stops = j.at("protective_stops").get<int>();
  r.faults = j.at("faults").get<std::string>();
  r.sim_time_s = j.at("sim_time_s").get<double>();
  r.strips_unseen = j.at("strips_unseen").get<int>();
  const nlohmann::json& sc = j.at("scores");
  r.scores.min_clearance_m = sc.at("min_clearance_m").get<double>();
  r.scores.rms_lateral_error_m = sc.at("rms_lateral_error_m").get<double>();
  r.scores.max_lateral_error_m = sc.at("max_lateral_error_m").get<double>();
  r.scores.stop_error_m = sc.at("stop_error_m").get<double>();
  r.scores.stop_lateral_offset_m = sc.at("stop_lateral_offset_m").get<double>();
  r.scores.rms_lateral_error_after_1m_m = sc.at("rms_lateral_error_after_1m_m").get<double>();
  r.scores.max_lateral_error_after_1m_m = sc.at("max_lateral_error_after_1m_m").get<double>();
  const nlohmann::json& d = j.at("dock");
  r.dock.attempted = d.at("attempted").get<bool>();
  r.dock.success = d.at("success").get<bool>();
  r.dock.retries = d.at("retries").get<int>();
  r.dock.longitudinal_error_m = d.at("longitudinal_error_m").get<double>();
  r.dock.lateral_error_m = d.at("lateral_error_m").get<double>();
  r.dock.yaw_error_deg = d.at("yaw_error_deg").get<double>();
  const nlohmann::json& g = j.at("grasp");
  r.grasp.attempted = g.at("attempted").get<bool>();
  r.grasp.success = g.at("success").get<bool>();
  r.grasp.method = g.at("method").get<std::string>();
  r.grasp.iterations = g.at("iterations").get<int>();
  r.grasp.position_error_m = g.at("position_error_m").get<double>();
  r.grasp.angle_error_deg = g.at("angle_error_deg").get<double>();
  const nlohmann::json& p = j.at("place");
  r.place.attempted = p.at("attempted").get<bool>();
  r.place.success = p.at("success").get<bool>();
  r.place.position_error_m = p.at("position_error_m").get<double>();
  r.place.yaw_error_deg = p.at("yaw_error_deg").get<double>();
  for (const nlohmann::json& jj : j.at("jobs")) {
    sim::JobResult jr;
    jr.pick_station = jj.at("pick_station").get<std::string>();
    jr.place_station = jj.at("place_station").get<std::string>();
    jr.placed = jj.at("placed").get<bool>();
    jr.position_error_m = jj.at("position_error_m").get<double>();
    jr.yaw_error_deg = jj.at("yaw_error_deg").get<double>();
    r.jobs.push_back(jr);
  }
  return run;
}

}  // namespace

namespace {
nlohmann::json tolerancesJson(const CampaignInfo& info, const std::string& name) {
  const auto it = info.tolerances.find(name);
  const sim::Tolerances t = it == info.tolerances.end() ? sim::Tolerances{} : it->second;
  return {{"stop_m", t.stop_m},
          {"dock_longitudinal_m", t.dock_longitudinal_m},
          {"dock_lateral_m", t.dock_lateral_m},
          {"dock_yaw_deg", t.dock_yaw_deg},
          {"grasp_position_m", t.grasp_position_m},
          {"grasp_angle_deg", t.grasp_angle_deg},
          {"place_position_m", t.place_position_m},
          {"place_angle_deg", t.place_angle_deg}};
}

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

nlohmann::json campaignJson(const std::vector<sim::ScenarioStats>& stats, const CampaignInfo& info,
                            const std::vector<sim::CampaignRun>& runs_done) {
  nlohmann::json j;
  j["mmh"] = {{"version", version()}, {"commit", commit()}};
  j["seeds"] = info.seeds;
  j["first_seed"] = info.first_seed;
  if (info.shard_count > 1) j["shard"] = {{"index", info.shard_index}, {"count", info.shard_count}};
  if (!info.faults_file.empty()) j["faults_file"] = info.faults_file;
  if (info.teach_once) j["teach_once"] = {{"robot_seed", sim::kCommissioningSeed}};
  j["scenario_order"] = info.scenarios;
  int runs = 0, failed = 0, collided = 0;
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& s : stats) {
    runs += s.runs;
    failed += s.runs - s.successes;
    collided += s.runs_with_collision;
    nlohmann::json f = nlohmann::json::array();
    for (uint64_t seed : s.failed_seeds) {
      f.push_back({{"seed", seed},
                   {"report", failedDir(s.name, seed)},
                   {"rerun", rerunCommand(s.file, seed, rerunDir(s.name, seed), s.navigation,
                                          info.faults_file, info.teach_once)}});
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
         {"walked_into", s.walked_into},
         {"walked_into_moving", s.walked_into_moving},
         {"protective_stops", s.protective_stops},
         {"runs_with_faults", s.runs_with_faults},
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
         {"tolerances", tolerancesJson(info, s.name)},
         {"failed_runs", f}});
  }
  j["scenarios"] = arr;
  j["runs"] = runs;
  j["failed"] = failed;
  j["collided"] = collided;
  j["success"] = failed == 0 && collided == 0;
  nlohmann::json records = nlohmann::json::array();
  for (const sim::CampaignRun& run : runs_done) records.push_back(runRecordJson(run));
  j["run_records"] = records;
  return j;
}

nlohmann::json timingJson(const std::vector<sim::ScenarioStats>& stats, const CampaignInfo& info) {
  nlohmann::json per = nlohmann::json::object();
  int missions = 0;
  for (const auto& s : stats) {
    per[s.name] = s.wall_time_s;
    missions += s.runs;
  }
  return {{"jobs", info.jobs},
          {"wall_time_s", info.wall_time_s},
          {"cpu_time_s", info.cpu_time_s},
          {"cost", campaignCost(missions, info.cpu_time_s, info.wall_time_s)},
          {"scenario_wall_time_s", per},
          {"note", "each scenario's wall time is summed over its runs"}};
}

double processCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  const auto s = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  return s(u.ru_utime) + s(u.ru_stime);
}

nlohmann::json campaignCost(int missions, double cpu_time_s, double wall_time_s) {
  nlohmann::json j = {{"missions", missions}, {"cpu_time_s", cpu_time_s}};
  if (missions <= 0 || cpu_time_s <= 0.0) return j;
  j["missions_per_cpu_hour"] = missions / (cpu_time_s / 3600.0);
  constexpr double kMissions = 10000.0;
  nlohmann::json on = nlohmann::json::object();
  for (const int machines : {1, 10, 100}) {
    on[std::to_string(machines)] = kMissions * wall_time_s / missions / machines / 3600.0;
  }
  j["ten_thousand_missions"] = {{"cpu_hours", kMissions * cpu_time_s / missions / 3600.0},
                                {"wall_hours_on_machines", on}};
  return j;
}

std::string campaignCostLine(const nlohmann::json& cost) {
  if (!cost.contains("ten_thousand_missions")) return "no CPU time measured";
  const nlohmann::json& t = cost["ten_thousand_missions"];
  const nlohmann::json& on = t["wall_hours_on_machines"];
  char line[320];
  std::snprintf(line, sizeof(line),
                "%d missions, %.0f s CPU: %.0f missions per CPU-hour; 10 000 missions: %.1f "
                "CPU-hours, %.1f h on 1 machine like this, %.2f h on 10, %.3f h on 100",
                cost["missions"].get<int>(), cost["cpu_time_s"].get<double>(),
                cost["missions_per_cpu_hour"].get<double>(), t["cpu_hours"].get<double>(),
                on["1"].get<double>(), on["10"].get<double>(), on["100"].get<double>());
  return line;
}

std::map<std::string, sim::Tolerances> tolerancesFromJson(const nlohmann::json& campaign,
                                                          const std::string& file) {
  std::map<std::string, sim::Tolerances> out;
  if (!campaign.contains("scenarios") || !campaign["scenarios"].is_array()) {
    throw InputError(file + ": scenarios: missing or not an array");
  }
  for (std::size_t i = 0; i < campaign["scenarios"].size(); ++i) {
    const nlohmann::json& s = campaign["scenarios"][i];
    try {
      const nlohmann::json& t = s.at("tolerances");
      sim::Tolerances tol;
      tol.stop_m = t.at("stop_m").get<double>();
      tol.dock_longitudinal_m = t.at("dock_longitudinal_m").get<double>();
      tol.dock_lateral_m = t.at("dock_lateral_m").get<double>();
      tol.dock_yaw_deg = t.at("dock_yaw_deg").get<double>();
      tol.grasp_position_m = t.at("grasp_position_m").get<double>();
      tol.grasp_angle_deg = t.at("grasp_angle_deg").get<double>();
      tol.place_position_m = t.at("place_position_m").get<double>();
      tol.place_angle_deg = t.at("place_angle_deg").get<double>();
      out[s.at("scenario").get<std::string>()] = tol;
    } catch (const nlohmann::json::exception& e) {
      throw InputError(file + ": scenarios[" + std::to_string(i) + "].tolerances: " + e.what());
    }
  }
  return out;
}

std::vector<sim::CampaignRun> runRecordsFromJson(const nlohmann::json& records,
                                                 const std::string& file) {
  std::vector<sim::CampaignRun> out;
  if (!records.is_array()) throw InputError(file + ": run_records: not an array");
  for (std::size_t i = 0; i < records.size(); ++i) {
    try {
      out.push_back(runRecordFromJson(records[i]));
    } catch (const nlohmann::json::exception& e) {
      throw InputError(file + ": run_records[" + std::to_string(i) + "]: " + e.what());
    }
  }
  return out;
}

std::string campaignMarkdown(const std::vector<sim::ScenarioStats>& stats,
                             const CampaignInfo& info) {
  std::ostringstream os;
  os << "# mmh campaign: " << info.seeds << " seeds from " << info.first_seed;
  if (info.shard_count > 1) os << ", shard " << info.shard_index << "/" << info.shard_count;
  if (info.teach_once) {
    os << "; one robot (seed " << sim::kCommissioningSeed
       << "'s mount and plant), taught once, every seed's conditions on it";
  }
  os << "\n\n"
     << "| scenario | success (95% CI) | robot's verdict differs | outcomes | collisions | "
        "clearance p5 | lateral rms "
        "p50 / p95 | after 1 m: rms p50 / p95, max p95 / max | strips unseen | |stop error| p50 "
        "/ p95 / max | sim time p50 |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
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
       << fmt("%.1f s", s.sim_time_p50_s) << " |\n";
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
  if (!info.faults_file.empty()) {
    os << "\nFaults drawn per seed from " << info.faults_file
       << ": runs with a fault, the protective field's stops, and contacts people made that the "
          "robot's motion did not cause (not in the collisions above): the robot stood or moved "
          "away, or it closed in too but slower than they walked (of them, the last column):\n\n"
       << "| scenario | runs with faults | protective stops | walked into the robot | of them, "
          "the robot closing in slower |\n"
       << "|---|---|---|---|---|\n";
    for (const auto& s : stats) {
      os << "| " << s.name << " | " << s.runs_with_faults << "/" << s.runs << " | "
         << s.protective_stops << " | " << s.walked_into << " | " << s.walked_into_moving << " |\n";
    }
  }
  bool any = false;
  for (const auto& s : stats) {
    for (uint64_t seed : s.failed_seeds) {
      if (!any) os << "\nFailed runs (reports kept; each re-runs with its command):\n\n";
      any = true;
      os << "- `"
         << rerunCommand(s.file, seed, rerunDir(s.name, seed), s.navigation, info.faults_file,
                         info.teach_once)
         << "` (report kept in " << failedDir(s.name, seed) << ")\n";
    }
  }
  return os.str();
}

}  // namespace mmh::app
