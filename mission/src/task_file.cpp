#include "mmh/mission/task_file.hpp"

#include <cstdio>

#include "mmh/common/geometry.hpp"
#include "mmh/mission/robot_loop.hpp"

namespace mmh::mission {

namespace {

/// `jobs: [{pick: {station}, place: {station}}, ...]`: stations of the site; one workpiece, so a
/// later job picks it where the job before placed it.
void readJobs(const ConfigNode& task, const RobotConfig& robot, Task* t) {
  for (const ConfigNode& j : task.list("jobs")) {
    Job job;
    job.pick_station = j.child("pick").string("station");
    job.place_station = j.child("place").string("station");
    for (const std::string* st : {&job.pick_station, &job.place_station}) {
      if (!robot.site.find(*st)) {
        j.fail(st == &job.pick_station ? "pick" : "place", "no station '" + *st + "' in the site");
      }
    }
    if (!t->jobs.empty() && t->jobs.back().place_station != job.pick_station) {
      j.fail("pick", "the workpiece lies on '" + t->jobs.back().place_station +
                         "' after the job before; a later job picks it there");
    }
    t->jobs.push_back(job);
  }
  if (t->jobs.empty()) task.fail("jobs", "needs at least one job");
  t->goal_station = t->jobs.back().place_station;
}

/// `taught_views: {pick: {STATION: FILE}, deck: FILE, place: {STATION: FILE}, check: FILE, dock:
/// FILE}`: each station one
/// of the jobs picks (or places) at.
void readTaughtViews(const ConfigNode& views, TaskFile* f) {
  const auto stations = [&](const std::string& kind,
                            std::map<std::string, manipulation::ServoReference>* out) {
    if (!views.has(kind)) return;
    const ConfigNode n = views.child(kind);
    for (const std::string& station : n.keys()) {
      bool used = false;
      for (const Job& j : f->task.jobs) {
        used |= (kind == "pick" ? j.pick_station : j.place_station) == station;
      }
      if (!used) n.fail(station, "no job " + kind + "s at '" + station + "'");
      (*out)[station] = loadReference(n.pathOf(station));
    }
  };
  stations("pick", &f->pick_views);
  stations("place", &f->place_views);
  if (views.has("deck")) f->deck_view = loadReference(views.pathOf("deck"));
  if (views.has("check")) f->check_view = loadReference(views.pathOf("check"));
  if (views.has("dock")) f->dock_offset_B = loadDockOffset(views.pathOf("dock"));
  views.finish();
}

}  // namespace

void TaughtViews::apply(RobotLoop& loop) const {
  using View = RobotLoop::TaughtView;
  if (dock_offset_B) loop.setTaughtDockOffset(*dock_offset_B);
  for (const auto& [station, v] : pick_views) loop.setTaughtView(View::kPick, station, v);
  for (const auto& [station, v] : place_views) loop.setTaughtView(View::kPlace, station, v);
  if (deck_view) loop.setTaughtView(View::kDeck, "", *deck_view);
  if (check_view) loop.setTaughtView(View::kCheck, "", *check_view);
}

TaskFile readTask(const ConfigNode& task, const RobotConfig& robot) {
  TaskFile f;
  Task& t = f.task;
  t.arm_pose = task.stringOr("arm_pose", t.arm_pose);
  t.start_before = task.stringOr("start_before", "");
  f.max_time_s = task.number("max_time_s", 1.0, 3600.0);
  if (task.has("jobs")) {
    readJobs(task, robot, &t);
    if (task.has("taught_views")) readTaughtViews(task.child("taught_views"), &f);
  } else {
    t.goal_station = task.string("goal_station");
    t.dock = task.booleanOr("dock", false);
    t.pick = task.booleanOr("pick", false);
    t.start_docked = task.booleanOr("start_docked", false);
    if (task.has("reference_file")) f.reference = loadReference(task.pathOf("reference_file"));
    if (task.has("dock_offset_file")) {
      f.dock_offset_B = loadDockOffset(task.pathOf("dock_offset_file"));
    }
    if (task.has("check_view_file")) f.check_view = loadReference(task.pathOf("check_view_file"));
  }
  if (const TaskProblem e = validateTask(t, robot)) task.fail(e.key, e.message);
  return f;
}

TaskFile loadTaskFile(const std::string& path, const RobotConfig& robot) {
  const ConfigNode root = ConfigNode::loadFile(path);
  TaskFile f = readTask(root.child("task"), robot);
  root.finish();
  return f;
}

manipulation::ServoReference loadReference(const std::string& path) {
  const ConfigNode root = ConfigNode::loadFile(path);
  if (root.integer("version", 0, 1000) != 1) root.fail("version", "only version 1 is read");
  manipulation::ServoReference r;
  const auto c = root.list("corners");
  if (c.size() != 4) root.fail("corners", "needs exactly 4 corners");
  for (int k = 0; k < 4; ++k) {
    const auto uv = c[static_cast<std::size_t>(k)].numbers("px", 2, -1e5, 1e5);
    r.corners_px[k] = {uv[0], uv[1]};
  }
  r.depth_m = root.number("depth_m", 1e-3, 10.0);
  const ConfigNode k = root.child("intrinsics");
  r.fx = k.number("fx", 1.0, 1e6);
  r.fy = k.number("fy", 1.0, 1e6);
  r.cx = k.number("cx", -1e5, 1e5);
  r.cy = k.number("cy", -1e5, 1e5);
  // Absent in a view taught without a dither: the looks then see the face once, unturned.
  r.dither_roll_rad = deg2rad(root.numberOr("dither_roll_deg", 0.0, 0.0, 45.0));
  root.finish();
  r.features = servoFeatures(r.corners_px);
  return r;
}

std::string referenceYaml(const manipulation::ServoReference& r) {
  char b[256];
  std::string out =
      "# The pick's taught view (mmh teach): the workpiece's top face seen from the target\n"
      "# location, 10 cm back from the grasp pose.\nversion: 1\ncorners:\n";
  for (const auto& c : r.corners_px) {
    std::snprintf(b, sizeof(b), "  - {px: [%.4f, %.4f]}\n", c.x(), c.y());
    out += b;
  }
  std::snprintf(b, sizeof(b),
                "depth_m: %.6f\nintrinsics: {fx: %.4f, fy: %.4f, cx: %.4f, cy: %.4f}\n"
                "dither_roll_deg: %.4f  # looked at turned -/+ this about the optical axis\n",
                r.depth_m, r.fx, r.fy, r.cx, r.cy, rad2deg(r.dither_roll_rad));
  return out + b;
}

Eigen::Vector2d loadDockOffset(const std::string& path) {
  const ConfigNode root = ConfigNode::loadFile(path);
  if (root.integer("version", 0, 1000) != 1) root.fail("version", "only version 1 is read");
  const auto p = root.numbers("offset_B_m", 2, -0.1, 0.1);
  root.finish();
  return {p[0], p[1]};
}

std::string dockOffsetYaml(const Eigen::Vector2d& p_B) {
  char b[400];
  std::snprintf(b, sizeof(b),
                "# The docking's taught offset (mmh teach --view dock): the docking mark as the\n"
                "# look-down pose and its reversal saw it from a docking pose, minus where the\n"
                "# site's layout puts it (the arm's joint and link errors), in B.\nversion: 1\n"
                "offset_B_m: [%.6f, %.6f]\n",
                p_B.x(), p_B.y());
  return b;
}

}  // namespace mmh::mission
