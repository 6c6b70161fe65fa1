#include "mmh/sim/run.hpp"

#include <chrono>

namespace mmh::sim {

namespace {

constexpr int kClearanceEvery = 5;  ///< FCL distance every N-th cycle
constexpr double kSettleS = 0.5;    ///< after the loop ends, let the base come to rest

const char* outcomeOf(mission::Mode m) {
  switch (m) {
    case mission::Mode::kArrived:
      return "arrived";
    case mission::Mode::kLost:
      return "lost";
    case mission::Mode::kCameraFault:
      return "camera_fault";
    case mission::Mode::kBlocked:
      return "blocked";
    case mission::Mode::kDocked:
      return "docked";
    case mission::Mode::kDockFailed:
      return "dock_failed";
    default:
      return "timeout";
  }
}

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
  if (!sc.task.dock || !c) return;
  d->attempted = true;
  d->success = loop.mode() == mission::Mode::kDocked;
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

}  // namespace

RunResult runScenario(const Scenario& sc, const RunOptions& options) {
  const auto wall0 = std::chrono::steady_clock::now();
  const mission::RobotConfig& robot = sc.robot;
  Simulator sim(sc.world, robot.base, robot.arm, robot.camera, sc.sim, sc.X_WB0,
                robot.arm.namedPose(sc.start_arm_pose));
  mission::RobotLoop loop(robot, sc.task, sim.camera(), sim.base(), sim.arm());
  Observer observer(sc.world, sc.task.goal_station, {sc.X_WB0.x, sc.X_WB0.y}, robot.base,
                    robot.navigation.approach.stop_distance_m);
  RunResult res;
  observer.recordClearance(sim.clearance());
  const double dt = 1.0 / robot.camera.frame_rate_hz;
  int cycles = 0;
  while (sim.time() < sc.max_time_s && !loop.finished()) {
    RunSample s;
    s.cycle = loop.cycle();
    ++cycles;
    if (s.cycle.frame_ok && options.frame_every > 0 && options.on_frame &&
        loop.framesGrabbed() % options.frame_every == 0) {
      options.on_frame(loop.framesGrabbed(), loop.lastFrame().bgr);
    }
    s.t_s = sim.time();
    s.X_WB_true = sim.X_WB();
    s.X_WB_est = sim.X_WO() * s.cycle.X_OB;
    s.d_true_m = observer.record(s.X_WB_true);
    res.samples.push_back(s);
    res.frames = loop.framesGrabbed();
    if (options.on_cycle) options.on_cycle(s, res);
    if (options.map_every > 0 && options.on_map && cycles % options.map_every == 0) {
      options.on_map(cycles, loop);
    }
    if (loop.finished()) break;
    sim.step(dt);
    if (cycles % kClearanceEvery == 0) observer.recordClearance(sim.clearance());
  }
  sim.base().command(0.0, 0.0);
  sim.step(kSettleS);
  observer.recordClearance(sim.clearance());
  res.outcome = outcomeOf(loop.mode());
  res.collisions = sim.collisionCount();
  res.collided_with = sim.collidedWith();
  if (res.collisions > 0) res.outcome = "collision";
  res.success = res.outcome == (sc.task.dock ? "docked" : "arrived");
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
  collectDock(sc, loop, res.final_pose, &res.dock);
  if (options.on_finish) options.on_finish(loop);
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace mmh::sim
