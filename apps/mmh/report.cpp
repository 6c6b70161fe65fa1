#include "report.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "mmh/common/error.hpp"
#include "version.hpp"

namespace mmh::app {

namespace fs = std::filesystem;

void writeImageAtomic(const std::string& path, const cv::Mat& image) {
  std::vector<uchar> buf;
  if (!cv::imencode(".png", image, buf)) throw InputError(path + ": cannot encode PNG");
  writeFileAtomic(path, std::string(buf.begin(), buf.end()));
}

namespace {

nlohmann::json modeSwitchesJson(const sim::RunResult& r) {
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& m : r.mode_switches) {
    arr.push_back({{"t_s", m.t_s},
                   {"from", mission::toString(m.from)},
                   {"to", mission::toString(m.to)},
                   {"cause", m.cause}});
  }
  return arr;
}

nlohmann::json ringsJson(const sim::RunResult& r) {
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& ring : r.rings) {
    arr.push_back(
        {{"xy_m", {ring.p_WK.x(), ring.p_WK.y()}},
         {"outer_radius_m", ring.outer_radius_m},
         {"station", ring.station.empty() ? nlohmann::json() : nlohmann::json(ring.station)}});
  }
  return arr;
}

}  // namespace

nlohmann::json summaryJson(const sim::Scenario& sc, const sim::RunResult& r) {
  const sim::Scores& m = r.scores;
  nlohmann::json j;
  j["scenario"] = sc.name;
  j["scenario_file"] = sc.file;
  j["seed"] = sc.sim.seed;
  j["mmh"] = {{"version", version()}, {"commit", commit()}};
  j["success"] = r.success;              // graded in ground truth against the scenario's tolerances
  j["robot_success"] = r.robot_success;  // the robot's own verdict
  j["out_of_tolerance"] = r.out_of_tolerance;
  j["outcome"] = r.outcome;
  j["collisions"] = r.collisions;
  j["collided_with"] = r.collided_with;
  j["walked_into"] = r.walked_into;
  j["walked_into_moving"] = r.walked_into_moving;
  j["protective_stops"] = r.protective_stops;
  j["faults"] = r.faults;
  j["back_ups"] = nlohmann::json::array();
  for (const mission::RobotLoop::BackUp& b : r.back_ups) {
    j["back_ups"].push_back({{"t_s", b.t_s}, {"cause", b.cause}});
  }
  j["contacts"] = nlohmann::json::array();
  for (const sim::Contact& c : r.contacts) {
    j["contacts"].push_back({{"t_s", c.t_s},
                             {"solid", c.solid},
                             {"part", c.part},
                             {"by_robot", c.by_robot},
                             {"robot_closing_mps", c.robot_closing_mps},
                             {"walker_closing_mps", c.walker_closing_mps}});
  }
  j["sim_time_s"] = r.sim_time_s;
  j["wall_time_s"] = r.wall_time_s;
  j["realtime_factor"] = r.wall_time_s > 0 ? r.sim_time_s / r.wall_time_s : 0.0;
  j["frames"] = r.frames;
  j["frames_failed"] = r.frames_failed;
  j["marks_seen"] = r.marks_seen;
  j["rms_lateral_error_m"] = m.rms_lateral_error_m;
  j["max_lateral_error_m"] = m.max_lateral_error_m;
  j["settled_rms_lateral_error_m"] = m.settled_rms_lateral_error_m;
  j["rms_lateral_error_after_1m_m"] = m.rms_lateral_error_after_1m_m;
  j["max_lateral_error_after_1m_m"] = m.max_lateral_error_after_1m_m;
  j["strips_unseen"] = r.strips_unseen;
  j["final_pose"] = {{"x", r.final_pose.x}, {"y", r.final_pose.y}, {"yaw", r.final_pose.yaw}};
  j["goal_station"] = sc.task.goal_station;
  j["goal_ring"] = sc.task.goal_station;  // the station's ring carries its name in the world
  j["stop"] = {{"designated_distance_m", sc.robot.navigation.approach.stop_distance_m},
               {"distance_m", m.stop_distance_m},
               {"error_m", m.stop_error_m},
               {"lateral_offset_m", m.stop_lateral_offset_m}};
  j["min_clearance_m"] = m.min_clearance_m;
  int detours = 0;
  for (const auto& s : r.mode_switches) detours += s.to == mmh::mission::Mode::kAvoid ? 1 : 0;
  j["obstacles"] = {{"on_path", m.obstacles_on_path},
                    {"detours", detours},
                    {"max_lateral_error_past_m", m.max_lateral_error_past_obstacles_m}};
  if (sc.task.dock || !sc.task.jobs.empty()) {
    const sim::DockResult& d = r.dock;
    nlohmann::json stages = nlohmann::json::array();
    for (const auto& e : d.events) {
      stages.push_back(
          {{"t_s", e.t_s}, {"stage", navigation::toString(e.stage)}, {"cause", e.cause}});
    }
    // Time spent in each stage, in order of first entry.
    nlohmann::json times = nlohmann::json::object();
    for (std::size_t i = 0; i < d.events.size(); ++i) {
      const double end = i + 1 < d.events.size() ? d.events[i + 1].t_s : r.sim_time_s;
      const std::string name = navigation::toString(d.events[i].stage);
      times[name] = times.value(name, 0.0) + (end - d.events[i].t_s);
    }
    j["dock"] = {{"attempted", d.attempted},
                 {"success", d.success},
                 {"retries", d.retries},
                 {"longitudinal_error_m", d.longitudinal_error_m},
                 {"lateral_error_m", d.lateral_error_m},
                 {"yaw_error_deg", d.yaw_error_deg},
                 {"failure", d.failure},
                 {"stage_times_s", times},
                 {"stages", stages},
                 {"camera_error_measured",
                  {{"tilt_shift_m", {d.tilt_shift_B_m.x(), d.tilt_shift_B_m.y()}},
                   {"twist_deg", d.twist_deg}}}};
    if (d.taught_offset_B_m) {
      j["dock"]["taught_offset_m"] = {d.taught_offset_B_m->x(), d.taught_offset_B_m->y()};
    } else {
      j["dock"]["taught_offset_m"] = nullptr;
      j["dock"]["teaching_failure"] = d.teaching_failure;
    }
    if (d.measured) {
      j["dock"]["measured_dock_pose_B"] = {{"x_m", d.measured_X_BD.x},
                                           {"y_m", d.measured_X_BD.y},
                                           {"yaw_deg", rad2deg(d.measured_X_BD.yaw)}};
    }
  }
  if (sc.task.pick || !sc.task.jobs.empty()) {
    const sim::GraspResult& g = r.grasp;
    nlohmann::json errors = nlohmann::json::array();
    for (const auto& st : g.steps) {
      errors.push_back(
          {{"behaviour", manipulation::toString(st.behaviour)},
           {"errors",
            {st.errors[0], st.errors[1], st.errors[2], st.errors[3], st.errors[4], st.errors[5]}},
           {"translation_C_m", {st.translation_C.x(), st.translation_C.y(), st.translation_C.z()}},
           {"rotation_C_rad", {st.rotation_C.x(), st.rotation_C.y(), st.rotation_C.z()}}});
    }
    j["grasp"] = {
        {"attempted", g.attempted},
        {"success", g.success},
        {"method", g.method},
        {"converged", g.converged},
        {"iterations", g.iterations},
        {"behaviour_iterations",
         {{"approach", g.approach_iterations}, {"surround", g.surround_iterations}}},
        {"position_error_mm", 1e3 * g.position_error_m},
        {"position_error_in_grasp_frame_mm",
         {1e3 * g.p_error_m.x(), 1e3 * g.p_error_m.y(), 1e3 * g.p_error_m.z()}},
        {"angle_error_deg", g.angle_error_deg},
        {"tilt_error_deg", g.tilt_error_deg},
        {"yaw_error_deg", g.yaw_error_deg},
        {"lifted_m", g.lifted_m},
        {"teaching",
         {{"taught_in_run", g.taught_in_run},
          {"taught_once", g.taught_once},
          {"position_error_mm", 1e3 * g.teaching_position_error_m},
          {"angle_error_deg", g.teaching_angle_error_deg}}},
        {"failure", g.failure},
        {"camera_check_px", g.camera_check_px ? nlohmann::json(*g.camera_check_px) : nullptr},
        {"feature_errors",
         {{"order", {"xg_px", "yg_px", "size_px", "ratio_along", "ratio_across", "angle_rad"}},
          {"steps", errors}}}};
  }
  if (!sc.task.jobs.empty()) {
    const sim::PlaceResult& p = r.place;
    nlohmann::json plan = nlohmann::json::array();
    for (const auto& st : r.plan) {
      nlohmann::json turns = nlohmann::json::array();
      for (const auto& t : st.turns) {
        turns.push_back({{"junction", t.junction}, {"turn", navigation::toString(t.turn)}});
      }
      plan.push_back({{"step", mission::toString(st.kind)}, {"station", st.station}});
      if (!turns.empty()) plan.back()["turns"] = turns;
    }
    j["plan"] = plan;
    nlohmann::json taken = nlohmann::json::array();
    for (const auto& b : r.branches) {
      taken.push_back({{"junction", b.turn.junction},
                       {"turn", navigation::toString(b.turn.turn)},
                       {"t_s", b.t_s},
                       {"step", b.step}});
    }
    j["junctions"] = taken;
    nlohmann::json jobs = nlohmann::json::array();
    for (const sim::JobResult& jr : r.jobs) {
      jobs.push_back({{"pick", {{"station", jr.pick_station}}},
                      {"place",
                       {{"station", jr.place_station},
                        {"success", jr.placed},
                        {"position_error_mm", 1e3 * jr.position_error_m},
                        {"angle_error_deg", jr.yaw_error_deg}}}});
    }
    j["jobs"] = jobs;
    nlohmann::json legs = nlohmann::json::array();
    for (const sim::LegResult& l : r.legs) {
      nlohmann::json leg = {{"from", l.from},
                            {"to", l.to},
                            {"t_start_s", l.t_start_s},
                            {"t_arrived_s", l.t_arrived_s},
                            {"sim_time_s", l.t_arrived_s - l.t_start_s},
                            {"rms_lateral_error_m", l.rms_lateral_error_m},
                            {"max_lateral_error_m", l.max_lateral_error_m}};
      if (l.docked) {
        leg["dock"] = {{"longitudinal_error_m", l.dock_longitudinal_error_m},
                       {"lateral_error_m", l.dock_lateral_error_m},
                       {"yaw_error_deg", l.dock_yaw_error_deg}};
      }
      legs.push_back(leg);
    }
    j["legs"] = legs;
    j["place"] = {
        {"attempted", p.attempted},
        {"success", p.success},
        {"station", p.station},
        {"support", p.support},
        {"position_error_mm", 1e3 * p.position_error_m},
        {"position_error_in_fixture_frame_mm", {1e3 * p.p_error_m.x(), 1e3 * p.p_error_m.y()}},
        {"angle_error_deg", std::abs(p.yaw_error_deg)},
        {"yaw_error_deg", p.yaw_error_deg},
        {"drop_mm", 1e3 * p.drop_m},
        {"looks", p.looks},
        {"teaching",
         {{"position_error_mm", 1e3 * p.teaching_position_error_m},
          {"angle_error_deg", p.teaching_angle_error_deg}}},
        {"camera_check_px", p.camera_check_px ? nlohmann::json(*p.camera_check_px) : nullptr},
        {"failure", p.failure}};
  }
  j["rings_seen"] = ringsJson(r);
  j["mode_switches"] = modeSwitchesJson(r);
  j["map"] = {{"frame_id", sc.robot.map.frame_id},
              {"resolution_m", sc.robot.map.resolution_m},
              {"occupied_cells", r.map_occupied_cells},
              {"free_cells", r.map_free_cells},
              {"X_WO", {{"x", r.X_WO.x}, {"y", r.X_WO.y}, {"yaw", r.X_WO.yaw}}}};
  return j;
}

