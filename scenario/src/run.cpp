#include "mmh/scenario/run.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "mmh/mission/dock_teaching.hpp"
#include "mmh/mission/executor.hpp"
#include "mmh/scenario/sim_clock.hpp"

namespace mmh::sim {

namespace {

constexpr int kClearanceEvery = 5;  ///< FCL distance every N-th cycle
constexpr double kSettleS = 0.5;    ///< after the loop ends, let the base come to rest

void collectMemory(const mission::RobotLoop& loop, const Pose2& X_WO, RunResult* r) {
  r->marks_seen = static_cast<int>(loop.tracker().rays().size() + loop.approach().rings().size());
  for (const auto& ray : loop.tracker().rays()) r->strips_W.push_back(X_WO.apply(ray.p_OK));
  for (const auto& ring : loop.approach().rings()) {
    r->rings.push_back({X_WO.apply(ring.p_OK), ring.outer_radius_m, ring.station});
  }
  r->mode_switches = loop.modeSwitches();
}

void collectDock(const Scenario& sc, const mission::RobotLoop& loop, const Pose2& X_WB,
                 DockResult* d) {
  const navigation::DockingController* c = loop.docking();
  if ((!sc.task.dock && sc.task.jobs.empty()) || !c) return;  // a job's: the last leg's dock
  d->attempted = true;
  // Docked: the controller finished there (the pick may have run on from it).
  d->success = c->stage() == navigation::DockStage::kDocked;
  d->retries = c->retries();
  d->failure = c->failure();
  d->events = c->events();
  if (c->dockPoseB()) {
    d->measured = true;
    d->measured_X_BD = *c->dockPoseB();
  }
  d->tilt_shift_B_m = c->tiltShift();
  d->twist_deg = rad2deg(c->twist());
  d->look_down_image = loop.lastDockFrame();
  d->mark = loop.lastDockMark();
  if (const Solid* st = sc.world.findStation(sc.task.goal_station); st && st->has_dock) {
    const Pose2 X_DB = st->X_WB_dock.inverse() * X_WB;
    d->longitudinal_error_m = X_DB.x;
    d->lateral_error_m = X_DB.y;
    d->yaw_error_deg = rad2deg(wrapAngle(X_DB.yaw));
  }
}

void collectGrasp(const Scenario& sc, const mission::RobotLoop& loop, const Simulator& sim,
                  GraspResult* g) {
  if (!sc.task.pick && sc.task.jobs.empty()) return;
  g->camera_check_px = loop.pickLog().camera_check_px;
  g->failure = loop.pickLog().failure;
  if (!loop.servo()) return;
  g->attempted = true;
  g->method = manipulation::toString(sc.robot.servo.method);
  const manipulation::VisualServo& vs = *loop.servo();
  g->iterations = vs.iterations();
  g->approach_iterations = vs.iterationsIn(manipulation::Behaviour::kApproach);
  g->surround_iterations = vs.iterationsIn(manipulation::Behaviour::kSurround);
  const mission::PickLog& log = loop.pickLog();
  g->converged = log.converged;
  g->failure = log.failure;
  g->steps = log.steps;
  g->views = log.views;
  g->catch_view = log.catch_view;
  // A job's pick is the first close (the deck's pick-up closes again later).
  const Simulator::GraspTruth t = sc.task.jobs.empty() || sim.graspHistory().empty()
                                      ? sim.graspTruth()
                                      : sim.graspHistory().front();
  g->p_error_m = t.p_error_m;
  g->position_error_m = t.p_error_m.norm();
  g->tilt_error_deg = rad2deg(t.tilt_error_rad);
  g->yaw_error_deg = rad2deg(t.yaw_error_rad);
  g->angle_error_deg = std::hypot(g->tilt_error_deg, g->yaw_error_deg);
  g->lifted_m = t.lifted_m;
  if (sc.task.jobs.empty()) {
    g->success = loop.mode() == mission::Mode::kGrasped && t.holding &&
                 t.lifted_m > 0.5 * sc.robot.pick.lift_m;
  } else {
    // Held at the close, and the pick step (to the deck) done.
    g->success = t.holding && (loop.stepIndex() > 2 || loop.mode() == mission::Mode::kCompleted);
  }
}

void collectPlace(const Scenario& sc, const mission::RobotLoop& loop, const Simulator& sim,
                  PlaceResult* p) {
  if (sc.task.jobs.empty()) return;
  const std::string& station = sc.task.jobs.back().place_station;
  p->station = station;
  p->failure = loop.placeLog().failure;
  p->camera_check_px = loop.placeLog().camera_check_px;
  p->looks = static_cast<int>(loop.placeLog().steps.size());
  p->views = loop.placeLog().views;
  p->attempted =
      loop.step().kind == mission::StepKind::kPlace || loop.mode() == mission::Mode::kCompleted;
  for (const Simulator::Release& r : sim.releases()) p->rested_on.push_back(r.support);
  const PlaceFixture* f = sim.world().findFixture(station);
  if (sim.releases().empty() || !f) return;
  const Simulator::Release& r = sim.releases().back();
  p->support = r.support;
  p->drop_m = r.drop_m;
  const Eigen::Isometry3d X_err = f->X_WPlace().inverse() * r.X_WP;
  p->p_error_m = X_err.translation().head<2>();
  p->position_error_m = p->p_error_m.norm();
  p->yaw_error_deg =
      rad2deg(std::remainder(std::atan2(X_err.linear()(1, 0), X_err.linear()(0, 0)), kPi));
  p->success =
      loop.mode() == mission::Mode::kCompleted && r.support == f->name && !sim.graspTruth().holding;
}

/// Each job's place, from the releases in order: the first onto its fixture after the one that
/// ended the job before.
std::vector<JobResult> collectJobs(const Scenario& sc, const Simulator& sim) {
  std::vector<JobResult> jobs;
  std::size_t next = 0;
  for (const mission::Job& j : sc.task.jobs) {
    JobResult r;
    r.pick_station = j.pick_station;
    r.place_station = j.place_station;
    const PlaceFixture* f = sim.world().findFixture(j.place_station);
    for (; f && next < sim.releases().size(); ++next) {
      const Simulator::Release& rel = sim.releases()[next];
      if (rel.support != f->name) continue;
      const Eigen::Isometry3d X_err = f->X_WPlace().inverse() * rel.X_WP;
      r.placed = true;
      r.position_error_m = X_err.translation().head<2>().norm();
      r.yaw_error_deg =
          rad2deg(std::remainder(std::atan2(X_err.linear()(1, 0), X_err.linear()(0, 0)), kPi));
      ++next;
      break;
    }
    jobs.push_back(r);
  }
  return jobs;
}

/// Each navigate step's leg from the samples' step indices: its lateral error in ground truth,
/// and the dock after it (the true pose when the dock step's last cycle ran).
std::vector<LegResult> collectLegs(const Scenario& sc, const RunResult& r) {
  std::vector<LegResult> legs;
  std::string from = "start";
  for (std::size_t k = 0; k < r.plan.size(); ++k) {
    if (r.plan[k].kind != mission::StepKind::kNavigate) continue;
    LegResult leg;
    leg.from = from;
    leg.to = r.plan[k].station;
    from = leg.to;
    double sum2 = 0.0;
    int n = 0;
    const RunSample* dock_end = nullptr;
    for (const RunSample& smp : r.samples) {
      if (smp.step == k) {
        if (n == 0) leg.t_start_s = smp.t_s;
        leg.t_arrived_s = smp.t_s;
        sum2 += smp.d_true_m * smp.d_true_m;
        leg.max_lateral_error_m = std::max(leg.max_lateral_error_m, std::abs(smp.d_true_m));
        ++n;
      } else if (smp.step == k + 1 && k + 1 < r.plan.size() &&
                 r.plan[k + 1].kind == mission::StepKind::kDock) {
        dock_end = &smp;
      }
    }
    if (n == 0) continue;  // never started
    leg.rms_lateral_error_m = std::sqrt(sum2 / n);
    const Solid* st = sc.world.findStation(leg.to);
    const bool dock_done = dock_end && !r.samples.empty() && r.samples.back().step > k + 1;
    if (st && st->has_dock && dock_done) {
      const Pose2 X_DB = st->X_WB_dock.inverse() * dock_end->X_WB_true;
      leg.docked = true;
      leg.dock_longitudinal_error_m = X_DB.x;
      leg.dock_lateral_error_m = X_DB.y;
      leg.dock_yaw_error_deg = rad2deg(X_DB.yaw);
    }
    legs.push_back(leg);
  }
  return legs;
}

int unseenStrips(const World& world, const std::vector<Eigen::Vector2d>& strips_W) {
  constexpr double kMatchM = 0.15;
  int n = 0;
  for (const FloorMark& m : world.marks) {
    if (m.shape != FloorMark::Shape::kStrip || m.docking) continue;
    const Eigen::Vector2d p(m.X_WK.x, m.X_WK.y);
    bool seen = false;
    for (const auto& q : strips_W) seen = seen || (q - p).norm() < kMatchM;
    n += !seen;
  }
  return n;
}

/// The first of the task's tolerances the run missed in ground truth ("" when all held).
std::string outOfTolerance(const Scenario& sc, const RunResult& r) {
  const Tolerances& t = sc.tolerances;
  char b[160];
  const auto over = [&](const char* what, double value, double limit, const char* unit,
                        double scale) {
    if (std::abs(value) <= limit) return false;
    std::snprintf(b, sizeof(b), "%s %.2f %s > %.2f %s", what, scale * std::abs(value), unit,
                  scale * limit, unit);
    return true;
  };
  if (!sc.task.jobs.empty()) {
    if (!r.grasp.success) return "grasp not held in ground truth";
    if (!r.place.success) return "workpiece not at rest on the fixture in ground truth";
    if (over("grasp position", r.grasp.position_error_m, t.grasp_position_m, "mm", 1e3) ||
        over("grasp angle", r.grasp.angle_error_deg, t.grasp_angle_deg, "deg", 1.0) ||
        over("place position", r.place.position_error_m, t.place_position_m, "mm", 1e3) ||
        over("place yaw", r.place.yaw_error_deg, t.place_angle_deg, "deg", 1.0)) {
      return b;
    }
  }
  if (sc.task.pick) {
    if (!r.grasp.success) return "grasp not held in ground truth";
    if (over("grasp position", r.grasp.position_error_m, t.grasp_position_m, "mm", 1e3) ||
        over("grasp angle", r.grasp.angle_error_deg, t.grasp_angle_deg, "deg", 1.0)) {
      return b;
    }
  }
  if ((sc.task.dock || !sc.task.jobs.empty()) && r.dock.success) {
    if (over("dock longitudinal", r.dock.longitudinal_error_m, t.dock_longitudinal_m, "mm", 1e3) ||
        over("dock lateral", r.dock.lateral_error_m, t.dock_lateral_m, "mm", 1e3) ||
        over("dock yaw", r.dock.yaw_error_deg, t.dock_yaw_deg, "deg", 1.0)) {
      return b;
    }
  }
  if (!sc.task.dock && !sc.task.pick && r.outcome == "arrived") {
    if (over("stop", r.scores.stop_error_m, t.stop_m, "mm", 1e3) ||
        over("stop lateral", r.scores.stop_lateral_offset_m, t.stop_m, "mm", 1e3)) {
      return b;
    }
  }
  return "";
}

}  // namespace

namespace {

/// The next frame the simulated camera delivers stamped at or after `not_before_s` (the stamp of
/// an exposure that ends when the teaching's scene is at rest: a camera with latency still holds
/// frames exposed before), grabbing a frame period apart.
void nextFrame(Simulator& sim, double frame_rate_hz, double not_before_s, drivers::Frame& frame) {
  for (int i = 0; i < 30; ++i) {
    if (sim.camera().grab(frame) && frame.stamp_s >= not_before_s) return;
    sim.step(1.0 / frame_rate_hz);
  }
  throw std::runtime_error("teaching: the simulated camera delivered no frame in 30 grabs");
}

/// The world a station is taught in, as the person who teaches it sets it up: no one walking past
/// (the run's people are its faults; one standing at their start before the place fixture hid it
/// from the teaching's view: the fault campaign's transfer_junction seed 28).
World taughtWorld(World w) {
  w.walkers.clear();
  return w;
}

/// What a teaching person sets up: the world as they leave it, the base where it stands, the
/// true tool point's target location, and what the camera looks at there.
struct TeachSetup {
  World world;
  Pose2 X_WB;
  Eigen::Isometry3d X_WG_target = Eigen::Isometry3d::Identity();
  Eigen::VectorXd q_seed;
  perception::HsiBand band;
  std::string band_key = "pick.face_color";  ///< where the band is configured
  std::string what;                          ///< "the workpiece's face", "the place fixture"
  double depth_G_m = 0.0;        ///< the seen face's distance beyond the tool point along its z
  uint64_t salt = 0;             ///< for the person's placing error
  bool dither = true;            ///< looks turned -/+ a roll (pick.dither_roll_deg), or once
  bool occluded_inside = false;  ///< the face seen around something in front of it
};

/// A reference view's intrinsics: the calibrated camera's at the pick's zoom.
manipulation::ServoReference atTopZoom(const mission::RobotConfig& robot) {
  manipulation::ServoReference r;
  const CameraIntrinsics k = robot.camera.atZoom(robot.pick.top_zoom);
  r.fx = k.fx;
  r.fy = k.fy;
  r.cx = k.cx;
  r.cy = k.cy;
  return r;
}

manipulation::ServoReference teachView(const Scenario& sc, const TeachSetup& t,
                                       TeachingTruth* truth) {
  const mission::RobotConfig& robot = sc.robot;
  const Eigen::Isometry3d X_BE =
      t.X_WB.to3d().inverse() * t.X_WG_target * robot.gripper.X_EG.inverse();
  const auto q = robot.arm.inverse(X_BE, t.q_seed);
  if (!q) throw InputError(sc.file + ": teach: the target location is out of the arm's reach");
  SimOptions o = sc.sim;
  o.sensor.frame_drop_rate = 0.0;
  o.sensor.stalls.clear();
  o.camera_knock.reset();  // taught before the knock
  Simulator sim(taughtWorld(t.world), robot.base, robot.arm, robot.camera, o, t.X_WB, *q);
  // The person guides the true fingers onto the target location (the plant's arm and tool point,
  // not the model's); the teaching box records the encoders where the arm was left.
  sim.setGripper(robot.gripper);
  // The person's placing error, in directions drawn from the scenario's seed.
  std::mt19937_64 rng(sc.sim.seed * 0x9E3779B97F4A7C15ULL ^ (0x7465616368ULL + t.salt));
  std::normal_distribution<double> g(0.0, 1.0);
  const auto unit = [&]() {
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = g(rng);  // one draw per statement
    return v.normalized();
  };
  Eigen::Isometry3d placing = Eigen::Isometry3d::Identity();
  placing.translation() = sc.teaching.placing_error_m * unit();
  placing.linear() =
      Eigen::AngleAxisd(deg2rad(sc.teaching.placing_error_deg), unit()).toRotationMatrix();
  if (truth) {
    truth->position_error_m = placing.translation().norm();
    truth->angle_error_deg = sc.teaching.placing_error_deg;
  }
  if (!sim.placeTool(X_BE * robot.gripper.X_EG * placing)) {
    throw InputError(sc.file + ": teach: the target location is out of the true arm's reach");
  }
  const Eigen::VectorXd q_taught = sim.arm().state().q;
  sim.camera().setZoom(robot.pick.top_zoom);
  sim.step(0.2);  // let the auto-exposure settle a little; nothing moves
  const double half_exposure_s = 0.5 * o.sensor.exposure_s;
  double exposed_after_s = sim.time() - half_exposure_s;
  drivers::Frame frame;
  perception::QuadrangleDetector det({t.band, 3, 300, t.occluded_inside});
  manipulation::ServoReference r = atTopZoom(robot);
  // One frame's corners (the face must be wholly in view).
  const auto corners = [&]() {
    nextFrame(sim, robot.camera.frame_rate_hz, exposed_after_s, frame);
    sim.step(1.0 / robot.camera.frame_rate_hz);
    const auto quad = det.detect(frame.bgr);
    if (!quad) {
      char band[160];
      std::snprintf(band, sizeof(band), "hue %.0f-%.0f deg, saturation above %.2f",
                    t.band.hue_min_deg, t.band.hue_max_deg, t.band.sat_min);
      throw InputError(sc.file + ": teach: no quadrangle of " + t.band_key + "'s colour (" + band +
                       ") is seen at the target location: is " + t.what +
                       " of another colour? (its band is " + t.band_key + " in manipulation.yaml)");
    }
    if (quad->touches_border) {
      throw InputError(sc.file + ": teach: " + t.what +
                       " is not wholly in view at the target location");
    }
    manipulation::Corners c;
    for (int n = 0; n < 4; ++n) c[n] = {quad->corners[n].x, quad->corners[n].y};
    return c;
  };
  // The dither, from the face's angle in one unturned frame.
  double roll = 0.0;
  if (t.dither && robot.pick.dither_roll_max_rad > 0.0) {
    roll = manipulation::chooseDitherRoll(mission::servoFeatures(corners())[5],
                                          robot.pick.dither_roll_min_rad,
                                          robot.pick.dither_roll_max_rad);
  }
  r.dither_roll_rad = roll;
  const std::vector<double> rolls =
      roll > 0.0 ? std::vector<double>{-roll, roll} : std::vector<double>{0.0};
  constexpr int kFrames = 10;
  const int per_view = kFrames / static_cast<int>(rolls.size());
  std::optional<manipulation::Corners> first;
  manipulation::Corners sum;
  for (auto& c : sum) c.setZero();
  for (const double rho : rolls) {
    if (rho != 0.0) {
      const auto qr = robot.arm.relativeMove(
          q_taught, manipulation::endEffectorDisplacement(manipulation::rollAboutOpticalAxis(rho),
                                                          robot.arm.X_EC()));
      if (!qr) throw InputError(sc.file + ": teach: the look's turn is out of the arm's reach");
      sim.arm().commandJoints(*qr);
      for (int i = 0; i < 2000 && sim.arm().moving(); ++i) sim.step(0.01);
      sim.step(robot.pick.settle_s);
      exposed_after_s = sim.time() - half_exposure_s;
    }
    // The corners averaged over 10 frames (the teaching box holds still), seen as the servo's
    // looks see the face: with the camera turned -/+ the dither about its nominal optical axis.
    for (int i = 0; i < per_view; ++i) {
      manipulation::Corners c = corners();
      c = manipulation::unrollCorners(c, rho, r);
      if (first)
        c = manipulation::inOrderOf(*first, c);
      else
        first = c;
      for (int n = 0; n < 4; ++n) sum[n] += c[n];
    }
  }
  const int frames = per_view * static_cast<int>(rolls.size());
  for (int n = 0; n < 4; ++n) r.corners_px[n] = sum[n] / frames;
  r.features = mission::servoFeatures(r.corners_px);
  // Nominal depth: the face lies depth_G beyond the tool point along the fingers; the camera
  // sits where the nominal mount puts it.
  const Eigen::Isometry3d X_EC = robot.arm.X_EC();
  const Eigen::Vector3d p_E_face = robot.gripper.X_EG * Eigen::Vector3d(0, 0, t.depth_G_m);
  r.depth_m = (X_EC.inverse() * p_E_face).z();
  return r;
}

/// The tool point offset_m back (up the fingers) from a workpiece's designated grasp.
Eigen::Isometry3d backedOff(const Workpiece& wp, double offset_m) {
  Eigen::Isometry3d back = Eigen::Isometry3d::Identity();
  back.translation() = Eigen::Vector3d(0, 0, -offset_m);
  return wp.X_WGrasp() * back;
}

}  // namespace

manipulation::ServoReference teachReference(const Scenario& sc, TeachingTruth* truth) {
  if (sc.world.workpieces.empty())
    throw InputError(sc.file + ": teach: the world has no workpiece");
  const mission::RobotConfig& robot = sc.robot;
  // The base where it stands when the pick starts: the start (docked) or the designated pose.
  const std::string station =
      sc.task.jobs.empty() ? sc.task.goal_station : sc.task.jobs.front().pick_station;
  TeachSetup t;
  t.world = sc.world;
  t.X_WB = sc.X_WB0;
  if (!sc.task.start_docked) {
    const Solid* st = sc.world.findStation(station);
    if (!st || !st->has_dock) {
      throw InputError(sc.file + ": teach: the goal station has no dock pose to teach from");
    }
    t.X_WB = st->X_WB_dock;
  }
  t.X_WG_target = backedOff(sc.world.workpieces.front(), robot.pick.target_offset_m);
  const auto seed = mission::pickTopPose(robot);
  t.q_seed = seed ? *seed : robot.arm.namedPose("navigate");
  t.band = robot.pick.face_band;
  t.what = "the workpiece's face";
  t.depth_G_m = robot.pick.target_offset_m - robot.pick.grasp_depth_m;
  return teachView(sc, t, truth);
}

namespace {
/// Teaching at a station's fixture: the base at the station's dock pose, the workpiece at its
/// designated rest on the fixture; the salt the fixture's index.
TeachSetup atFixture(const Scenario& sc, const std::string& station) {
  const PlaceFixture* f = sc.world.findFixture(station);
  const Solid* st = sc.world.findStation(station);
  if (!f || !st || !st->has_dock || sc.world.workpieces.empty()) {
    throw InputError(sc.file + ": teach: the station '" + station +
                     "' has no fixture or dock, or the world no workpiece");
  }
  TeachSetup t;
  t.world = sc.world;
  t.X_WB = st->X_WB_dock;
  t.world.workpieces.front().X_WP = f->X_WPlace();
  t.salt = static_cast<uint64_t>(f - sc.world.fixtures.data());
  return t;
}
}  // namespace

manipulation::ServoReference teachFixturePickView(const Scenario& sc, const std::string& station,
                                                  TeachingTruth* truth) {
  const mission::RobotConfig& robot = sc.robot;
  TeachSetup t = atFixture(sc, station);
  t.X_WG_target = backedOff(t.world.workpieces.front(), robot.pick.target_offset_m);
  const auto seed = mission::pickTopPose(robot);
  t.q_seed = seed ? *seed : robot.arm.namedPose("navigate");
  t.band = robot.pick.face_band;
  t.what = "the workpiece's face on the fixture";
  t.depth_G_m = robot.pick.target_offset_m - robot.pick.grasp_depth_m;
  t.salt += 100;
  return teachView(sc, t, truth);
}

manipulation::ServoReference teachDeckView(const Scenario& sc, TeachingTruth* truth) {
  if (sc.world.workpieces.empty())
    throw InputError(sc.file + ": teach: the world has no workpiece");
  const mission::RobotConfig& robot = sc.robot;
  const auto deck = mission::deckPoses(robot);
  if (!deck) throw InputError(sc.file + ": teach: the arm cannot reach the deck");
  // The person lays the workpiece in the deck's slot, level, along x_B; the base stands anywhere.
  TeachSetup t;
  t.world = sc.world;
  t.X_WB = sc.X_WB0;
  Workpiece& wp = t.world.workpieces.front();
  wp.X_WP = t.X_WB.to3d() * makePose(robot.carry.p_B_deck_slot, 0.0, 0.0, 0.0);
  t.X_WG_target = backedOff(wp, robot.pick.target_offset_m);
  t.q_seed = deck->q_look;
  t.band = robot.pick.face_band;
  t.what = "the workpiece's face on the deck";
  t.depth_G_m = robot.pick.target_offset_m - robot.pick.grasp_depth_m;
  t.salt = 1;
  return teachView(sc, t, truth);
}

std::optional<manipulation::ServoReference> teachCheckView(const Scenario& sc) {
  const mission::RobotConfig& robot = sc.robot;
  if (!robot.carry.check_plate) return std::nullopt;
  const auto deck = mission::deckPoses(robot);
  if (!deck) throw InputError(sc.file + ": teach: the arm cannot reach the deck's look");
  SimOptions o = sc.sim;
  o.sensor.frame_drop_rate = 0.0;
  o.sensor.stalls.clear();
  o.camera_knock.reset();
  Simulator sim(taughtWorld(sc.world), robot.base, robot.arm, robot.camera, o, sc.X_WB0,
                deck->q_look);
  sim.camera().setZoom(robot.pick.top_zoom);
  sim.step(0.2);  // the auto-exposure settles a little; nothing moves
  double exposed_after_s = sim.time() - 0.5 * o.sensor.exposure_s;
  perception::QuadrangleDetector det({robot.place.fixture_band, 3, 300, false});
  manipulation::ServoReference r = atTopZoom(robot);
  constexpr int kFrames = 10;
  std::optional<manipulation::Corners> first;
  manipulation::Corners sum;
  for (auto& c : sum) c.setZero();
  drivers::Frame frame;
  for (int i = 0; i < kFrames; ++i) {
    nextFrame(sim, robot.camera.frame_rate_hz, exposed_after_s, frame);
    sim.step(1.0 / robot.camera.frame_rate_hz);
    const auto quad = det.detect(frame.bgr);
    if (!quad || quad->touches_border) {
      throw InputError(sc.file + ": teach: the deck's check plate (carry.check_plate) is not " +
                       (quad ? "wholly " : "") + "in view from the deck's look");
    }
    manipulation::Corners c;
    for (int n = 0; n < 4; ++n) c[n] = {quad->corners[n].x, quad->corners[n].y};
    if (first)
      c = manipulation::inOrderOf(*first, c);
    else
      first = c;
    for (int n = 0; n < 4; ++n) sum[n] += c[n];
  }
  for (int n = 0; n < 4; ++n) r.corners_px[n] = sum[n] / kFrames;
  r.features = mission::servoFeatures(r.corners_px);
  return r;
}

manipulation::ServoReference teachPlaceView(const Scenario& sc, const std::string& station,
                                            TeachingTruth* truth) {
  const mission::RobotConfig& robot = sc.robot;
  const auto top = mission::placeTopPose(robot);
  if (!top) throw InputError(sc.file + ": teach: the arm cannot reach the place's top location");
  // The person holds the workpiece in the fingers at its grasp, target_offset above where it
  // rests in the fixture: the camera sees the fixture's plate around it.
  TeachSetup t = atFixture(sc, station);
  Workpiece& wp = t.world.workpieces.front();
  wp.X_WP.translation().z() += robot.pick.target_offset_m;
  t.X_WG_target = wp.X_WGrasp();
  t.q_seed = *top;
  t.band = robot.place.fixture_band;
  t.band_key = "place.fixture_color";
  t.what = "the place fixture";
  // The plate nearly fills the view around the held workpiece: turned by a dither, its corners
  // would leave it. One unturned look (its sides are long, and cross the pixel grid at the
  // fixture's own angle).
  t.dither = false;
  t.occluded_inside = true;  // as the loop's fixture detector sees it
  t.depth_G_m =
      robot.pick.target_offset_m + robot.carry.workpiece_height_m - robot.pick.grasp_depth_m;
  t.salt += 2;
  return teachView(sc, t, truth);
}

namespace {
/// The station the task docks at first ("" when it never docks).
std::string dockStationOf(const mission::Task& task) {
  if (!task.jobs.empty()) return task.jobs.front().pick_station;
  return task.dock ? task.goal_station : std::string();
}
}  // namespace

DockTeaching teachDockOffset(const Scenario& sc, const std::string& station) {
  const mission::RobotConfig& robot = sc.robot;
  DockTeaching out;
  const Solid* st = sc.world.findStation(station);
  const auto look_down = mission::lookDownPoses(robot);
  if (!st || !st->has_dock || !look_down) {
    out.failure = "the station '" + station + "' has no dock pose, or the arm cannot look down";
    return out;
  }
  // Commissioning stands the base on the station's docking pose, within its placing error (in
  // directions drawn from the seed); the robot takes it to be exactly there.
  std::mt19937_64 rng(sc.sim.seed * 0x9E3779B97F4A7C15ULL ^ 0x646f636bULL);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  const double dir = u(rng), yaw_sign = u(rng) < 0.0 ? -1.0 : 1.0;
  const double e = sc.teaching.dock_placing_error_m;
  out.placing = Pose2{e * std::cos(dir), e * std::sin(dir),
                      yaw_sign * deg2rad(sc.teaching.dock_placing_error_deg)};
  SimOptions o = sc.sim;
  o.sensor.frame_drop_rate = 0.0;
  o.sensor.stalls.clear();
  o.camera_knock.reset();  // taught before the knock
  Simulator sim(taughtWorld(sc.world), robot.base, robot.arm, robot.camera, o,
                st->X_WB_dock * out.placing, look_down->q);
  const double zoom = robot.navigation.docking.look_down_zoom;
  sim.camera().setZoom(zoom);
  std::vector<mission::DockTeachingLook> looks;
  drivers::Frame frame;
  for (const bool reversed : {false, true}) {
    sim.arm().commandJoints(reversed ? look_down->q_reversed : look_down->q);
    for (int i = 0; i < 2000 && sim.arm().moving(); ++i) sim.step(0.01);
    sim.step(robot.navigation.docking.settle_s + 0.3);  // settled, the exposure too
    const double exposed_after_s = sim.time() - 0.5 * o.sensor.exposure_s;
    for (int i = 0; i < robot.navigation.docking.frames; ++i) {
      nextFrame(sim, robot.camera.frame_rate_hz, exposed_after_s, frame);
      looks.push_back({frame.bgr.clone(), sim.arm().state().q, frame.zoom, reversed});
      sim.step(1.0 / robot.camera.frame_rate_hz);
    }
  }
  out.offset_B = mission::teachDockOffset(robot, looks, &out.failure);
  return out;
}

Commissioning commission(const Scenario& sc, bool every_station) {
  Commissioning c;
  if (sc.dock_offset_B) {
    c.dock_offset_B = sc.dock_offset_B;
  } else if (const std::string at = dockStationOf(sc.task); !at.empty()) {
    const DockTeaching taught = teachDockOffset(sc, at);
    c.dock_offset_B = taught.offset_B;
    c.dock_teaching_failure = taught.failure;
  }
  if (!sc.task.jobs.empty() || sc.task.pick)
    c.check_view = sc.check_view ? sc.check_view : teachCheckView(sc);
  if (sc.task.jobs.empty()) {
    if (!sc.task.pick) return c;
    if (sc.reference) {
      c.pick_views[""] = *sc.reference;
    } else {
      c.pick_views[""] = teachReference(sc, &c.pick_teaching);
      c.pick_taught_in_run = true;
    }
    return c;
  }
  // A job: the pick's view at the first pick station, the deck's, each place station's (each
  // station taught once, as a robot's commissioning does), unless the task's taught_views give
  // them from files.
  const std::string& first = sc.task.jobs.front().pick_station;
  if (const auto it = sc.pick_views.find(first); it != sc.pick_views.end()) {
    c.pick_views[first] = it->second;
  } else {
    c.pick_views[first] = teachReference(sc, &c.pick_teaching);
    c.pick_taught_in_run = true;
  }
  c.deck_view = sc.deck_view ? *sc.deck_view : teachDeckView(sc);
  // A later job picks where the one before placed: from that station's fixture. A robot that
  // serves a fleet may be sent to pick from, or place on, any station with a fixture.
  std::vector<std::string> fixture_picks, places;
  for (std::size_t i = 1; i < sc.task.jobs.size(); ++i)
    fixture_picks.push_back(sc.task.jobs[i].pick_station);
  for (const mission::Job& j : sc.task.jobs) places.push_back(j.place_station);
  if (every_station) {
    for (const PlaceFixture& f : sc.world.fixtures) {
      if (f.station != first) fixture_picks.push_back(f.station);
      places.push_back(f.station);
    }
  }
  for (const std::string& at : fixture_picks) {
    if (c.pick_views.count(at)) continue;
    const auto it = sc.pick_views.find(at);
    c.pick_views[at] = it != sc.pick_views.end() ? it->second : teachFixturePickView(sc, at);
  }
  for (const std::string& at : places) {
    if (c.place_views.count(at)) continue;
    if (const auto it = sc.place_views.find(at); it != sc.place_views.end()) {
      c.place_views[at] = it->second;
      continue;
    }
    c.place_views[at] = teachPlaceView(sc, at, &c.place_teaching);
  }
  return c;
}

RunResult runScenario(const Scenario& sc, const RunOptions& options) {
  const auto wall0 = std::chrono::steady_clock::now();
  const mission::RobotConfig& robot = sc.robot;
  RunResult res;
  Simulator sim(sc.world, robot.base, robot.arm, robot.camera, sc.sim, sc.X_WB0,
                robot.arm.namedPose(sc.start_arm_pose));
  mission::RobotLoop loop(robot, sc.task, sim.camera(), sim.base(), sim.arm());
  sim.setGripper(robot.gripper);
  res.plan = loop.plan();
  const Commissioning taught = options.commissioning ? *options.commissioning : commission(sc);
  taught.apply(loop);
  if (!sc.task.jobs.empty() || sc.task.pick) loop.setGripper(&sim.gripper());
  if (sc.dock_offset_B || !dockStationOf(sc.task).empty()) {
    res.dock.taught_offset_B_m = taught.dock_offset_B;
    res.dock.teaching_failure = taught.dock_teaching_failure;
  }
  if (taught.pick_taught_in_run) {
    res.grasp.teaching_position_error_m = taught.pick_teaching.position_error_m;
    res.grasp.teaching_angle_error_deg = taught.pick_teaching.angle_error_deg;
    res.grasp.taught_in_run = options.commissioning == nullptr;
    res.grasp.taught_once = options.commissioning != nullptr;
  }
  res.place.teaching_position_error_m = taught.place_teaching.position_error_m;
  res.place.teaching_angle_error_deg = taught.place_teaching.angle_error_deg;
  Observer observer(sc.world, sc.task.goal_station, {sc.X_WB0.x, sc.X_WB0.y}, robot.base,
                    robot.navigation.approach.stop_distance_m);
  observer.recordClearance(sim.clearance());
  // The robot's executor on the simulator's clock: each cycle's period is physics.
  SimulatorClock clock(sim);
  int cycles = 0;
  const mission::Outcome outcome = mission::execute(
      loop, clock, 1.0 / robot.camera.frame_rate_hz, sc.max_time_s,
      [&](const mission::CycleReport& report) {
        // The clearance of the pose the last period ended in (every few cycles: FCL distances).
        if (cycles > 0 && cycles % kClearanceEvery == 0) observer.recordClearance(sim.clearance());
        RunSample s;
        s.cycle = report;
        ++cycles;
        if (s.cycle.frame_ok && options.frame_every > 0 && options.on_frame &&
            loop.framesGrabbed() % options.frame_every == 0) {
          options.on_frame(loop.framesGrabbed(), loop.lastFrame().bgr);
        }
        s.t_s = sim.time();
        s.X_WB_true = sim.X_WB();
        s.X_WB_est = sim.X_WO() * s.cycle.X_OB;
        s.d_true_m = observer.record(s.X_WB_true);
        s.step = loop.stepIndex();
        res.samples.push_back(s);
        res.frames = loop.framesGrabbed();
        if (options.on_cycle) options.on_cycle(s, res);
        if (options.on_loop)
          options.on_loop(loop, report, sim.base().odometry(), sim.arm().state());
        if (options.map_every > 0 && options.on_map && cycles % options.map_every == 0) {
          options.on_map(cycles, loop);
        }
      });
  sim.base().command(0.0, 0.0);
  sim.step(kSettleS);
  observer.recordClearance(sim.clearance());
  res.outcome = mission::toString(outcome);
  res.collisions = sim.collisionCount();
  res.collided_with = sim.collidedWith();
  res.contacts = sim.contacts();
  res.walked_into = sim.walkedIntoCount();
  res.walked_into_moving = sim.walkedIntoMovingCount();
  res.faults = sc.faults_injected;
  res.back_ups = loop.backUps();
  for (const mission::ModeSwitch& m : loop.modeSwitches()) {
    res.protective_stops += m.to == mission::Mode::kProtectiveStop;
  }
  if (res.collisions > 0) res.outcome = "collision";
  const std::string wanted = mission::toString(mission::wantedOutcome(sc.task));
  res.robot_success = outcome == mission::wantedOutcome(sc.task);
  res.sim_time_s = sim.time();
  res.final_pose = sim.X_WB();
  res.frames = loop.framesGrabbed();
  res.frames_failed = loop.framesFailed();
  res.scores = observer.finish(res.final_pose);
  collectMemory(loop, sim.X_WO(), &res);
  res.strips_unseen = unseenStrips(sc.world, res.strips_W);
  res.X_WO = sim.X_WO();
  const mapping::CellCounts cells = mapping::countCells(loop.map().slice());
  res.map_occupied_cells = cells.occupied;
  res.map_free_cells = cells.free;
  res.detours = loop.detours();
  res.branches = loop.branchesTaken();
  collectDock(sc, loop, res.final_pose, &res.dock);
  collectGrasp(sc, loop, sim, &res.grasp);
  collectPlace(sc, loop, sim, &res.place);
  res.jobs = collectJobs(sc, sim);
  res.legs = collectLegs(sc, res);
  res.out_of_tolerance = outOfTolerance(sc, res);
  res.success = res.outcome == wanted && res.out_of_tolerance.empty();
  if (options.on_finish) options.on_finish(loop);
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace mmh::sim
