#include "mmh/mission/robot_config.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "mmh/mission/gaze.hpp"

namespace mmh::mission {

namespace {
void loadCarry(const ConfigNode& cn, CarryOptions* out) {
  CarryOptions& co = *out;
  const auto slot = cn.numbers("deck_slot_xyz_m", 3, -5.0, 5.0);
  co.p_B_deck_slot = Eigen::Vector3d(slot[0], slot[1], slot[2]);
  co.workpiece_height_m = cn.number("workpiece_height_m", 0.001, 1.0);
  co.drop_clearance_m = cn.number("drop_clearance_m", 0.0, 0.05);
  co.approach_m = cn.number("approach_m", 0.0, 1.0);
  co.deck_look_height_m = cn.number("deck_look_height_m", 0.05, 2.0);
  co.deck_view_tolerance = cn.number("deck_view_tolerance", 0.01, 1.0);
  if (cn.has("check_plate")) {
    const ConfigNode cp = cn.child("check_plate");
    CarryOptions::CheckPlate plate;
    const auto xy = cp.numbers("xy_m", 2, -5.0, 5.0), size = cp.numbers("size_m", 2, 0.005, 1.0);
    plate.xy_B_m = {xy[0], xy[1]};
    plate.size_m = {size[0], size[1]};
    const auto rgb = cp.numbers("color_rgb", 3, 0.0, 255.0);
    for (int i = 0; i < 3; ++i) plate.color_rgb[i] = static_cast<int>(std::lround(rgb[i]));
    plate.max_shift_px = cp.number("max_shift_px", 0.1, 100.0);
    co.check_plate = plate;
  }
}

void loadServo(const ConfigNode& sv, manipulation::ServoOptions* out) {
  manipulation::ServoOptions& s = *out;
  const std::string m = sv.choice("method", {"fuzzy", "fuzzy_fixed", "ibvs"});
  s.method = m == "fuzzy"         ? manipulation::ServoMethod::kFuzzy
             : m == "fuzzy_fixed" ? manipulation::ServoMethod::kFuzzyFixed
                                  : manipulation::ServoMethod::kIbvs;
  s.sets = sv.integer("sets", 3, 101);
  if (s.sets % 2 == 0) sv.fail("sets", "must be odd (one set centred on zero error)");
  s.initial_step = sv.number("initial_step", 0.01, 1.0);
  s.learning_rate = sv.number("learning_rate", 0.0, 1.0);
  const ConfigNode in = sv.child("input_scale");
  const double c_px = in.number("centre_px", 1e-3, 1e4), s_px = in.number("size_px", 1e-3, 1e4);
  const double ratio = in.number("ratio", 1e-6, 10.0),
               ang = deg2rad(in.number("angle_deg", 1e-3, 90.0));
  s.input_scale << c_px, c_px, s_px, ratio, ratio, ang;
  s.approach_centre_px = sv.number("approach_centre_px", 1e-3, 1e4);
  s.approach_size_share = sv.number("approach_size_share", 1e-5, 1.0);
  const ConfigNode fine = sv.child("fine");
  const double fc = fine.number("centre_px", 1e-4, 1e3), fs = fine.number("size_px", 1e-4, 1e3);
  const double fr = fine.number("ratio", 1e-7, 1.0),
               fa = deg2rad(fine.number("angle_deg", 1e-4, 45.0));
  s.fine << fc, fc, fs, fr, fr, fa;
  s.max_translation_m = sv.number("max_translation_m", 1e-4, 1.0);
  s.max_rotation_rad = deg2rad(sv.number("max_rotation_deg", 0.01, 90.0));
  s.max_roll_rad = deg2rad(sv.number("max_roll_deg", 0.01, 90.0));
  s.ibvs_gain = sv.number("ibvs_gain", 1e-3, 10.0);
}

void loadManipulationFile(const std::string& path, RobotConfig* c) {
  const ConfigNode root = ConfigNode::loadFile(path);
  const ConfigNode p = root.child("pick");
  PickOptions& o = c->pick;
  o.target_offset_m = p.number("target_offset_m", 0.0, 1.0);
  o.grasp_depth_m = p.number("grasp_depth_m", 0.0, 0.5);
  o.settle_s = p.number("settle_s", 0.0, 10.0);
  const std::vector<double> dither = p.numbers("dither_roll_deg", 2, 0.0, 20.0);
  if (dither[0] > dither[1]) p.fail("dither_roll_deg", "needs [min, max] with min <= max");
  if (dither[0] == 0.0 && dither[1] > 0.0) {
    p.fail("dither_roll_deg", "a dither needs a positive minimum ([0, 0] turns it off)");
  }
  o.dither_roll_min_rad = deg2rad(dither[0]);
  o.dither_roll_max_rad = deg2rad(dither[1]);
  o.max_iterations = p.integer("max_iterations", 1, 10000);
  o.lift_m = p.number("lift_m", 0.0, 1.0);
  o.top_zoom = p.number("top_zoom", 1.0, 100.0);
  o.face_band = perception::loadHsiBand(p.child("face_color"));
  loadCarry(root.child("carry"), &c->carry);
  const ConfigNode pl = root.child("place");
  PlaceOptions& po = c->place;
  po.top_drop_m = pl.number("top_drop_m", 0.0, 1.0);
  po.retreat_m = pl.number("retreat_m", 0.0, 1.0);
  po.min_free_fill = pl.number("min_free_fill", 0.05, 1.0);
  po.fixture_band = perception::loadHsiBand(pl.child("fixture_color"));
  loadServo(root.child("servo"), &c->servo);
  root.finish();
}
}  // namespace

RobotConfig loadRobotConfig(const RobotFiles& files) {
  RobotConfig c;
  drivers::RobotDescription robot = drivers::loadRobotFile(files.robot);
  c.base = robot.base;
  c.arm = std::move(robot.arm);
  c.gripper = robot.gripper;
  c.body = robot.body;
  c.camera = loadCameraFile(files.camera);
  c.perception = perception::loadPerceptionFile(files.perception);
  c.navigation = navigation::loadNavigationFile(files.navigation, robotShapeOf(c.base));
  c.site = navigation::loadSiteFile(files.site);
  c.perception.landmarks.geometry = markGeometryOf(c.site);
  const ConfigNode mission = ConfigNode::loadFile(files.mission);
  c.supervisor = loadSupervisorOptions(mission.child("supervisor"));
  mission.finish();
  c.map = mapping::loadMappingFile(files.mapping);
  loadManipulationFile(files.manipulation, &c);
  checkGaze(c, files);
  return c;
}

void checkGaze(const RobotConfig& c, const RobotFiles& files) {
  if (!c.navigation.gaze.enabled || !c.arm.hasNamedPose("navigate")) return;
  try {
    WaistGaze(c.arm, c.arm.namedPose("navigate"), c.base, c.navigation.gaze);
  } catch (const InputError& e) {
    throw InputError(files.navigation + ": gaze.max_yaw_deg: " + e.what() + " (the robot of " +
                     files.robot + " in its 'navigate' pose)");
  }
}

navigation::RobotShape robotShapeOf(const drivers::BaseConfig& base) {
  return {base.frontEdgeX(), 0.5 * base.width_m};
}

mapping::Footprint footprintOf(const drivers::BaseConfig& base) {
  return {base.length_m, base.width_m, base.height_m, base.footprint_center_x_m};
}

mapping::Footprint footprintOf(const RobotConfig& c) {
  mapping::Footprint f = footprintOf(c.base);
  if (!c.arm.hasNamedPose("navigate")) return f;
  double x_lo = f.center_x_m - 0.5 * f.length_m, x_hi = f.center_x_m + 0.5 * f.length_m;
  double y_hi = 0.5 * f.width_m;
  const auto take = [&](const Eigen::Vector3d& p, double pad) {
    x_lo = std::min(x_lo, p.x() - pad);
    x_hi = std::max(x_hi, p.x() + pad);
    y_hi = std::max(y_hi, std::abs(p.y()) + pad);
  };
  const Eigen::VectorXd q0 = c.arm.namedPose("navigate");
  const double yaw = c.navigation.gaze.enabled ? c.navigation.gaze.max_yaw_rad : 0.0;
  constexpr int kSwing = 8;  // waist angles over [-yaw, +yaw]
  const Eigen::Vector3d& h = c.body.tool_housing_size_m;
  for (int k = 0; k <= kSwing; ++k) {
    Eigen::VectorXd q = q0;
    q[0] = std::clamp(q0[0] - yaw + 2.0 * yaw * k / kSwing, c.arm.lower()[0], c.arm.upper()[0]);
    for (const Eigen::Isometry3d& F : c.arm.jointFrames(q))
      take(F.translation(), c.body.link_radius_m);
    const Eigen::Isometry3d X_BE = c.arm.forward(q);
    take(X_BE.translation(), c.body.link_radius_m);
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d p_E((corner & 1 ? 0.5 : -0.5) * h.x(),
                                (corner & 2 ? 0.5 : -0.5) * h.y(), corner & 4 ? h.z() : 0.0);
      take(X_BE * p_E, 0.0);
    }
    take((X_BE * c.gripper.X_EG).translation(), 0.5 * c.gripper.max_opening_m);
  }
  f.length_m = x_hi - x_lo;
  f.center_x_m = 0.5 * (x_hi + x_lo);
  f.width_m = 2.0 * y_hi;
  return f;
}