std::string trajectoryCsv(const sim::RunResult& r) {
  std::ostringstream os;
  os << "t_s,x_true_m,y_true_m,yaw_true_rad,x_est_m,y_est_m,yaw_est_rad,v_mps,omega_radps,mode,"
        "lateral_error_m,heading_error_rad,lateral_error_true_m,x_odom_m,y_odom_m,yaw_odom_rad,"
        "gaze_yaw_rad,frame_trusted,marks_in_view,on_detour,free_ahead_m,vfh_direction_rad,"
        "vfh_direction_single_threshold_rad,dock_stage,dock_mark_seen\n";
  char line[512];
  for (const sim::RunSample& s : r.samples) {
    const mission::CycleReport& c = s.cycle;
    std::snprintf(
        line, sizeof(line),
        "%.3f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%s,%s,%s,%.4f,%.4f,%.4f,%.4f,%.4f,%d,%d,%d,"
        "%.3f,%s,%s,%s,%d\n",
        s.t_s, s.X_WB_true.x, s.X_WB_true.y, s.X_WB_true.yaw, s.X_WB_est.x, s.X_WB_est.y,
        s.X_WB_est.yaw, c.v_mps, c.omega_radps, mission::toString(c.mode),
        c.has_reference ? std::to_string(c.d_m).c_str() : "",
        c.has_reference ? std::to_string(c.theta_err_rad).c_str() : "", s.d_true_m, c.X_OB.x,
        c.X_OB.y, c.X_OB.yaw, c.gaze_yaw_rad, c.frame_trusted ? 1 : 0, c.marks_in_view,
        c.on_detour ? 1 : 0, c.free_ahead_m,
        std::isnan(c.vfh_direction_B_rad) ? "" : std::to_string(c.vfh_direction_B_rad).c_str(),
        std::isnan(c.vfh_direction_single_B_rad)
            ? ""
            : std::to_string(c.vfh_direction_single_B_rad).c_str(),
        c.dock_stage, c.dock_mark_seen ? 1 : 0);
    os << line;
  }
  return os.str();
}

