#include "robot_link.hpp"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <thread>

#include "mmh/common/error.hpp"
#include "mmh/common/geometry.hpp"
#include "mmh/common/io.hpp"
#include "mmh/mission/executor.hpp"
#include "mmh/mission/plan.hpp"
#include "mmh/mission/task_file.hpp"
#include "mmh/ros2/dds_robot.hpp"
#include "mmh/ros2/publisher.hpp"
#include "mmh/ros2/robot_server.hpp"
#include "mmh/scenario/campaign.hpp"
#include "mmh/scenario/run.hpp"
#include "mmh/scenario/scenario.hpp"
#include "mmh/sim/simulator.hpp"
#include "ros2_glue.hpp"
#include "serve.hpp"

namespace mmh::app {

namespace {

using Json = nlohmann::json;

std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }

constexpr int kExitOk = 0;
constexpr int kExitMissionFailed = 1;
constexpr double kSettleS = 0.5;  ///< after the robot is done, the base comes to rest

/// The commissioning's taught views as the files `mmh teach` writes (in dir), and the YAML
/// lines that name them (`  pick:` ... at the given indent), the stations limited to `used`
/// when given.
std::string writeViews(const sim::Commissioning& c, const std::string& dir,
                       const std::string& indent,
                       const std::function<bool(const std::string&, const std::string&)>& used) {
  const auto file = [&](const std::string& name, const manipulation::ServoReference& r) {
    writeFileAtomic(dir + "/" + name, mission::referenceYaml(r));
    return name;
  };
  std::string y;
  for (const auto& [kind, views] : {std::pair{"pick", &c.pick_views}, {"place", &c.place_views}}) {
    std::string lines;
    for (const auto& [station, r] : *views) {
      if (station.empty() || !used(kind, station)) continue;
      lines += indent + "  " + station + ": " +
               file(std::string(kind) + "_" + station + ".yaml", r) + "\n";
    }
    if (!lines.empty()) y += indent + kind + ":\n" + lines;
  }
  if (c.deck_view) y += indent + "deck: " + file("deck.yaml", *c.deck_view) + "\n";
  if (c.check_view) y += indent + "check: " + file("check.yaml", *c.check_view) + "\n";
  if (c.dock_offset_B) {
    writeFileAtomic(dir + "/dock_offset.yaml", mission::dockOffsetYaml(*c.dock_offset_B));
    y += indent + "dock: dock_offset.yaml\n";
  }
  return y;
}

/// The scenario's task for the robot's process, naming the taught views it needs.
std::string writeTaskFile(const sim::Scenario& sc, const sim::Commissioning& c,
                          const std::string& dir) {
  const mission::Task& t = sc.task;
  std::string y =
      "# Written by mmh sim-robot: the scenario's task, with the views its commissioning taught.\n"
      "task:\n";
  y += "  max_time_s: " + std::to_string(sc.max_time_s) + "\n";
  y += "  arm_pose: " + t.arm_pose + "\n";
  if (!t.start_before.empty()) y += "  start_before: " + t.start_before + "\n";
  if (t.jobs.empty()) {
    y += "  goal_station: " + t.goal_station + "\n";
    y += std::string("  dock: ") + (t.dock ? "true" : "false") + "\n";
    y += std::string("  pick: ") + (t.pick ? "true" : "false") + "\n";
    y += std::string("  start_docked: ") + (t.start_docked ? "true" : "false") + "\n";
    if (const auto it = c.pick_views.find(""); it != c.pick_views.end()) {
      writeFileAtomic(dir + "/pick.yaml", mission::referenceYaml(it->second));
      y += "  reference_file: pick.yaml\n";
    }
    if (c.check_view) {
      writeFileAtomic(dir + "/check.yaml", mission::referenceYaml(*c.check_view));
      y += "  check_view_file: check.yaml\n";
    }
    if (c.dock_offset_B) {
      writeFileAtomic(dir + "/dock_offset.yaml", mission::dockOffsetYaml(*c.dock_offset_B));
      y += "  dock_offset_file: dock_offset.yaml\n";
    }
  } else {
    y += "  jobs:\n";
    for (const mission::Job& j : t.jobs) {
      y += "    - {pick: {station: " + j.pick_station + "}, place: {station: " + j.place_station +
           "}}\n";
    }
    y += "  taught_views:\n" +
         writeViews(c, dir, "    ", [&](const std::string& kind, const std::string& station) {
           for (const mission::Job& j : t.jobs) {
             if ((kind == std::string("pick") ? j.pick_station : j.place_station) == station)
               return true;
           }
           return false;
         });
  }
  const std::string path = dir + "/task.yaml";
  writeFileAtomic(path, y);
  return path;
}

/// The hardware file of a robot process on this simulated robot: the scenario's system files,
/// the DDS drivers, every view taught, where the marks lead first.
void writeHardwareFile(const sim::Scenario& sc, const sim::Commissioning& c,
                       const SimRobotArgs& a) {
  namespace fs = std::filesystem;
  const auto abs = [](const std::string& p) { return fs::absolute(p).lexically_normal().string(); };
  const mission::RobotFiles& f = sc.files;
  std::string y = "# Written by mmh sim-robot for " + sc.name +
                  ": a robot process's hardware file on this simulated robot.\n";
  y += "robot_file: " + abs(f.robot) + "\ncamera_file: " + abs(f.camera) +
       "\nperception_file: " + abs(f.perception) + "\nnavigation_file: " + abs(f.navigation) +
       "\nsite_file: " + abs(f.site) + "\nmission_file: " + abs(f.mission) +
       "\nmapping_file: " + abs(f.mapping) + "\nmanipulation_file: " + abs(f.manipulation) + "\n";
  y += "drivers: {kind: ros2_dds, domain_id: " + std::to_string(a.domain) +
       ", lockstep: " + (a.lockstep ? "true" : "false") +
       ", timeout_s: " + std::to_string(a.timeout_s) + "}\n";
  if (!sc.task.start_before.empty()) y += "start_before: " + sc.task.start_before + "\n";
  y += "arm_pose: " + sc.task.arm_pose + "\n";
  const std::string views =
      writeViews(c, a.out, "  ", [](const std::string&, const std::string&) { return true; });
  if (!views.empty()) y += "taught_views:\n" + views;
  writeFileAtomic(a.out + "/hardware.yaml", y);
}

/// The simulator's drivers' readings, on the wire: odometry, joints (with the motors' speed
/// over the last step; a controller not yet settled never reports all zeros), gripper, the
/// frame (unless the camera lost it) and the clock.
void publishState(sim::Simulator& sim, ros2::DdsRobotServer& server, Eigen::VectorXd* q_prev,
                  double dt_s) {
  server.publishOdometry(sim.base().odometry());
  const drivers::JointState js = sim.arm().state();
  Eigen::VectorXd v = Eigen::VectorXd::Zero(js.q.size());
  if (sim.arm().moving()) {
    if (dt_s > 0.0 && q_prev->size() == js.q.size()) v = (js.q - *q_prev) / dt_s;
    if (v.cwiseAbs().maxCoeff() == 0.0) v[0] = 1e-12;
  }
  *q_prev = js.q;
  server.publishJoints(js, v);
  server.publishGripper(sim.gripper().state(), sim.time());
  drivers::Frame f;
  if (sim.camera().grab(f)) server.publishFrame(f, sim.camera().intrinsics());
  server.publishClock(sim.time());
}

void apply(const ros2::DdsRobotServer::Commands& c, sim::Simulator& sim) {
  for (const auto& [v, w] : c.cmd_vel) sim.base().command(v, w);
  for (const Eigen::VectorXd& q : c.joints) {
    if (q.size() == sim.arm().model().dof()) sim.arm().commandJoints(q);
  }
  for (const bool close : c.gripper_close) close ? sim.gripper().close() : sim.gripper().open();
  for (const double z : c.zoom) sim.camera().setZoom(z);
}

Json truthJson(const sim::Scenario& sc, const sim::Simulator& sim, int steps, double wall_s) {
  Json t = releaseTruth(sim, 0, 0);
  t["scenario"] = sc.name;
  t["seed"] = sc.sim.seed;
  t["sim_time_s"] = sim.time();
  t["wall_time_s"] = wall_s;
  t["steps"] = steps;
  t["frames_dropped"] = sim.framesDropped();
  t["collided_with"] = sim.collidedWith();
  t["grasps"] = Json::array();
  for (const sim::Simulator::GraspTruth& g : sim.graspHistory()) {
    t["grasps"].push_back({{"holding", g.holding},
                           {"position_error_m", g.p_error_m.norm()},
                           {"tilt_error_deg", rad2deg(g.tilt_error_rad)},
                           {"yaw_error_deg", rad2deg(g.yaw_error_rad)}});
  }
  return t;
}

std::map<std::string, manipulation::ServoReference> stationViews(const ConfigNode& views,
                                                                 const std::string& kind,
                                                                 const navigation::Site& site) {
  std::map<std::string, manipulation::ServoReference> out;
  if (!views.has(kind)) return out;
  const ConfigNode n = views.child(kind);
  for (const std::string& station : n.keys()) {
    if (!site.find(station)) n.fail(station, "no station '" + station + "' in the site");
    out[station] = mission::loadReference(n.pathOf(station));
  }
  return out;
}

}  // namespace