perception::MarkGeometry markGeometryOf(const navigation::Site& site) {
  perception::MarkGeometry g;
  g.strip_length_m = site.strip_length_m;
  g.strip_width_m = site.strip_width_m;
  g.ring_inner_ratio = site.ring_inner_ratio;
  g.ring_outer_radii_m.clear();
  for (const auto* nodes : {&site.stations, &site.junctions}) {
    for (const auto& s : *nodes) g.ring_outer_radii_m.push_back(s.ring_outer_radius_m);
  }
  return g;
}

namespace {
/// On a site graph every leg needs a route.
TaskProblem checkRoute(const navigation::Site& site, const std::string& key,
                       const std::string& from, const std::string& to) {
  if (!site.hasGraph() || site.route(from, to)) return {};
  return {key, "no route from '" + from + "' to '" + to + "' in the site graph"};
}

TaskProblem validateJobs(const Task& task, const RobotConfig& config) {
  std::string from = task.start_before;
  for (std::size_t i = 0; i < task.jobs.size(); ++i) {
    const Job& j = task.jobs[i];
    const std::string at = "jobs[" + std::to_string(i) + "]: ";
    for (const std::string* st : {&j.pick_station, &j.place_station}) {
      if (!config.site.find(*st)) return {"jobs", at + "no station '" + *st + "' in the site"};
    }
    if (j.pick_station == j.place_station) {
      return {"jobs", at + "picks and places at the same station"};
    }
    for (const TaskProblem& e :
         {checkRoute(config.site, "jobs", from, j.pick_station),
          checkRoute(config.site, "jobs", j.pick_station, j.place_station)}) {
      if (e) return {e.key, at + e.message};
    }
    from = j.place_station;
  }
  if (!pickTopPose(config)) {
    return {"jobs",
            "the arm cannot put the camera at the site's docking.pick_top_xyz_m looking down"};
  }
  if (!placeTopPose(config)) {
    return {"jobs",
            "the arm cannot reach the place's top location (manipulation place.top_drop_m)"};
  }
  if (!deckPoses(config)) {
    return {"jobs", "the arm cannot reach the deck (manipulation carry.deck_slot_xyz_m)"};
  }
  if (!lookDownPoses(config)) return {"jobs", "the arm cannot look down at the docking mark"};
  return {};
}
}  // namespace

