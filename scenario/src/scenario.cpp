#include "mmh/scenario/scenario.hpp"

#include <cmath>
#include <cstdio>
#include <set>

#include "mmh/mission/robot_loop.hpp"
#include "mmh/mission/task_file.hpp"

namespace mmh::sim {

namespace {

void loadFaults(const ConfigNode& root, int dof, SimOptions* sim) {
  if (!root.has("faults")) return;
  const ConfigNode f = root.child("faults");
  sim->wheel_slip_sigma = f.numberOr("wheel_slip_sigma", sim->wheel_slip_sigma, 0.0, 0.5);
  sim->camera_noise_sigma = f.numberOr("camera_noise_sigma", sim->camera_noise_sigma, 0.0, 100.0);
  sim->hand_eye_error = f.poseOr("hand_eye_error", sim->hand_eye_error);
  if (f.has("workpiece_falls_off_at_s")) {
    sim->workpiece_falls_off_at_s = f.number("workpiece_falls_off_at_s", 0.0, 1e5);
  }
  if (f.has("slip_bursts")) {
    for (const ConfigNode& b : f.list("slip_bursts")) {
      sim->slip_bursts.push_back({b.number("at_s", 0.0, 1e5), b.number("duration_s", 0.0, 1e5),
                                  b.numberOr("sigma", 0.3, 0.0, 0.5)});
    }
  }
  if (f.has("stuck_wheels")) {
    for (const ConfigNode& b : f.list("stuck_wheels")) {
      sim->stuck_wheels.push_back({b.number("at_s", 0.0, 1e5), b.number("duration_s", 0.0, 1e5),
                                   b.choice("wheel", {"left", "right"}) == "left"});
    }
  }
  if (f.has("camera_knock")) {
    // `camera_knock: {at_s, xyz: [m], rpy_deg: [deg]}`: the mount's error from at_s on, in C.
    const ConfigNode k = f.child("camera_knock");
    CameraKnock knock;
    knock.at_s = k.numberOr("at_s", 0.0, 0.0, 1e5);
    const auto xyz = k.numbers("xyz", 3, -0.1, 0.1), rpy = k.numbers("rpy_deg", 3, -30.0, 30.0);
    knock.error = makePose(Eigen::Vector3d(xyz[0], xyz[1], xyz[2]), deg2rad(rpy[0]),
                           deg2rad(rpy[1]), deg2rad(rpy[2]));
    sim->camera_knock = knock;
  }
  if (f.has("joint_stalls")) {
    for (const ConfigNode& b : f.list("joint_stalls")) {
      sim->joint_stalls.push_back({b.number("at_s", 0.0, 1e5), b.number("duration_s", 0.0, 1e5),
                                   b.integer("joint", 0, dof - 1)});
    }
  }
}

/// `plant:` the simulated robot's true physics against the nominal files (plant.hpp); each key
/// present replaces the value in *p.
void loadPlant(const ConfigNode& root, int dof, Plant* p) {
  if (!root.has("plant")) return;
  const ConfigNode n = root.child("plant");
  const auto perJoint = [&](const ConfigNode& a, const char* key, double lim, double scale,
                            std::vector<double>* out) {
    if (!a.has(key)) return;
    out->clear();
    for (const double v : a.numbers(key, dof, -lim, lim)) out->push_back(v * scale);
  };
  if (n.has("arm")) {
    const ConfigNode a = n.child("arm");
    perJoint(a, "joint_zero_offsets_deg", 5.0, kPi / 180.0, &p->arm.joint_zero_offset_rad);
    perJoint(a, "link_length_errors_m", 0.05, 1.0, &p->arm.link_length_error_m);
    p->arm.encoder_resolution_rad = deg2rad(
        a.numberOr("encoder_resolution_deg", rad2deg(p->arm.encoder_resolution_rad), 0.0, 1.0));
    p->arm.backlash_rad =
        deg2rad(a.numberOr("backlash_deg", rad2deg(p->arm.backlash_rad), 0.0, 2.0));
    p->arm.sag_rad_per_m =
        deg2rad(a.numberOr("sag_deg_per_m", rad2deg(p->arm.sag_rad_per_m), 0.0, 2.0));
    p->arm.tracking_lag_s = a.numberOr("tracking_lag_s", p->arm.tracking_lag_s, 0.0, 1.0);
    p->arm.ring_rad = deg2rad(a.numberOr("ring_deg", rad2deg(p->arm.ring_rad), 0.0, 2.0));
    p->arm.ring_hz = a.numberOr("ring_hz", p->arm.ring_hz, 0.1, 100.0);
    p->arm.ring_decay_s = a.numberOr("ring_decay_s", p->arm.ring_decay_s, 0.001, 5.0);
  }
  if (n.has("base")) {
    const ConfigNode b = n.child("base");
    if (b.has("wheel_radius_errors")) {
      const auto e = b.numbers("wheel_radius_errors", 2, -0.1, 0.1);
      p->base.wheel_radius_error_left = e[0];
      p->base.wheel_radius_error_right = e[1];
    }
    p->base.wheel_separation_error =
        b.numberOr("wheel_separation_error", p->base.wheel_separation_error, -0.1, 0.1);
    p->base.deadband_mps = b.numberOr("deadband_mps", p->base.deadband_mps, 0.0, 0.1);
    p->base.tilt_rad_per_m =
        deg2rad(b.numberOr("tilt_deg_per_m", rad2deg(p->base.tilt_rad_per_m), 0.0, 5.0));
    p->base.caster_swivel_rad =
        deg2rad(b.numberOr("caster_swivel_deg", rad2deg(p->base.caster_swivel_rad), -10.0, 10.0));
    p->base.caster_swivel_m = b.numberOr("caster_swivel_m", p->base.caster_swivel_m, 0.001, 1.0);
  }
  if (n.has("camera")) {
    const ConfigNode c = n.child("camera");
    p->camera.focal_error = c.numberOr("focal_error", p->camera.focal_error, -0.1, 0.1);
    if (c.has("principal_point_error_px")) {
      const auto e = c.numbers("principal_point_error_px", 2, -50.0, 50.0);
      p->camera.principal_point_error_px = {e[0], e[1]};
    }
    if (c.has("distortion_residual")) {
      const auto d = c.numbers("distortion_residual", 5, -0.5, 0.5);
      for (std::size_t i = 0; i < 5; ++i) p->camera.distortion_residual[i] = d[i];
    }
    p->camera.zoom_repeatability =
        c.numberOr("zoom_repeatability", p->camera.zoom_repeatability, 0.0, 0.1);
    p->camera.latency_frames = c.integerOr("latency_frames", p->camera.latency_frames, 0, 3);
    p->camera.response_gamma = c.numberOr("response_gamma", p->camera.response_gamma, 0.5, 2.0);
    p->camera.rolling_shutter_s =
        c.numberOr("rolling_shutter_s", p->camera.rolling_shutter_s, 0.0, 0.1);
  }
  if (n.has("gripper")) {
    const ConfigNode g = n.child("gripper");
    p->gripper.fingers_in_view = g.booleanOr("fingers_in_view", p->gripper.fingers_in_view);
    if (g.has("finger_rgb")) {
      const auto c = g.numbers("finger_rgb", 3, 0.0, 255.0);
      p->gripper.finger_rgb = {c[0], c[1], c[2]};
    }
    if (g.has("finger_size_error_m")) {
      const auto e = g.numbers("finger_size_error_m", 3, -0.01, 0.01);
      p->gripper.finger_size_error_m = {e[0], e[1], e[2]};
    }
  }
  p->tool_error = n.poseOr("tool_error", p->tool_error);
}

void loadTolerances(const ConfigNode& root, Tolerances* t) {
  if (!root.has("tolerances")) return;
  const ConfigNode n = root.child("tolerances");
  t->stop_m = n.numberOr("stop_m", t->stop_m, 1e-4, 1.0);
  t->dock_longitudinal_m = n.numberOr("dock_longitudinal_m", t->dock_longitudinal_m, 1e-5, 0.5);
  t->dock_lateral_m = n.numberOr("dock_lateral_m", t->dock_lateral_m, 1e-5, 0.5);
  t->dock_yaw_deg = n.numberOr("dock_yaw_deg", t->dock_yaw_deg, 1e-3, 10.0);
  t->grasp_position_m = n.numberOr("grasp_position_m", t->grasp_position_m, 1e-5, 0.05);
  t->grasp_angle_deg = n.numberOr("grasp_angle_deg", t->grasp_angle_deg, 1e-3, 10.0);
  t->place_position_m = n.numberOr("place_position_m", t->place_position_m, 1e-5, 0.05);
  t->place_angle_deg = n.numberOr("place_angle_deg", t->place_angle_deg, 1e-3, 10.0);
}

void loadTeaching(const ConfigNode& root, Teaching* t) {
  if (!root.has("teaching")) return;
  const ConfigNode n = root.child("teaching");
  t->placing_error_m = n.numberOr("placing_error_m", t->placing_error_m, 0.0, 0.05);
  t->placing_error_deg = n.numberOr("placing_error_deg", t->placing_error_deg, 0.0, 10.0);
  t->dock_placing_error_m = n.numberOr("dock_placing_error_m", t->dock_placing_error_m, 0.0, 0.05);
  t->dock_placing_error_deg =
      n.numberOr("dock_placing_error_deg", t->dock_placing_error_deg, 0.0, 10.0);
}

void loadSensor(const ConfigNode& root, SensorOptions* o) {
  if (!root.has("sensor")) return;
  const ConfigNode n = root.child("sensor");
  o->supersampling = n.integerOr("supersampling", o->supersampling, 1, 8);
  o->exposure_s = n.numberOr("exposure_s", o->exposure_s, 0.0, 0.1);
  o->auto_exposure_tau_s = n.numberOr("auto_exposure_tau_s", o->auto_exposure_tau_s, 0.0, 60.0);
  o->auto_exposure_target = n.numberOr("auto_exposure_target", o->auto_exposure_target, 0.05, 0.95);
  o->vignetting = n.numberOr("vignetting", o->vignetting, 0.0, 0.9);
  o->soft_shadows = n.booleanOr("soft_shadows", o->soft_shadows);
  o->frame_drop_rate = n.numberOr("frame_drop_rate", o->frame_drop_rate, 0.0, 1.0);
  if (n.has("stalls")) {
    for (const ConfigNode& st : n.list("stalls")) {
      o->stalls.push_back({st.number("at_s", 0.0, 1e5), st.number("duration_s", 0.0, 1e5)});
    }
  }
}

/// The world must draw the station's ring with the station's code (its size).
void checkRing(const ConfigNode& task, const std::string& key, const Scenario& sc,
               const std::string& station) {
  const FloorMark* ring = sc.world.findMark(station);
  if (!ring || ring->shape != FloorMark::Shape::kRing) {
    task.fail(key, "no ring mark named '" + station + "' in world.marks");
  }
  const navigation::Station* st = sc.robot.site.findNode(station);
  if (std::abs(ring->outer_radius_m - st->ring_outer_radius_m) >
      sc.robot.site.ring_code_tolerance_m) {
    task.fail(key, "the world's ring '" + ring->name + "' has outer radius " +
                       std::to_string(ring->outer_radius_m) + " m, but " + sc.files.site +
                       " codes the station as " + std::to_string(st->ring_outer_radius_m) + " m");
  }
}

/// The world a task is run in must hold what the task names: each place station a fixture, the
/// first pick station the workpiece, each station its ring with the station's code.
void checkJobsInWorld(const ConfigNode& task, const Scenario& s) {
  const std::vector<ConfigNode> jobs = task.list("jobs");
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const std::string& place = s.task.jobs[i].place_station;
    if (!s.world.findFixture(place)) {
      jobs[i].fail("place", "the station '" + place + "' has no fixture in world.fixtures");
    }
  }
  if (s.world.workpieces.empty()) task.fail("jobs", "the world has no workpiece to transfer");
  const Solid* first = s.world.findStation(s.task.jobs.front().pick_station);
  const Eigen::Vector3d p = s.world.workpieces.front().X_WP.translation();
  const Eigen::Vector2d p_S = first ? first->X_WS.inverse().apply(p.head<2>()) : p.head<2>();
  if (!first || std::abs(p_S.x()) > 0.5 * first->size_m.x() ||
      std::abs(p_S.y()) > 0.5 * first->size_m.y()) {
    task.fail("jobs", "the workpiece does not lie on the first job's pick station '" +
                          s.task.jobs.front().pick_station + "'");
  }
  for (const mission::Job& j : s.task.jobs) {
    checkRing(task, "jobs", s, j.pick_station);
    checkRing(task, "jobs", s, j.place_station);
  }
}

/// The task as the robot reads it (mission::readTask), then checked against this world.
void loadTask(const ConfigNode& root, Scenario* s) {
  const ConfigNode task = root.child("task");
  mission::TaskFile f = mission::readTask(task, s->robot);
  s->task = f.task;
  s->max_time_s = f.max_time_s;
  s->reference = f.reference;
  s->pick_views = f.pick_views;
  s->place_views = f.place_views;
  s->deck_view = f.deck_view;
  s->check_view = f.check_view;
  s->dock_offset_B = f.dock_offset_B;
  if (!s->task.jobs.empty()) {
    checkJobsInWorld(task, *s);
    return;
  }
  if (s->task.pick && s->world.workpieces.empty()) {
    task.fail("pick", "the world has no workpieces to pick");
  }
  checkRing(task, "goal_station", *s, s->task.goal_station);
}

/// The junctions' rings are drawn with their codes, and the branches the world draws after each
/// ring (its strips within 1.5 m ahead, told apart by direction as the robot tells them) are the
/// ones the site graph lists for it.
void checkJunctions(const ConfigNode& root, const Scenario& s) {
  const navigation::Site& site = s.robot.site;
  const ConfigNode world = root.child("world");
  std::vector<const DesignatedPath*> paths;
  if (!s.world.path.empty()) paths.push_back(&s.world.path);
  for (const DesignatedPath& b : s.world.branches) paths.push_back(&b);
  for (const navigation::Station& j : site.junctions) {
    const FloorMark* ring = s.world.findMark(j.name);
    if (!ring) continue;  // a junction this world does not lay out
    checkRing(world, "marks", s, j.name);
    const Eigen::Vector2d p_J(ring->X_WK.x, ring->X_WK.y);
    // The way in: the tangent of the drawn path nearest the ring.
    double best = 1e9, theta_in = 0.0;
    for (const DesignatedPath* dp : paths) {
      for (const Pose2& X : dp->samples) {
        const double d = (Eigen::Vector2d(X.x, X.y) - p_J).norm();
        if (d < best) {
          best = d;
          theta_in = X.yaw;
        }
      }
    }
    if (best > 0.05) {
      world.fail("marks", "the junction ring '" + j.name + "' does not lie on a drawn path");
    }
    const Eigen::Vector2d L_in(std::cos(theta_in), std::sin(theta_in));
    std::set<navigation::Turn> drawn, listed;
    for (const FloorMark& m : s.world.marks) {
      if (m.shape != FloorMark::Shape::kStrip || m.docking) continue;
      const Eigen::Vector2d d = Eigen::Vector2d(m.X_WK.x, m.X_WK.y) - p_J;
      if (d.dot(L_in) <= 0.0 || d.norm() > 1.5) continue;
      Eigen::Vector2d dir(std::cos(m.X_WK.yaw), std::sin(m.X_WK.yaw));
      if (dir.dot(d) < 0.0) dir = -dir;
      drawn.insert(navigation::turnOfAngle(wrapAngle(std::atan2(dir.y(), dir.x()) - theta_in),
                                           site.branch_split_rad));
    }
    for (const navigation::SiteEdge* e : site.outgoing(j.name)) listed.insert(*e->turn);
    for (const navigation::Turn t : drawn) {
      if (!listed.count(t)) {
        world.fail("branches", std::string("the marks branch ") + navigation::toString(t) +
                                   " after the junction ring '" + j.name + "', but " +
                                   s.files.site + " lists no such edge leaving it");
      }
    }
    for (const navigation::Turn t : listed) {
      if (!drawn.count(t)) {
        world.fail("branches", std::string("") + s.files.site + " has a " +
                                   navigation::toString(t) + " branch leaving '" + j.name +
                                   "', but the world draws no strips there");
      }
    }
  }
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.3f", v);
  return b;
}

/// The goal station's dock must agree with the site's layout: the docking mark where the site
/// puts it relative to the designated pose, the ring ahead on its centreline, a positioning strip
/// at it along its axis. Else the docked pose the robot reaches is not the designated one.
void checkDock(const ConfigNode& root, const Scenario& s, const std::string& goal) {
  const ConfigNode task = root.child("task");
  const Solid* station = s.world.findStation(goal);
  if (!station) {
    task.fail("dock", "no station named '" + goal + "' in world.stations to dock at");
  }
  const ConfigNode world = root.child("world");
  const std::vector<ConfigNode> stations = world.list("stations");
  for (const ConfigNode& st : stations) {
    if (st.stringOr("name", "") != goal) continue;
    if (!station->has_dock) {
      st.fail("dock", "the task docks at '" + goal +
                          "', but its station has no dock: {pose: {xy, yaw_deg}, mark: {xy, "
                          "yaw_deg}}");
    }
    const ConfigNode d = st.child("dock");
    const navigation::DockingLayout& lay = s.robot.site.docking;
    const Pose2& X_WB = station->X_WB_dock;
    const Pose2 X_BD = X_WB.inverse() * station->X_WD;
    const double yaw_mod = std::remainder(X_BD.yaw, kPi);
    if ((Eigen::Vector2d(X_BD.x, X_BD.y) - lay.p_BD).norm() > 0.002 ||
        std::abs(yaw_mod) > deg2rad(0.2)) {
      d.fail("mark", "lies at (" + fmt(X_BD.x) + ", " + fmt(X_BD.y) + ") m, " +
                         fmt(rad2deg(yaw_mod)) + " deg from the dock pose; " + s.files.site +
                         " docking.mark_xy_m puts it at (" + fmt(lay.p_BD.x()) + ", " +
                         fmt(lay.p_BD.y()) + ") m, parallel (within 2 mm, 0.2 deg)");
    }
    const FloorMark* ring = s.world.findMark(goal);
    const Eigen::Vector2d p_BK = X_WB.inverse().apply({ring->X_WK.x, ring->X_WK.y});
    if (std::abs(p_BK.x() - lay.ring_ahead_m) > 0.02 || std::abs(p_BK.y()) > 0.01) {
      d.fail("pose", "the ring '" + ring->name + "' lies at (" + fmt(p_BK.x()) + ", " +
                         fmt(p_BK.y()) + ") m from the dock pose; " + s.files.site +
                         " docking.ring_ahead_m puts it " + fmt(lay.ring_ahead_m) +
                         " m ahead on its centreline (within 2 cm, 1 cm across)");
    }
    bool strip = false;
    for (const FloorMark& m : s.world.marks) {
      if (m.shape != FloorMark::Shape::kStrip || m.docking) continue;
      const Pose2 X_BK = X_WB.inverse() * m.X_WK;
      strip = strip || (std::hypot(X_BK.x, X_BK.y) < 0.1 &&
                        std::abs(std::remainder(X_BK.yaw, kPi)) < deg2rad(2.0));
    }
    if (!strip) {
      d.fail("pose", "no positioning strip along the station's axis within 0.1 m of the dock pose");
    }
    return;
  }
  task.fail("dock", "the station '" + goal + "' is not in world.stations");
}

void loadVariations(const ConfigNode& root, Variations* v) {
  if (!root.has("variations")) return;
  const ConfigNode n = root.child("variations");
  v->start_xy_m = n.numberOr("start_xy_m", 0.0, 0.0, 5.0);
  v->start_yaw_deg = n.numberOr("start_yaw_deg", 0.0, 0.0, 90.0);
  v->obstacle_xy_m = n.numberOr("obstacle_xy_m", 0.0, 0.0, 5.0);
  v->illumination = loadRange(n, "illumination", 0.05, 5.0);
  v->wheel_slip_sigma = loadRange(n, "wheel_slip_sigma", 0.0, 0.5);
  v->camera_noise_sigma = loadRange(n, "camera_noise_sigma", 0.0, 100.0);
  v->hand_eye_xyz_m = n.numberOr("hand_eye_xyz_m", 0.0, 0.0, 0.1);
  v->hand_eye_rpy_deg = n.numberOr("hand_eye_rpy_deg", 0.0, 0.0, 10.0);
  v->frame_drop_rate = loadRange(n, "frame_drop_rate", 0.0, 1.0);
  v->hand_eye_offset_m = n.numberOr("hand_eye_offset_m", 0.0, 0.0, 0.2);
  v->hand_eye_angle_deg = n.numberOr("hand_eye_angle_deg", 0.0, 0.0, 30.0);
  v->plant_joint_zero_deg = n.numberOr("plant_joint_zero_deg", 0.0, 0.0, 5.0);
  v->plant_link_length_m = n.numberOr("plant_link_length_m", 0.0, 0.0, 0.05);
  v->plant_wheel_radius = n.numberOr("plant_wheel_radius", 0.0, 0.0, 0.1);
  v->plant_wheel_separation = n.numberOr("plant_wheel_separation", 0.0, 0.0, 0.1);
  v->plant_focal = n.numberOr("plant_focal", 0.0, 0.0, 0.1);
  v->plant_principal_point_px = n.numberOr("plant_principal_point_px", 0.0, 0.0, 50.0);
  v->mark_wear = loadRange(n, "mark_wear", 0.0, 0.5);
  v->plant_tracking_lag_s = loadRange(n, "plant_tracking_lag_s", 0.0, 1.0);
  v->plant_ring_deg = loadRange(n, "plant_ring_deg", 0.0, 2.0);
  v->plant_tilt_deg_per_m = loadRange(n, "plant_tilt_deg_per_m", 0.0, 5.0);
  v->plant_caster_swivel_deg = loadRange(n, "plant_caster_swivel_deg", -10.0, 10.0);
  v->plant_response_gamma = loadRange(n, "plant_response_gamma", 0.5, 2.0);
}

}  // namespace