HardwareFile loadHardwareFile(const std::string& path, const std::string& config_dir) {
  const ConfigNode hw = ConfigNode::loadFile(path);
  mission::RobotFiles files;
  const auto file = [&](const char* key, const char* name) {
    return hw.pathOr(key, config_dir + "/" + name);
  };
  files.robot = file("robot_file", "robot.yaml");
  files.camera = file("camera_file", "camera.yaml");
  files.perception = file("perception_file", "perception.yaml");
  files.navigation = file("navigation_file", "navigation.yaml");
  files.site = file("site_file", "site.yaml");
  files.mission = file("mission_file", "mission.yaml");
  files.mapping = file("mapping_file", "mapping.yaml");
  files.manipulation = file("manipulation_file", "manipulation.yaml");
  HardwareFile h;
  h.drivers = ros2::loadDdsDriverOptions(hw.child("drivers"));
  h.start_before = hw.stringOr("start_before", "");
  h.arm_pose = hw.stringOr("arm_pose", h.arm_pose);
  h.robot = mission::loadRobotConfig(files);
  if (!h.start_before.empty() && !h.robot.site.findNode(h.start_before)) {
    hw.fail("start_before", "no node '" + h.start_before + "' in the site");
  }
  if (!h.robot.arm.hasNamedPose(h.arm_pose)) {
    hw.fail("arm_pose", "the arm has no named pose '" + h.arm_pose + "'");
  }
  if (hw.has("taught_views")) {
    const ConfigNode v = hw.child("taught_views");
    h.pick_views = stationViews(v, "pick", h.robot.site);
    h.place_views = stationViews(v, "place", h.robot.site);
    if (v.has("deck")) h.deck_view = mission::loadReference(v.pathOf("deck"));
    if (v.has("check")) h.check_view = mission::loadReference(v.pathOf("check"));
    if (v.has("dock")) h.dock_offset_B = mission::loadDockOffset(v.pathOf("dock"));
  }
  hw.finish();
  return h;
}