TaskProblem validateTask(const Task& task, const RobotConfig& config) {
  if (!config.arm.hasNamedPose(task.arm_pose)) {
    return {"arm_pose", "no named arm pose '" + task.arm_pose + "'"};
  }
  if (config.site.hasGraph() && !config.site.findNode(task.start_before)) {
    return {"start_before", "the site graph needs the node the robot meets first ('" +
                                task.start_before + "' is none of its nodes)"};
  }
  if (!task.jobs.empty()) return validateJobs(task, config);
  if (!config.site.find(task.goal_station)) {
    std::string names;
    for (const auto& s : config.site.stations) names += (names.empty() ? "" : ", ") + s.name;
    return {"goal_station",
            "no station '" + task.goal_station + "' in the site (stations: " + names + ")"};
  }
  if (const TaskProblem e =
          checkRoute(config.site, "goal_station", task.start_before, task.goal_station)) {
    return e;
  }
  if (task.pick && !task.dock && !task.start_docked) {
    return {"pick", "needs dock: true, or start_docked: true (the base docked at the station)"};
  }
  if (task.pick && !pickTopPose(config)) {
    return {"pick",
            "the arm cannot put the camera at the site's docking.pick_top_xyz_m looking down"};
  }
  if (task.dock && !lookDownPoses(config)) {
    return {"dock", "the arm cannot put the camera " +
                        std::to_string(config.navigation.docking.look_down_height_m) +
                        " m above the docking mark looking down (navigation "
                        "docking.look_down_height_m, site docking.mark_xy_m)"};
  }
  return {};
}