Range loadRange(const ConfigNode& n, const std::string& key, double lo, double hi) {
  Range r;
  if (!n.has(key)) return r;
  const auto v = n.numbers(key, 2, lo, hi);
  if (v[1] < v[0]) n.fail(key, "must be [low, high] with low <= high");
  return {true, v[0], v[1]};
}

Scenario loadScenario(const std::string& path) {
  const ConfigNode root = ConfigNode::loadFile(path);
  Scenario s;
  s.file = path;
  s.name = root.string("name");
  s.description = root.stringOr("description", "");
  s.files.robot = root.pathOr("robot_file", "../robot.yaml");
  s.files.camera = root.pathOr("camera_file", "../camera.yaml");
  s.files.perception = root.pathOr("perception_file", "../perception.yaml");
  s.files.navigation = root.pathOr("navigation_file", "../navigation.yaml");
  s.files.site = root.pathOr("site_file", "../site.yaml");
  s.files.mission = root.pathOr("mission_file", "../mission.yaml");
  s.files.mapping = root.pathOr("mapping_file", "../mapping.yaml");
  s.files.manipulation = root.pathOr("manipulation_file", "../manipulation.yaml");
  s.robot = mission::loadRobotConfig(s.files);
  const navigation::Site& site = s.robot.site;
  s.world = loadWorld(root.child("world"),
                      {site.strip_length_m, site.strip_width_m, site.ring_inner_ratio,
                       site.docking.mark_length_m, site.docking.mark_width_m});
  // The world draws the site's marks: a strip of another size is a configuration error.
  for (const FloorMark& m : s.world.marks) {
    if (m.shape != FloorMark::Shape::kStrip || m.docking) continue;
    if (std::abs(m.length_m - site.strip_length_m) > 1e-3 ||
        std::abs(m.width_m - site.strip_width_m) > 1e-3) {
      root.child("world").fail(
          "marks", "a strip of " + std::to_string(m.length_m) + " x " + std::to_string(m.width_m) +
                       " m, but " + s.files.site + " (marks.strip_length_m, strip_width_m) says " +
                       std::to_string(site.strip_length_m) + " x " +
                       std::to_string(site.strip_width_m) + " m; perception would reject it");
    }
  }

  const ConfigNode start = root.child("start");
  const auto xy = start.numbers("xy", 2, -1e4, 1e4);
  s.X_WB0 = {xy[0], xy[1], deg2rad(start.number("yaw_deg", -360.0, 360.0))};
  s.start_arm_pose = start.stringOr("arm_pose", s.start_arm_pose);
  if (!s.robot.arm.hasNamedPose(s.start_arm_pose)) {
    start.fail("arm_pose", "no such named pose in " + s.files.robot);
  }
  // The simulator's body is the robot file's (its links, its tool housing).
  s.sim.body.geometry = s.robot.body;
  // ... and its deck's check plate, painted as the robot file says.
  if (const auto& plate = s.robot.carry.check_plate) {
    DeckPlate d;
    d.p_B = Eigen::Vector3d(plate->xy_B_m.x(), plate->xy_B_m.y(), s.robot.carry.p_B_deck_slot.z());
    d.size_m = Eigen::Vector3d(plate->size_m.x(), plate->size_m.y(), 0.002);
    d.color = Rgb(plate->color_rgb[0], plate->color_rgb[1], plate->color_rgb[2]);
    s.sim.deck_plate = d;
  }
  loadTask(root, &s);
  checkJunctions(root, s);
  if (s.task.dock) checkDock(root, s, s.task.goal_station);
  for (const mission::Job& j : s.task.jobs) {
    checkDock(root, s, j.pick_station);
    checkDock(root, s, j.place_station);
  }
  s.sim.seed = static_cast<uint64_t>(root.integer("seed", 0, 2147483647));
  loadFaults(root, s.robot.arm.dof(), &s.sim);
  // The plant file first (config/plant.yaml unless the scenario names another), then the
  // scenario's own `plant:` keys over it.
  s.files_plant = root.pathOr("plant_file", "../plant.yaml");
  {
    const ConfigNode pf = ConfigNode::loadFile(s.files_plant);
    loadPlant(pf, s.robot.arm.dof(), &s.sim.plant);
    pf.finish();
  }
  loadPlant(root, s.robot.arm.dof(), &s.sim.plant);
  loadSensor(root, &s.sim.sensor);
  loadVariations(root, &s.variations);
  loadTolerances(root, &s.tolerances);
  loadTeaching(root, &s.teaching);
  root.finish();
  return s;
}

Scenario withNavigationFile(const Scenario& scenario, const std::string& path) {
  Scenario s = scenario;
  s.files.navigation = path;
  s.navigation_override = path;
  s.robot.navigation = navigation::loadNavigationFile(path, mission::robotShapeOf(s.robot.base));
  mission::checkGaze(s.robot, s.files);
  return s;
}

}  // namespace mmh::sim