int simRobotCommand(const SimRobotArgs& a) {
  const auto wall0 = std::chrono::steady_clock::now();
  sim::Scenario sc = sim::loadScenario(a.scenario);
  if (a.seed >= 0) sc.sim.seed = static_cast<uint64_t>(a.seed);
  if (a.varied) sc = sim::varied(sc, sc.sim.seed);
  ensureDir(a.out);
  if (!a.quiet) std::fprintf(stderr, "mmh sim-robot: commissioning %s\n", sc.name.c_str());
  const sim::Commissioning taught = sim::commission(sc, a.every_station);
  writeHardwareFile(sc, taught, a);
  const std::string task = writeTaskFile(sc, taught, a.out);
  const mission::RobotConfig& robot = sc.robot;
  sim::Simulator sim(sc.world, robot.base, robot.arm, robot.camera, sc.sim, sc.X_WB0,
                     robot.arm.namedPose(sc.start_arm_pose));
  sim.setGripper(robot.gripper);
  ros2::DdsRobotServer server({a.domain, a.lockstep, ros2::urdfJointNames()});
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  std::printf("mmh sim-robot: %s on DDS domain %d%s; the robot's task: %s\n", sc.name.c_str(),
              a.domain, a.lockstep ? " (lock-step)" : "", task.c_str());
  std::fflush(stdout);
  Eigen::VectorXd q_prev;
  int steps = 0;
  std::string ended = "stopped";
  if (a.lockstep) {
    if (!server.waitForRobot(a.timeout_s)) {
      throw InputError("sim-robot: no robot joined DDS domain " + std::to_string(a.domain) +
                       " within " + std::to_string(a.timeout_s) + " s");
    }
    while (!g_stop) {
      const auto req = server.nextStep(a.timeout_s);
      ros2::DdsRobotServer::Commands cmds;
      if (!req || !server.awaitCommands(*req, &cmds, a.timeout_s)) {
        ended = "the robot stopped stepping";
        break;
      }
      apply(cmds, sim);
      if (req->finished) {
        ended = "finished";
        break;
      }
      const double dt = req->until_s - sim.time();
      if (dt > 1e-7) {
        sim.step(dt);
        ++steps;
      }
      publishState(sim, server, &q_prev, dt);
      server.stepped(sim.time());
    }
  } else {
    const double period = 1.0 / robot.camera.frame_rate_hz;
    const auto start = std::chrono::steady_clock::now();
    const double t0 = sim.time();
    publishState(sim, server, &q_prev, 0.0);
    while (!g_stop && (a.max_time_s <= 0.0 || sim.time() - t0 < a.max_time_s)) {
      apply(server.takeCommands(), sim);
      sim.step(period);
      ++steps;
      publishState(sim, server, &q_prev, period);
      std::this_thread::sleep_until(start + std::chrono::duration<double>(sim.time() - t0));
    }
  }
  sim.base().command(0.0, 0.0);
  sim.step(kSettleS);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  Json truth = truthJson(sc, sim, steps, wall);
  truth["ended"] = ended;
  writeFileAtomic(a.out + "/truth.json", truth.dump(2) + "\n");
  std::printf(
      "mmh sim-robot: %s after %d steps (%.1f s simulated, %.1f s wall); %d collision(s), "
      "%zu release(s); wrote %s/truth.json\n",
      ended.c_str(), steps, sim.time(), wall, sim.collisionCount(), sim.releases().size(),
      a.out.c_str());
  return kExitOk;
}