namespace {
/// Looking down with the end-effector's x along x_B (the fingers close along x_B), seeded from
/// the driving pose with the waist turned towards p_B.
std::optional<Eigen::VectorXd> lookingDown(const drivers::ArmModel& arm, const Eigen::Vector3d& p_B,
                                           bool camera) {
  Eigen::Matrix3d R_BE;
  R_BE << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = p_B;
  Eigen::VectorXd seed =
      arm.hasNamedPose("navigate") ? arm.namedPose("navigate") : Eigen::VectorXd::Zero(arm.dof());
  const Eigen::Vector3d p_arm = arm.forward(Eigen::VectorXd::Zero(arm.dof())).translation();
  seed[0] = std::atan2(p_B.y() - p_arm.y(), p_B.x() - p_arm.x());
  // A point near or behind the arm's base (the deck) is reached with the elbow folded back over
  // the shoulder: a second seed so, the waist as for a point ahead.
  Eigen::VectorXd folded = seed;
  if (arm.dof() == 6) {
    folded << std::atan2(p_B.y() - p_arm.y(), std::abs(p_B.x() - p_arm.x())), 0.0, -2.0, 0.0, 1.5,
        0.0;
  }
  if (camera)
    X.linear() = R_BE * arm.X_EC().linear();
  else
    X.linear() = R_BE;
  // Of the solutions from these seeds and their wrists turned (the forearm a quarter or half turn
  // round, the wrist bent either way), the one farthest from every joint limit: the servo's small
  // moves around it must never cross a limit (a joint would go the long way round).
  std::vector<Eigen::VectorXd> seeds = {seed, folded};
  if (arm.dof() == 6) {
    for (const Eigen::VectorXd& base : {seed, folded}) {
      for (const double forearm : {0.0, 0.5 * kPi, -0.5 * kPi, kPi}) {
        for (const double wrist : {1.2, -1.2}) {
          Eigen::VectorXd s = base;
          s[3] = forearm;
          s[4] = wrist;
          seeds.push_back(s);
        }
      }
    }
  }
  std::optional<Eigen::VectorXd> best;
  double best_margin = -1.0;
  for (const Eigen::VectorXd& s : seeds) {
    const auto q = camera ? arm.cameraInverse(X, s) : arm.inverse(X, s);
    if (!q) continue;
    const double margin = std::min((*q - arm.lower()).minCoeff(), (arm.upper() - *q).minCoeff());
    if (margin > best_margin + 1e-9) best = q, best_margin = margin;
  }
  return best;
}
}  // namespace

