#include "mmh/scenario/campaign.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <opencv2/core/utility.hpp>
#include <random>
#include <thread>

#include "mmh/common/error.hpp"

namespace mmh::sim {

namespace {

double jitter(std::mt19937_64& rng, double half_range) {
  if (half_range <= 0.0) return 0.0;
  return std::uniform_real_distribution<double>(-half_range, half_range)(rng);
}

double within(std::mt19937_64& rng, const Range& r, double nominal) {
  if (!r.set) return nominal;
  return std::uniform_real_distribution<double>(r.lo, r.hi)(rng);
}

}  // namespace

Scenario varied(const Scenario& sc, uint64_t seed) {
  Scenario v = sc;
  v.sim.seed = seed;
  // A stream of its own, so the variations do not shift the simulator's noise and slip.
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ULL ^ 0x7661726961746573ULL);
  const Variations& var = sc.variations;
  v.X_WB0.x += jitter(rng, var.start_xy_m);
  v.X_WB0.y += jitter(rng, var.start_xy_m);
  v.X_WB0.yaw += deg2rad(jitter(rng, var.start_yaw_deg));
  for (Solid& s : v.world.solids) {
    if (s.is_station) continue;
    s.X_WS.x += jitter(rng, var.obstacle_xy_m);
    s.X_WS.y += jitter(rng, var.obstacle_xy_m);
  }
  v.world.illumination = within(rng, var.illumination, v.world.illumination);
  v.sim.wheel_slip_sigma = within(rng, var.wheel_slip_sigma, v.sim.wheel_slip_sigma);
  v.sim.camera_noise_sigma = within(rng, var.camera_noise_sigma, v.sim.camera_noise_sigma);
  v.sim.sensor.frame_drop_rate = within(rng, var.frame_drop_rate, v.sim.sensor.frame_drop_rate);
  if (var.hand_eye_xyz_m > 0.0 || var.hand_eye_rpy_deg > 0.0) {
    // One draw per statement: the order of a call's arguments is unspecified (GCC and Clang
    // evaluate them in opposite orders, and a seed drew different mounts in the two builds).
    // z, y, x: the order the GCC builds drew them in, so their campaigns are unchanged.
    const double pz = jitter(rng, var.hand_eye_xyz_m);
    const double py = jitter(rng, var.hand_eye_xyz_m);
    const double px = jitter(rng, var.hand_eye_xyz_m);
    const Eigen::Vector3d p(px, py, pz);
    const double r = deg2rad(jitter(rng, var.hand_eye_rpy_deg));
    const double pi = deg2rad(jitter(rng, var.hand_eye_rpy_deg));
    const double y = deg2rad(jitter(rng, var.hand_eye_rpy_deg));
    v.sim.hand_eye_error = makePose(p, r, pi, y);
  }
  if (var.hand_eye_offset_m > 0.0 || var.hand_eye_angle_deg > 0.0) {
    // A mount error of a set size in a direction drawn per seed.
    std::normal_distribution<double> g(0.0, 1.0);
    const auto unit = [&] {
      const double z = g(rng);  // one draw per statement, z first (as above)
      const double y = g(rng);
      const double x = g(rng);
      const Eigen::Vector3d u(x, y, z);
      return Eigen::Vector3d(u / std::max(1e-12, u.norm()));
    };
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = var.hand_eye_offset_m * unit();
    X.linear() = Eigen::AngleAxisd(deg2rad(var.hand_eye_angle_deg), unit()).toRotationMatrix();
    v.sim.hand_eye_error = X;
  }
  // The plant, drawn last so the draws above are those of a scenario without it.
  Plant& p = v.sim.plant;
  const int dof = sc.robot.arm.dof();
  if (var.plant_joint_zero_deg > 0.0) {
    p.arm.joint_zero_offset_rad.assign(static_cast<std::size_t>(dof), 0.0);
    for (double& q : p.arm.joint_zero_offset_rad)
      q = deg2rad(jitter(rng, var.plant_joint_zero_deg));
  }
  if (var.plant_link_length_m > 0.0) {
    p.arm.link_length_error_m.assign(static_cast<std::size_t>(dof), 0.0);
    for (double& e : p.arm.link_length_error_m) e = jitter(rng, var.plant_link_length_m);
  }
  if (var.plant_wheel_radius > 0.0) {
    p.base.wheel_radius_error_left = jitter(rng, var.plant_wheel_radius);
    p.base.wheel_radius_error_right = jitter(rng, var.plant_wheel_radius);
  }
  if (var.plant_wheel_separation > 0.0) {
    p.base.wheel_separation_error = jitter(rng, var.plant_wheel_separation);
  }
  if (var.plant_focal > 0.0) p.camera.focal_error = jitter(rng, var.plant_focal);
  if (var.plant_principal_point_px > 0.0) {
    const double cx = jitter(rng, var.plant_principal_point_px);
    const double cy = jitter(rng, var.plant_principal_point_px);
    p.camera.principal_point_error_px = {cx, cy};
  }
  // The marks' wear last of all (the scuffs themselves are drawn from the run's seed).
  v.world.mark_wear = within(rng, var.mark_wear, v.world.mark_wear);
  // The plant's dynamics after it (each key draws only when set).
  p.arm.tracking_lag_s = within(rng, var.plant_tracking_lag_s, p.arm.tracking_lag_s);
  p.arm.ring_rad = deg2rad(within(rng, var.plant_ring_deg, rad2deg(p.arm.ring_rad)));
  p.base.tilt_rad_per_m =
      deg2rad(within(rng, var.plant_tilt_deg_per_m, rad2deg(p.base.tilt_rad_per_m)));
  p.base.caster_swivel_rad =
      deg2rad(within(rng, var.plant_caster_swivel_deg, rad2deg(p.base.caster_swivel_rad)));
  p.camera.response_gamma = within(rng, var.plant_response_gamma, p.camera.response_gamma);
  return v;
}