int driveCommand(const DriveArgs& a, const std::string& config_dir) {
  const HardwareFile hw = loadHardwareFile(a.hardware, config_dir);
  const mission::RobotConfig& robot = hw.robot;
  const ros2::DdsDriverOptions& opt = hw.drivers;
  const mission::TaskFile tf = mission::loadTaskFile(a.task, robot);
  ensureDir(a.out);
  ros2::DdsRobot dds(opt, robot.camera, robot.arm);
  if (!dds.connect()) {
    throw InputError(a.hardware + ": drivers: no robot answers on DDS domain " +
                     std::to_string(opt.domain_id) + " within " + std::to_string(opt.timeout_s) +
                     " s (rt/odom, rt/joint_states" + (opt.lockstep ? ", rt/mmh/sim/stepped" : "") +
                     ")");
  }
  mission::RobotLoop loop(robot, tf.task, dds.camera(), dds.base(), dds.arm());
  hw.apply(loop);  // the hardware file's teaching, then the task's own views over it
  tf.apply(loop);
  if (tf.reference) loop.setTaughtView(mission::RobotLoop::TaughtView::kPick, "", *tf.reference);
  if (!tf.task.jobs.empty() || tf.task.pick) loop.setGripper(&dds.gripper());
  // What the loop adds on ROS 2: its status and map (the robot's drivers publish the rest).
  ros2::PublisherTopics topics;
  topics.robot_state = false;
  topics.camera_hz = 0.0;
  ros2::Ros2Publisher pub(opt.domain_id, topics);
  if (!a.quiet) {
    std::fprintf(stderr, "mmh drive: %s on DDS domain %d%s\n",
                 mission::describe(loop.plan()).c_str(), opt.domain_id,
                 opt.lockstep ? " (lock-step)" : "");
  }
  const auto wall0 = std::chrono::steady_clock::now();
  const double t0 = dds.clock().now_s();
  mission::Outcome outcome = mission::Outcome::kTimeout;
  std::string driver_error;
  try {
    outcome =
        mission::execute(loop, dds.clock(), 1.0 / robot.camera.frame_rate_hz, tf.max_time_s,
                         [&](const mission::CycleReport& c) {
                           publishCycle(pub, loop, c, dds.base().odometry(), dds.arm().state(),
                                        robot.camera.atZoom(loop.lastFrame().zoom), robot.arm);
                         });
  } catch (const std::runtime_error& e) {
    driver_error = e.what();
  }
  dds.base().command(0.0, 0.0);
  dds.finish();
  const mission::Outcome wanted = mission::wantedOutcome(tf.task);
  Json s;
  s["outcome"] = driver_error.empty() ? mission::toString(outcome) : "driver_error";
  s["wanted"] = mission::toString(wanted);
  s["robot_success"] = driver_error.empty() && outcome == wanted;
  if (!driver_error.empty()) s["driver_error"] = driver_error;
  s["plan"] = mission::describe(loop.plan());
  s["robot_time_s"] = dds.clock().now_s() - t0;
  s["wall_time_s"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  s["frames"] = loop.framesGrabbed();
  s["frames_failed"] = loop.framesFailed();
  s["mode_switches"] = Json::array();
  for (const mission::ModeSwitch& m : loop.modeSwitches()) {
    s["mode_switches"].push_back({{"t_s", m.t_s - t0}, {"to", mission::toString(m.to)}});
  }
  writeFileAtomic(a.out + "/summary.json", s.dump(2) + "\n");
  std::printf("mmh drive: %s (wanted %s) after %.1f s of robot time; wrote %s/summary.json\n",
              s["outcome"].get<std::string>().c_str(), mission::toString(wanted),
              s["robot_time_s"].get<double>(), a.out.c_str());
  if (!driver_error.empty()) std::printf("  drivers: %s\n", driver_error.c_str());
  return s["robot_success"].get<bool>() ? kExitOk : kExitMissionFailed;
}

}  // namespace mmh::app