std::optional<Eigen::VectorXd> pickTopPose(const RobotConfig& config) {
  // Looking down with the end-effector's x along x_B: the fingers then close along the
  // station, as the grasp has them.
  return lookingDown(config.arm, config.site.docking.p_B_pick_top, true);
}

std::optional<Eigen::VectorXd> placeTopPose(const RobotConfig& config) {
  Eigen::Vector3d p = config.site.docking.p_B_pick_top;
  p.z() -= config.place.top_drop_m;
  return lookingDown(config.arm, p, true);
}

std::optional<DeckPoses> deckPoses(const RobotConfig& config) {
  const CarryOptions& c = config.carry;
  // The tool point G is grasp_depth_m below the held workpiece's top.
  const double g_above_bottom = c.workpiece_height_m - config.pick.grasp_depth_m;
  const Eigen::Isometry3d X_EG = config.gripper.X_EG;
  const auto flangeFor = [&](const Eigen::Vector3d& p_BG) -> Eigen::Vector3d {
    // E such that G is at p_BG with z_G down: E = G * X_EG^-1 (z_E down as well).
    Eigen::Isometry3d X_BG = Eigen::Isometry3d::Identity();
    X_BG.translation() = p_BG;
    X_BG.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
    return (X_BG * X_EG.inverse()).translation();
  };
  const Eigen::Vector3d p_drop =
      c.p_B_deck_slot + Eigen::Vector3d(0, 0, c.drop_clearance_m + g_above_bottom);
  const auto q_drop = lookingDown(config.arm, flangeFor(p_drop), false);
  const auto q_above =
      lookingDown(config.arm, flangeFor(p_drop + Eigen::Vector3d(0, 0, c.approach_m)), false);
  const Eigen::Vector3d p_look =
      c.p_B_deck_slot + Eigen::Vector3d(0, 0, c.workpiece_height_m + c.deck_look_height_m);
  const auto q_look = lookingDown(config.arm, p_look, true);
  if (!q_drop || !q_above || !q_look) return std::nullopt;
  return DeckPoses{*q_above, *q_drop, *q_look};
}

std::optional<LookDownPoses> lookDownPoses(const RobotConfig& config) {
  const drivers::ArmModel& arm = config.arm;
  const Eigen::Vector2d& p = config.site.docking.p_BD;
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
  X_BC.translation() = Eigen::Vector3d(p.x(), p.y(), config.navigation.docking.look_down_height_m);
  // Optical axis down, image x along x_B (so image y along -y_B).
  X_BC.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  // Seeded from the driving pose with the first joint turned towards the mark.
  Eigen::VectorXd seed =
      arm.hasNamedPose("navigate") ? arm.namedPose("navigate") : Eigen::VectorXd::Zero(arm.dof());
  const Eigen::Vector3d p_arm = arm.forward(Eigen::VectorXd::Zero(arm.dof())).translation();
  seed[0] = std::atan2(p.y() - p_arm.y(), p.x() - p_arm.x());
  const auto q = arm.cameraInverse(X_BC, seed);
  if (!q) return std::nullopt;
  // Half a turn about the optical axis (for this arm's mount: the last joint).
  Eigen::Isometry3d X_BC_reversed = X_BC;
  X_BC_reversed.linear() = X_BC.linear() * Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitZ());
  Eigen::VectorXd seed_reversed = *q;
  const int last = arm.dof() - 1;
  seed_reversed[last] += (*q)[last] + kPi <= arm.upper()[last] ? kPi : -kPi;
  const auto q_reversed = arm.cameraInverse(X_BC_reversed, seed_reversed);
  if (!q_reversed) return std::nullopt;
  LookDownPoses out;
  out.q = *q;
  out.q_reversed = *q_reversed;
  out.X_BC = arm.cameraPose(*q);
  return out;
}

}  // namespace mmh::mission