Scenario onRobot(const Scenario& run, const Scenario& robot) {
  Scenario v = run;
  v.sim.hand_eye_error = robot.sim.hand_eye_error;
  v.sim.plant = robot.sim.plant;
  return v;
}

TaughtRobot teachOnce(const Scenario& scenario) {
  TaughtRobot t;
  t.robot = varied(scenario, kCommissioningSeed);
  t.taught = commission(t.robot);
  return t;
}

Interval wilson(int k, int n, double z) {
  if (n <= 0) return {0.0, 1.0};
  const double p = static_cast<double>(k) / n, z2 = z * z;
  const double denom = 1.0 + z2 / n;
  const double centre = (p + z2 / (2.0 * n)) / denom;
  const double half = z * std::sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n)) / denom;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(pos);
  if (i + 1 >= v.size()) return v.back();
  return v[i] + (pos - static_cast<double>(i)) * (v[i + 1] - v[i]);
}

std::vector<CampaignRun> runCampaign(const std::vector<Scenario>& scenarios,
                                     const CampaignOptions& o) {
  std::vector<CampaignRun> runs;
  std::vector<std::size_t> scenario_of;
  for (std::size_t k = 0; k < scenarios.size(); ++k) {
    const Scenario& sc = scenarios[k];
    for (int i = 0; i < o.seeds; ++i) {
      if (o.shard_count > 1 && i % o.shard_count != o.shard_index) continue;
      scenario_of.push_back(k);
      CampaignRun run;
      run.scenario = sc.name;
      run.file = sc.file;
      run.navigation = sc.navigation_override;
      run.seed = o.first_seed + static_cast<uint64_t>(i);
      runs.push_back(std::move(run));
    }
  }
  const int jobs = std::max(1, o.jobs);
  // Parallel missions: each renders on one thread, so the jobs do not fight over the cores.
  const int cv_threads = cv::getNumThreads();
  if (jobs > 1) cv::setNumThreads(1);
  // Teaching once: each scenario's robot and its commissioning, before any run.
  std::vector<TaughtRobot> robots;
  if (o.teach_once) {
    for (const Scenario& sc : scenarios) robots.push_back(teachOnce(sc));
  }
  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  int done = 0, failed = 0;
  const auto worker = [&] {
    for (std::size_t i = next++; i < runs.size(); i = next++) {
      const std::size_t k = scenario_of[i];
      const Scenario& sc = scenarios[k];
      Scenario v = sc;
      RunResult r;
      try {
        v = o.faults ? withFaults(varied(sc, runs[i].seed), *o.faults, runs[i].seed)
                     : varied(sc, runs[i].seed);
        RunOptions ro;
        if (o.teach_once) {
          v = onRobot(v, robots[k].robot);
          ro.commissioning = &robots[k].taught;
        }
        r = runScenario(v, ro);
      } catch (const InputError& e) {
        // A run that refuses its drawn input (a teaching that sees no workpiece) is that run's
        // outcome, with its re-run command, not the end of the campaign.
        r = RunResult{};
        r.outcome = "input_refused";
        runs[i].error = e.what();
      } catch (const std::exception& e) {
        r = RunResult{};
        r.outcome = "internal_error";
        runs[i].error = e.what();
      }
      const std::lock_guard<std::mutex> lock(mutex);
      if (o.on_result && runs[i].error.empty()) o.on_result(v, r);
      r.samples.clear();
      r.samples.shrink_to_fit();
      r.dock.look_down_image.release();  // a frame per run adds up over a long campaign
      r.grasp.views.clear();
      r.grasp.catch_view.release();
      ++done;
      if (!r.success) ++failed;
      runs[i].result = std::move(r);
      if (o.on_progress) o.on_progress(done, static_cast<int>(runs.size()), failed);
    }
  };
  std::vector<std::thread> pool;
  for (int j = 1; j < jobs; ++j) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  cv::setNumThreads(cv_threads);
  return runs;
}