namespace {

struct Axes {
  cv::Rect box;
  double x0, x1, y0, y1;
  cv::Point map(double x, double y) const {
    return {box.x + static_cast<int>(std::lround((x - x0) / (x1 - x0) * box.width)),
            box.y + box.height - static_cast<int>(std::lround((y - y0) / (y1 - y0) * box.height))};
  }
};

void drawAxes(cv::Mat& img, const Axes& a, const std::string& title, const std::string& xl,
              const std::string& yl, double xstep, double ystep) {
  const cv::Scalar grid(225, 225, 225), ink(40, 40, 40);
  for (double x = std::ceil(a.x0 / xstep) * xstep; x <= a.x1 + 1e-9; x += xstep) {
    cv::line(img, a.map(x, a.y0), a.map(x, a.y1), grid, 1);
    char t[32];
    std::snprintf(t, sizeof(t), "%g", std::abs(x) < 1e-9 ? 0.0 : x);
    cv::putText(img, t, a.map(x, a.y0) + cv::Point(-10, 16), cv::FONT_HERSHEY_SIMPLEX, 0.4, ink);
  }
  for (double y = std::ceil(a.y0 / ystep) * ystep; y <= a.y1 + 1e-9; y += ystep) {
    cv::line(img, a.map(a.x0, y), a.map(a.x1, y), grid, 1);
    char t[32];
    std::snprintf(t, sizeof(t), "%g", std::abs(y) < 1e-9 ? 0.0 : y);
    cv::putText(img, t, a.map(a.x0, y) + cv::Point(-38, 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, ink);
  }
  cv::rectangle(img, a.box, ink, 1);
  cv::putText(img, title, cv::Point(a.box.x, a.box.y - 10), cv::FONT_HERSHEY_SIMPLEX, 0.55, ink, 1,
              cv::LINE_AA);
  cv::putText(img, xl, cv::Point(a.box.x + a.box.width / 2 - 20, a.box.y + a.box.height + 34),
              cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
  cv::putText(img, yl, cv::Point(a.box.x - 50, a.box.y - 10 + a.box.height / 2),
              cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
}

void polyline(cv::Mat& img, const Axes& a, const std::vector<cv::Point2d>& pts, cv::Scalar c,
              int thickness) {
  std::vector<cv::Point> p;
  for (const auto& q : pts) p.push_back(a.map(q.x, q.y));
  if (p.size() >= 2)
    cv::polylines(img, std::vector<std::vector<cv::Point>>{p}, false, c, thickness, cv::LINE_AA);
}

/// Axes over the floor with equal scale on both axes, holding the marks, solids and the run.
Axes floorAxes(const sim::Scenario& sc, const sim::RunResult& r, const cv::Rect& box,
               double* span) {
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
  auto grow = [&](double x, double y, double m) {
    xmin = std::min(xmin, x - m);
    xmax = std::max(xmax, x + m);
    ymin = std::min(ymin, y - m);
    ymax = std::max(ymax, y + m);
  };
  for (const auto& m : sc.world.marks) grow(m.X_WK.x, m.X_WK.y, m.boundingRadius() + 0.3);
  for (const auto& s : r.samples) grow(s.X_WB_true.x, s.X_WB_true.y, 0.5);
  for (const auto& s : sc.world.solids) {
    const double reach = s.shape == sim::Solid::Shape::kCylinder
                             ? s.radius_m
                             : 0.5 * std::hypot(s.size_m.x(), s.size_m.y());
    grow(s.X_WS.x, s.X_WS.y, reach + 0.2);
  }
  *span = std::max((xmax - xmin) / box.width, (ymax - ymin) / box.height);
  const double cx = 0.5 * (xmin + xmax), cy = 0.5 * (ymin + ymax);
  return {box, cx - 0.5 * *span * box.width, cx + 0.5 * *span * box.width,
          cy - 0.5 * *span * box.height, cy + 0.5 * *span * box.height};
}

void drawMarks(cv::Mat& img, const Axes& a, double span, const sim::World& world) {
  const cv::Scalar orange(30, 120, 235);
  for (const auto& m : world.marks) {
    if (m.shape == sim::FloorMark::Shape::kRing) {
      const int ro = static_cast<int>(m.outer_radius_m / span),
                ri = static_cast<int>(m.inner_radius_m / span);
      cv::circle(img, a.map(m.X_WK.x, m.X_WK.y), std::max(ro, 2), orange, std::max(1, ro - ri),
                 cv::LINE_AA);
    } else {
      const Eigen::Vector2d d(std::cos(m.X_WK.yaw), std::sin(m.X_WK.yaw));
      const Eigen::Vector2d p0 = Eigen::Vector2d(m.X_WK.x, m.X_WK.y) - 0.5 * m.length_m * d;
      const Eigen::Vector2d p1 = p0 + m.length_m * d;
      cv::line(img, a.map(p0.x(), p0.y()), a.map(p1.x(), p1.y()), orange,
               std::max(2, static_cast<int>(m.width_m / span)), cv::LINE_AA);
    }
  }
}

void drawSolids(cv::Mat& img, const Axes& a, double span, const sim::World& world) {
  for (const auto& s : world.solids) {
    cv::Scalar c(s.color[2], s.color[1], s.color[0]);
    if (s.shape == sim::Solid::Shape::kCylinder) {
      cv::circle(img, a.map(s.X_WS.x, s.X_WS.y), static_cast<int>(s.radius_m / span), c,
                 cv::FILLED);
      continue;
    }
    std::vector<cv::Point> poly;
    for (int k = 0; k < 4; ++k) {
      const double sx = (k == 0 || k == 3) ? -0.5 : 0.5, sy = k < 2 ? -0.5 : 0.5;
      const Eigen::Vector2d p = s.X_WS.apply({sx * s.size_m.x(), sy * s.size_m.y()});
      poly.push_back(a.map(p.x(), p.y()));
    }
    cv::fillConvexPoly(img, poly, c);
  }
}

void drawFloorPanel(cv::Mat& img, const sim::Scenario& sc, const sim::RunResult& r) {
  const cv::Rect left(70, 40, 480, 460);
  double span = 1.0;
  const Axes a = floorAxes(sc, r, left, &span);
  const double step = span * left.width > 8 ? 2.0 : (span * left.width > 3 ? 1.0 : 0.5);
  drawAxes(img, a, "path in the world frame (m)", "x_W [m]", "y_W", step, step);
  if (!sc.world.path.empty()) {
    // The designated curve the marks were laid along (what the run is graded against).
    std::vector<cv::Point2d> designated;
    for (const Pose2& X : sc.world.path.samples) designated.emplace_back(X.x, X.y);
    polyline(img, a, designated, cv::Scalar(90, 170, 90), 1);
  }
  for (const sim::DesignatedPath& b : sc.world.branches) {
    // Branches the marks split into at junctions, not the route graded along: paler.
    std::vector<cv::Point2d> branch;
    for (const Pose2& X : b.samples) branch.emplace_back(X.x, X.y);
    polyline(img, a, branch, cv::Scalar(170, 210, 170), 1);
  }
  drawMarks(img, a, span, sc.world);
  drawSolids(img, a, span, sc.world);
  std::vector<cv::Point2d> truth, est;
  for (const auto& s : r.samples) {
    truth.emplace_back(s.X_WB_true.x, s.X_WB_true.y);
    est.emplace_back(s.X_WB_est.x, s.X_WB_est.y);
  }
  polyline(img, a, truth, cv::Scalar(180, 60, 20), 3);
  // The stretches driven on a detour (mode avoid) in orange, and every planned detour dashed.
  std::vector<cv::Point2d> stretch;
  for (const auto& s : r.samples) {
    if (s.cycle.mode == mission::Mode::kAvoid) {
      stretch.emplace_back(s.X_WB_true.x, s.X_WB_true.y);
    } else if (!stretch.empty()) {
      polyline(img, a, stretch, cv::Scalar(0, 140, 255), 3);
      stretch.clear();
    }
  }
  if (!stretch.empty()) polyline(img, a, stretch, cv::Scalar(0, 140, 255), 3);
  for (const auto& d : r.detours) {
    for (std::size_t i = 0; i + 1 < d.points_O.size(); i += 2) {
      const Eigen::Vector2d p = r.X_WO.apply(d.points_O[i]), q = r.X_WO.apply(d.points_O[i + 1]);
      cv::line(img, a.map(p.x(), p.y()), a.map(q.x(), q.y()), cv::Scalar(0, 90, 200), 1,
               cv::LINE_AA);
    }
  }
  // Backing up (positioning retries) in red.
  for (const auto& smp : r.samples) {
    if (smp.cycle.v_mps < -1e-3) {
      cv::circle(img, a.map(smp.X_WB_true.x, smp.X_WB_true.y), 2, cv::Scalar(40, 40, 220),
                 cv::FILLED);
    }
  }
  polyline(img, a, est, cv::Scalar(160, 160, 255), 1);
  if (!r.samples.empty()) {
    // The base's footprint where it ended.
    const Pose2& X = r.final_pose;
    const auto& b = sc.robot.base;
    std::vector<cv::Point> poly;
    for (int k = 0; k < 4; ++k) {
      const double sx = (k == 0 || k == 3) ? -0.5 : 0.5, sy = k < 2 ? -0.5 : 0.5;
      const Eigen::Vector2d p = X.apply({b.footprint_center_x_m + sx * b.length_m, sy * b.width_m});
      poly.push_back(a.map(p.x(), p.y()));
    }
    cv::polylines(img, std::vector<std::vector<cv::Point>>{poly}, true, cv::Scalar(0, 0, 200), 1,
                  cv::LINE_AA);
  }
  if (!truth.empty()) {
    cv::circle(img, a.map(truth.front().x, truth.front().y), 5, cv::Scalar(0, 150, 0), cv::FILLED);
    cv::circle(img, a.map(truth.back().x, truth.back().y), 5, cv::Scalar(0, 0, 200), cv::FILLED);
  }
  // Where each step of the plan began: its number (1 = the plan's first), listed below.
  std::string steps;
  for (std::size_t i = 0; i < r.samples.size(); ++i) {
    const std::size_t k = r.samples[i].step;
    if (i > 0 && k == r.samples[i - 1].step) continue;
    const cv::Point p = a.map(r.samples[i].X_WB_true.x, r.samples[i].X_WB_true.y);
    cv::circle(img, p, 4, cv::Scalar(255, 255, 255), cv::FILLED);
    cv::circle(img, p, 4, cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
    cv::putText(img, std::to_string(k + 1), p + cv::Point(5, -5), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
  }
  for (std::size_t k = 0; k < r.plan.size(); ++k) {
    steps += (k ? ", " : "steps: ") + std::to_string(k + 1) + " " +
             mission::toString(r.plan[k].kind) + " " + r.plan[k].station;
  }
  if (steps.size() > 150) steps = steps.substr(0, 147) + "...";
  cv::putText(img, steps, cv::Point(left.x, left.y + left.height + 70), cv::FONT_HERSHEY_SIMPLEX,
              0.4, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  cv::putText(img,
              sc.world.path.empty()
                  ? "true path (blue; orange on a detour, red backing up), odometry (pink), "
                    "planned detours (dashed), start, stop"
                  : "true path (blue; orange on a detour, red backing up), odometry (pink), "
                    "designated curve (green), planned detours (dashed)",
              cv::Point(left.x, left.y + left.height + 52), cv::FONT_HERSHEY_SIMPLEX, 0.4,
              cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
}

/// Heading and lateral error against time, as the paper's Fig. 8-9.
void drawTimePanels(cv::Mat& img, const sim::RunResult& r) {
  const double t1 = r.samples.empty() ? 1.0 : std::max(1.0, r.samples.back().t_s);
  const double tstep = t1 > 60 ? 10.0 : (t1 > 20 ? 5.0 : 2.0);
  double hmin = -10, hmax = 10, dmax = 0.05;
  std::vector<cv::Point2d> ht, he, dt, de;
  // Headings unwrapped (a loop's turn goes on past 180 deg instead of jumping to -180).
  double yaw_true = r.samples.empty() ? 0.0 : r.samples.front().X_WB_true.yaw;
  double yaw_est = r.samples.empty() ? 0.0 : r.samples.front().X_WB_est.yaw;
  for (const auto& s : r.samples) {
    yaw_true += wrapAngle(s.X_WB_true.yaw - yaw_true);
    yaw_est += wrapAngle(s.X_WB_est.yaw - yaw_est);
    hmin = std::min(hmin, rad2deg(yaw_true) - 10);
    hmax = std::max(hmax, rad2deg(yaw_true) + 10);
    ht.emplace_back(s.t_s, rad2deg(yaw_true));
    he.emplace_back(s.t_s, rad2deg(yaw_est));
    dt.emplace_back(s.t_s, s.d_true_m);
    dmax = std::max(dmax, std::abs(s.d_true_m));
    if (s.cycle.has_reference) de.emplace_back(s.t_s, s.cycle.d_m);
  }
  const Axes h{cv::Rect(690, 40, 480, 200), 0.0, t1, hmin, hmax};
  drawAxes(img, h, "heading (deg), true (blue) and odometry (pink)", "t [s]", "deg", tstep,
           hmax - hmin > 120 ? 45.0 : 15.0);
  polyline(img, h, ht, cv::Scalar(180, 60, 20), 3);
  polyline(img, h, he, cv::Scalar(160, 160, 255), 1);
  dmax = std::ceil(dmax * 20.0) / 20.0;
  const Axes d{cv::Rect(690, 300, 480, 200), 0.0, t1, -dmax, dmax};
  drawAxes(img, d, "lateral error (m), true path (blue) and estimate (pink)", "t [s]", "m", tstep,
           dmax > 0.2 ? 0.1 : 0.05);
  polyline(img, d, dt, cv::Scalar(180, 60, 20), 3);
  polyline(img, d, de, cv::Scalar(160, 160, 255), 1);
}

}  // namespace

cv::Mat pohPlot(const std::vector<double>& free_m, const std::vector<uint8_t>& open,
                double tau_high_m, double tau_low_m, double window_m,
                std::optional<double> chosen_B_rad, const std::string& title) {
  cv::Mat img(440, 760, CV_8UC3, cv::Scalar(255, 255, 255));
  const int n = static_cast<int>(free_m.size());
  const double top = std::max(window_m, tau_high_m) * 1.05;
  const Axes a{cv::Rect(70, 40, 660, 280), -180.0, 180.0, 0.0, top};
  drawAxes(img, a, title, "direction in the base frame [deg] (0 ahead, + left)", "m", 45.0,
           top > 2.0 ? 0.5 : 0.25);
  const double w = n > 0 ? 360.0 / n : 360.0;
  for (int k = 0; k < n; ++k) {
    // Sector k is centred on k * w (wrapped to -180..180).
    double c = k * w;
    if (c > 180.0) c -= 360.0;
    const bool is_open = k < static_cast<int>(open.size()) && open[static_cast<std::size_t>(k)];
    const cv::Scalar fill = is_open ? cv::Scalar(140, 200, 140) : cv::Scalar(150, 150, 230);
    cv::rectangle(img, a.map(c - 0.45 * w, free_m[static_cast<std::size_t>(k)]),
                  a.map(c + 0.45 * w, 0.0), fill, cv::FILLED);
    // The binary POH: a strip below the axis.
    const cv::Point p0 = a.map(c - 0.5 * w, 0.0) + cv::Point(0, 50);
    const cv::Point p1 = a.map(c + 0.5 * w, 0.0) + cv::Point(0, 64);
    cv::rectangle(img, p0, p1, is_open ? cv::Scalar(60, 170, 60) : cv::Scalar(50, 50, 200),
                  cv::FILLED);
  }
  const auto hline = [&](double y, cv::Scalar col, const char* label) {
    for (double x = -180.0; x < 180.0; x += 6.0) {
      cv::line(img, a.map(x, y), a.map(std::min(180.0, x + 3.0), y), col, 2);
    }
    cv::putText(img, label, a.map(180.0, y) + cv::Point(-60, -4), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                col, 1, cv::LINE_AA);
  };
  hline(tau_high_m, cv::Scalar(0, 0, 200), "tau_high");
  hline(tau_low_m, cv::Scalar(200, 80, 0), "tau_low");
  if (chosen_B_rad) {
    const double c = rad2deg(*chosen_B_rad);
    cv::line(img, a.map(c, 0.0), a.map(c, top), cv::Scalar(0, 120, 255), 2);
    cv::putText(img, "chosen", a.map(c, top) + cv::Point(4, 14), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 120, 255), 1, cv::LINE_AA);
  }
  cv::putText(img, "free distance per sector (green: open, red: blocked); binary POH below",
              cv::Point(70, 420), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(60, 60, 60), 1,
              cv::LINE_AA);
  return img;
}

cv::Mat dockPlot(const sim::Scenario& sc, const sim::RunResult& r) {
  cv::Mat img(560, 1320, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar ink(40, 40, 40);
  const sim::DockResult& d = r.dock;
  // (a) The last look-down frame, the mark's outline and the measured pose.
  const cv::Rect pane(20, 40, 480, 360);
  if (!d.look_down_image.empty()) {
    cv::Mat view = d.look_down_image.clone();
    if (!d.mark.blob.contour.empty()) {
      cv::polylines(view, std::vector<std::vector<cv::Point>>{d.mark.blob.contour}, true,
                    cv::Scalar(0, 200, 0), 2, cv::LINE_AA);
      const cv::Point2d c = d.mark.blob.cog_px;
      const double ang = d.mark.blob.axis_angle_rad, len = 0.6 * d.mark.blob.major_length_px;
      const cv::Point2d u(std::cos(ang), std::sin(ang));
      cv::line(view, c - len * u, c + len * u, cv::Scalar(200, 0, 0), 1, cv::LINE_AA);
      cv::drawMarker(view, c, cv::Scalar(200, 0, 0), cv::MARKER_CROSS, 20, 2);
    }
    cv::resize(view, img(pane), pane.size(), 0, 0, cv::INTER_AREA);
  } else {
    cv::rectangle(img, pane, cv::Scalar(200, 200, 200), cv::FILLED);
    cv::putText(img, "no look-down frame", pane.tl() + cv::Point(150, 180),
                cv::FONT_HERSHEY_SIMPLEX, 0.6, ink, 1, cv::LINE_AA);
  }
  cv::putText(img, "last look-down frame: docking mark (green), centroid and axis (blue)",
              cv::Point(pane.x, pane.y - 10), cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1, cv::LINE_AA);
  char line[200];
  const auto text = [&](int row, const char* t) {
    cv::putText(img, t, cv::Point(pane.x, pane.y + pane.height + 24 + 20 * row),
                cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
  };
  const std::string status = d.success ? "docked" : ("dock failed: " + d.failure).substr(0, 60);
  std::snprintf(line, sizeof(line), "%s after %d retr%s", status.c_str(), d.retries,
                d.retries == 1 ? "y" : "ies");
  text(0, line);
  std::snprintf(line, sizeof(line), "truth: longitudinal %+.2f mm, lateral %+.2f mm, yaw %+.3f deg",
                1e3 * d.longitudinal_error_m, 1e3 * d.lateral_error_m, d.yaw_error_deg);
  text(1, line);
  std::snprintf(line, sizeof(line), "measured dock pose in B: (%+.2f, %+.2f) mm, %+.3f deg",
                1e3 * d.measured_X_BD.x, 1e3 * d.measured_X_BD.y, rad2deg(d.measured_X_BD.yaw));
  text(2, line);
  std::snprintf(line, sizeof(line),
                "camera error measured: tilt shift (%+.1f, %+.1f) mm, twist %+.3f deg",
                1e3 * d.tilt_shift_B_m.x(), 1e3 * d.tilt_shift_B_m.y(), d.twist_deg);
  text(3, line);
  // (b) Positioning trajectory in the designated docking frame (the paper's Fig. 9(a)), and (c)
  // heading and lateral error over the positioning time, stages marked.
  const sim::Solid* st = sc.world.findStation(sc.task.goal_station);
  if (!st || !st->has_dock || d.events.empty()) return img;
  const double t0 = d.events.front().t_s;
  std::vector<cv::Point2d> path, back, yaw_t, lat_t;
  double xmin = -0.05, xmax = 0.05, ymax = 0.01, yawmax = 0.5;
  for (const auto& smp : r.samples) {
    if (smp.t_s < t0 - 2.0) continue;
    const Pose2 e = st->X_WB_dock.inverse() * smp.X_WB_true;
    (smp.cycle.v_mps < -1e-3 ? back : path).emplace_back(e.x, 1e3 * e.y);
    xmin = std::min(xmin, e.x);
    xmax = std::max(xmax, e.x);
    ymax = std::max(ymax, std::abs(e.y));
    yawmax = std::max(yawmax, std::abs(rad2deg(e.yaw)));
    yaw_t.emplace_back(smp.t_s, rad2deg(e.yaw));
    lat_t.emplace_back(smp.t_s, 1e3 * e.y);
  }
  ymax = 1e3 * std::ceil(ymax * 100.0) / 100.0;
  const Axes tr{cv::Rect(590, 40, 320, 440), xmin - 0.05, xmax + 0.05, -ymax, ymax};
  drawAxes(img, tr, "B in the docking frame", "along the station [m]", "mm", 0.5,
           ymax > 40 ? 20.0 : (ymax > 10 ? 5.0 : 2.0));
  for (const auto& p : path) cv::circle(img, tr.map(p.x, p.y), 1, cv::Scalar(180, 60, 20), 1);
  for (const auto& p : back) cv::circle(img, tr.map(p.x, p.y), 1, cv::Scalar(40, 40, 220), 1);
  cv::drawMarker(img, tr.map(0.0, 0.0), cv::Scalar(0, 150, 0), cv::MARKER_CROSS, 16, 2);
  if (!path.empty()) {
    cv::drawMarker(img, tr.map(path.back().x, path.back().y), cv::Scalar(0, 0, 200),
                   cv::MARKER_TILTED_CROSS, 12, 2);
  }
  cv::putText(img, "forward (blue), backing up (red), designated (green), final (red x)",
              cv::Point(560, 540), cv::FONT_HERSHEY_SIMPLEX, 0.4, ink, 1, cv::LINE_AA);
  const double t1 = std::max(t0 + 1.0, r.sim_time_s);
  yawmax = std::ceil(yawmax);
  const Axes hy{cv::Rect(990, 40, 300, 180), t0 - 2.0, t1, -yawmax, yawmax};
  drawAxes(img, hy, "heading error (deg)", "t [s]", "deg", t1 - t0 > 40 ? 10.0 : 5.0,
           yawmax > 4 ? 2.0 : 0.5);
  polyline(img, hy, yaw_t, cv::Scalar(180, 60, 20), 2);
  const Axes la{cv::Rect(990, 300, 300, 180), t0 - 2.0, t1, -ymax, ymax};
  drawAxes(img, la, "lateral error (mm)", "t [s]", "mm", t1 - t0 > 40 ? 10.0 : 5.0,
           ymax > 40 ? 20.0 : (ymax > 10 ? 5.0 : 2.0));
  polyline(img, la, lat_t, cv::Scalar(180, 60, 20), 2);
  for (std::size_t i = 0; i < d.events.size(); ++i) {
    const auto& e = d.events[i];
    for (const Axes* ax : {&hy, &la}) {
      cv::line(img, ax->map(e.t_s, ax->y0), ax->map(e.t_s, ax->y1), cv::Scalar(160, 160, 160), 1);
    }
    // Stage names in three staggered rows below the lower panel.
    cv::putText(img, navigation::toString(e.stage),
                la.map(e.t_s, la.y0) + cv::Point(2, 44 + 12 * static_cast<int>(i % 3)),
                cv::FONT_HERSHEY_SIMPLEX, 0.33, ink, 1, cv::LINE_AA);
  }
  return img;
}

cv::Mat approachSheet(const sim::RunResult& r) {
  const sim::GraspResult& g = r.grasp;
  cv::Mat img(2 * 150 + 30, 4 * 170 + 10, CV_8UC3, cv::Scalar(255, 255, 255));
  std::vector<std::pair<cv::Mat, std::string>> tiles;
  const int n = static_cast<int>(g.views.size());
  for (int k = 0; k < 6 && n > 0; ++k) {
    const int i = std::min(n - 1, static_cast<int>(std::lround(k * (n - 1) / 5.0)));
    tiles.emplace_back(g.views[static_cast<std::size_t>(i)],
                       "look " + std::to_string(i + 1) + ": " +
                           manipulation::toString(g.steps[static_cast<std::size_t>(i)].behaviour));
  }
  if (!g.catch_view.empty()) tiles.emplace_back(g.catch_view, "catch: down to the grasp");
  for (std::size_t t = 0; t < tiles.size() && t < 8; ++t) {
    const int col = static_cast<int>(t % 4), row = static_cast<int>(t / 4);
    const cv::Rect at(10 + 170 * col, 25 + 150 * row, 160, 120);
    if (tiles[t].first.size() == at.size()) tiles[t].first.copyTo(img(at));
    cv::putText(img, tiles[t].second, at.tl() + cv::Point(0, 134), cv::FONT_HERSHEY_SIMPLEX, 0.38,
                cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  }
  cv::putText(img,
              std::string(g.success ? "grasped" : "grasp failed") + " (" + g.method + ", " +
                  std::to_string(g.iterations) + " looks)",
              cv::Point(10, 16), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(40, 40, 40), 1,
              cv::LINE_AA);
  return img;
}

cv::Mat featureErrorPlot(const sim::RunResult& r) {
  const sim::GraspResult& g = r.grasp;
  cv::Mat img(420, 760, CV_8UC3, cv::Scalar(255, 255, 255));
  const int n = std::max<int>(2, static_cast<int>(g.steps.size()));
  // Each error divided by its value at the first look (0 when it was 0), so all six share an axis.
  const char* names[6] = {"xg", "yg", "size", "ratio along", "ratio across", "angle"};
  const cv::Scalar colours[6] = {{180, 60, 20}, {40, 160, 40}, {20, 20, 200},
                                 {200, 0, 200}, {0, 160, 200}, {90, 90, 90}};
  const Axes a{cv::Rect(70, 40, 640, 300), 1.0, static_cast<double>(n), -1.2, 1.2};
  drawAxes(img, a, "feature errors over the looks, each over its first value", "look", "",
           n > 30 ? 10.0 : 5.0, 0.5);
  for (int k = 0; k < 6; ++k) {
    const double e0 = g.steps.empty() ? 0.0 : std::abs(g.steps.front().errors[k]);
    std::vector<cv::Point2d> pts;
    for (std::size_t i = 0; i < g.steps.size(); ++i) {
      pts.emplace_back(static_cast<double>(i + 1),
                       e0 > 0 ? std::clamp(g.steps[i].errors[k] / e0, -1.2, 1.2) : 0.0);
    }
    polyline(img, a, pts, colours[k], 2);
    cv::putText(img, names[k], cv::Point(70 + 105 * k, 395), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                colours[k], 1, cv::LINE_AA);
  }
  return img;
}

cv::Mat memoryPlot(const std::vector<double>& rss_mb) {
  cv::Mat img(360, 640, CV_8UC3, cv::Scalar(255, 255, 255));
  double top = 1.0;
  for (const double m : rss_mb) top = std::max(top, m);
  top = std::ceil(top * 1.2 / 50.0) * 50.0;
  const double n = std::max<double>(1.0, static_cast<double>(rss_mb.size()));
  const Axes a{cv::Rect(70, 40, 540, 260), 0.0, n, 0.0, top};
  drawAxes(img, a, "mmh serve: resident memory after each order", "orders finished", "MB",
           std::max(1.0, std::ceil(n / 10.0)), top / 5.0);
  std::vector<cv::Point2d> pts;
  for (std::size_t i = 0; i < rss_mb.size(); ++i)
    pts.push_back({static_cast<double>(i + 1), rss_mb[i]});
  polyline(img, a, pts, cv::Scalar(200, 80, 30), 2);
  for (const cv::Point2d& p : pts) cv::circle(img, a.map(p.x, p.y), 3, cv::Scalar(200, 80, 30), -1);
  return img;
}

cv::Mat trajectoryPlot(const sim::Scenario& sc, const sim::RunResult& r) {
  cv::Mat img(580, 1200, CV_8UC3, cv::Scalar(255, 255, 255));
  drawFloorPanel(img, sc, r);
  drawTimePanels(img, r);
  return img;
}

}  // namespace mmh::app