std::vector<ScenarioStats> summarize(const std::vector<CampaignRun>& runs) {
  std::vector<ScenarioStats> out;
  std::map<std::string, std::size_t> index;
  std::map<std::string, std::vector<double>> clearance, rms, lat_max, stop, sim_t, rms1, max1;
  std::map<std::string, std::vector<double>> dock_long, dock_lat, dock_yaw;
  std::map<std::string, std::vector<double>> grasp_iter, grasp_pos, grasp_ang;
  std::map<std::string, std::vector<double>> place_pos, place_ang;
  std::map<std::pair<std::string, std::size_t>, std::vector<double>> job_pos, job_ang;
  for (const CampaignRun& run : runs) {
    auto [it, added] = index.emplace(run.scenario, out.size());
    if (added) {
      out.emplace_back();
      out.back().name = run.scenario;
      out.back().file = run.file;
      out.back().navigation = run.navigation;
    }
    ScenarioStats& s = out[it->second];
    const RunResult& r = run.result;
    ++s.runs;
    if (r.success) ++s.successes;
    if (!r.success) s.failed_seeds.push_back(run.seed);
    if (r.success != r.robot_success) ++s.verdict_disagreements;
    ++s.outcomes[r.outcome];
    if (r.collisions > 0) ++s.runs_with_collision;
    s.collisions += r.collisions;
    s.walked_into += r.walked_into;
    s.walked_into_moving += r.walked_into_moving;
    s.protective_stops += r.protective_stops;
    s.runs_with_faults += !r.faults.empty();
    s.wall_time_s += r.wall_time_s;
    clearance[run.scenario].push_back(r.scores.min_clearance_m);
    rms[run.scenario].push_back(r.scores.rms_lateral_error_m);
    lat_max[run.scenario].push_back(r.scores.max_lateral_error_m);
    if (r.outcome == "arrived") stop[run.scenario].push_back(std::abs(r.scores.stop_error_m));
    sim_t[run.scenario].push_back(r.sim_time_s);
    rms1[run.scenario].push_back(r.scores.rms_lateral_error_after_1m_m);
    max1[run.scenario].push_back(r.scores.max_lateral_error_after_1m_m);
    s.strips_unseen += r.strips_unseen;
    if (r.grasp.attempted) {
      ++s.grasp_runs;
      s.grasp_method = r.grasp.method;
      if (r.grasp.success) {
        ++s.grasped;
        grasp_iter[run.scenario].push_back(r.grasp.iterations);
        grasp_pos[run.scenario].push_back(r.grasp.position_error_m);
        grasp_ang[run.scenario].push_back(r.grasp.angle_error_deg);
      }
    }
    if (s.jobs.size() < r.jobs.size()) s.jobs.resize(r.jobs.size());
    for (std::size_t i = 0; i < r.jobs.size(); ++i) {
      ScenarioStats::Job& j = s.jobs[i];
      j.pick_station = r.jobs[i].pick_station;
      j.place_station = r.jobs[i].place_station;
      ++j.runs;
      if (!r.jobs[i].placed) continue;
      ++j.placed;
      job_pos[{run.scenario, i}].push_back(r.jobs[i].position_error_m);
      job_ang[{run.scenario, i}].push_back(std::abs(r.jobs[i].yaw_error_deg));
    }
    if (r.place.attempted) {
      ++s.place_runs;
      if (r.place.success) {
        ++s.placed;
        place_pos[run.scenario].push_back(r.place.position_error_m);
        place_ang[run.scenario].push_back(std::abs(r.place.yaw_error_deg));
      }
    }
    if (r.dock.attempted) {
      ++s.dock_runs;
      s.dock_retries += r.dock.retries;
      s.dock_runs_with_retry += r.dock.retries > 0;
      if (r.dock.success) {
        ++s.docked;
        dock_long[run.scenario].push_back(std::abs(r.dock.longitudinal_error_m));
        dock_lat[run.scenario].push_back(std::abs(r.dock.lateral_error_m));
        dock_yaw[run.scenario].push_back(std::abs(r.dock.yaw_error_deg));
      }
    }
  }
  for (ScenarioStats& s : out) {
    s.success_ci = wilson(s.successes, s.runs);
    s.clearance_p5_m = percentile(clearance[s.name], 5);
    s.clearance_p50_m = percentile(clearance[s.name], 50);
    s.lateral_rms_p50_m = percentile(rms[s.name], 50);
    s.lateral_rms_p95_m = percentile(rms[s.name], 95);
    s.lateral_rms_max_m = percentile(rms[s.name], 100);
    s.lateral_max_p95_m = percentile(lat_max[s.name], 95);
    s.stop_error_p50_m = percentile(stop[s.name], 50);
    s.stop_error_p95_m = percentile(stop[s.name], 95);
    s.stop_error_max_m = percentile(stop[s.name], 100);
    s.sim_time_p50_s = percentile(sim_t[s.name], 50);
    s.after1m_rms_p50_m = percentile(rms1[s.name], 50);
    s.after1m_rms_p95_m = percentile(rms1[s.name], 95);
    s.after1m_rms_max_m = percentile(rms1[s.name], 100);
    s.after1m_max_p95_m = percentile(max1[s.name], 95);
    s.after1m_max_max_m = percentile(max1[s.name], 100);
    s.dock_long_p50_m = percentile(dock_long[s.name], 50);
    s.dock_long_p95_m = percentile(dock_long[s.name], 95);
    s.dock_long_max_m = percentile(dock_long[s.name], 100);
    s.dock_lat_p50_m = percentile(dock_lat[s.name], 50);
    s.dock_lat_p95_m = percentile(dock_lat[s.name], 95);
    s.dock_lat_max_m = percentile(dock_lat[s.name], 100);
    s.dock_yaw_p50_deg = percentile(dock_yaw[s.name], 50);
    s.dock_yaw_p95_deg = percentile(dock_yaw[s.name], 95);
    s.dock_yaw_max_deg = percentile(dock_yaw[s.name], 100);
    s.grasp_iter_p50 = percentile(grasp_iter[s.name], 50);
    s.grasp_iter_p95 = percentile(grasp_iter[s.name], 95);
    s.grasp_iter_max = percentile(grasp_iter[s.name], 100);
    s.grasp_pos_p50_m = percentile(grasp_pos[s.name], 50);
    s.grasp_pos_p95_m = percentile(grasp_pos[s.name], 95);
    s.grasp_pos_max_m = percentile(grasp_pos[s.name], 100);
    s.grasp_ang_p50_deg = percentile(grasp_ang[s.name], 50);
    s.grasp_ang_p95_deg = percentile(grasp_ang[s.name], 95);
    s.grasp_ang_max_deg = percentile(grasp_ang[s.name], 100);
    s.place_pos_p50_m = percentile(place_pos[s.name], 50);
    s.place_pos_p95_m = percentile(place_pos[s.name], 95);
    s.place_pos_max_m = percentile(place_pos[s.name], 100);
    s.place_ang_p50_deg = percentile(place_ang[s.name], 50);
    s.place_ang_p95_deg = percentile(place_ang[s.name], 95);
    s.place_ang_max_deg = percentile(place_ang[s.name], 100);
    for (std::size_t i = 0; i < s.jobs.size(); ++i) {
      const auto& pos = job_pos[{s.name, i}];
      const auto& ang = job_ang[{s.name, i}];
      ScenarioStats::Job& j = s.jobs[i];
      j.pos_p50_m = percentile(pos, 50);
      j.pos_p95_m = percentile(pos, 95);
      j.pos_max_m = percentile(pos, 100);
      j.ang_p50_deg = percentile(ang, 50);
      j.ang_p95_deg = percentile(ang, 95);
      j.ang_max_deg = percentile(ang, 100);
    }
  }
  return out;
}

}  // namespace mmh::sim
