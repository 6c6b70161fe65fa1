#include "serve.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <optional>
#include <thread>

#include "mmh/common/error.hpp"
#include "mmh/common/geometry.hpp"
#include "mmh/common/io.hpp"
#include "mmh/fleet/agv.hpp"
#include "mmh/fleet/mqtt_link.hpp"
#include "mmh/ros2/publisher.hpp"
#include "mmh/scenario/campaign.hpp"
#include "mmh/scenario/run.hpp"
#include "mmh/scenario/scenario.hpp"
#include "mmh/scenario/sim_clock.hpp"
#include "mmh/sim/simulator.hpp"
#include "report.hpp"
#include "robot_link.hpp"
#include "version.hpp"

namespace mmh::app {

namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }

/// This process's resident memory (VmRSS), MB; 0 where /proc does not say.
double rssMb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return 0.0;
}

double wallNow_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

/// The ground truth of an order's run: collisions, where each workpiece let go came to rest
/// against the fixture it rests on, and the base's true pose.
fleet::Json releaseTruth(const sim::Simulator& sim, std::size_t releases_before,
                         int collisions_before) {
  fleet::Json t;
  t["collisions"] = sim.collisionCount() - collisions_before;
  t["releases"] = fleet::Json::array();
  for (std::size_t i = releases_before; i < sim.releases().size(); ++i) {
    const sim::Simulator::Release& r = sim.releases()[i];
    fleet::Json j = {{"support", r.support}, {"t_s", r.t_s}, {"drop_m", r.drop_m}};
    for (const sim::PlaceFixture& f : sim.world().fixtures) {
      if (f.name != r.support) continue;
      const Eigen::Isometry3d X_err = f.X_WPlace().inverse() * r.X_WP;
      j["station"] = f.station;
      j["position_error_m"] = X_err.translation().head<2>().norm();
      j["yaw_error_deg"] =
          rad2deg(std::remainder(std::atan2(X_err.linear()(1, 0), X_err.linear()(0, 0)), kPi));
    }
    t["releases"].push_back(j);
  }
  const Pose2 X = sim.X_WB();
  t["X_WB"] = {X.x, X.y, rad2deg(X.yaw)};
  t["holding"] = sim.graspTruth().holding;
  return t;
}

int serveCommand(const ServeArgs& a, const std::string& config_dir) {
  if (a.sim.empty() == a.hardware.empty()) {
    throw InputError(
        "serve: give one of --sim SCENARIO (the simulated robot) and --hardware FILE (a robot's "
        "drivers)");
  }
  // The robot: the simulator's (a scenario), or a real one's drivers (a hardware file).
  std::optional<sim::Scenario> sc;
  std::optional<HardwareFile> hw;
  if (!a.sim.empty()) {
    sc = sim::loadScenario(a.sim);
    if (a.seed >= 0) sc->sim.seed = static_cast<uint64_t>(a.seed);
    if (a.varied) sc = sim::varied(*sc, sc->sim.seed);
    if (!a.site.empty()) sc->robot.site = navigation::loadSiteFile(a.site);
  } else {
    hw = loadHardwareFile(a.hardware, config_dir);
    if (!a.site.empty()) hw->robot.site = navigation::loadSiteFile(a.site);
  }
  const mission::RobotConfig& robot = sc ? sc->robot : hw->robot;
  const std::string& start_before = sc ? sc->task.start_before : hw->start_before;
  if (!robot.site.hasGraph()) {
    throw InputError((sc ? sc->file : a.hardware) +
                     ": site: mmh serve needs a site graph (edges): orders name its nodes");
  }
  const fleet::MessageValidator validator(a.schemas.empty() ? config_dir + "/vda5050" : a.schemas);
  const std::string prefix = "uagv/v2/" + a.manufacturer + "/" + a.serial;
  // The broker first: a wrong address is said at once, before the commissioning's seconds. The
  // last will is the connection message of headerId 0 (the robot's own count starts after it).
  const fleet::Json will = {{"headerId", 0},
                            {"timestamp", fleet::isoTimestamp()},
                            {"version", fleet::kVdaVersion},
                            {"manufacturer", a.manufacturer},
                            {"serialNumber", a.serial},
                            {"connectionState", "CONNECTIONBROKEN"}};
  auto link = std::make_unique<fleet::MqttLink>(
      a.broker, prefix, "mmh-" + a.manufacturer + "-" + a.serial, will.dump());
  std::atomic<int> connected_events{0};
  if (!link->connect(a.connect_timeout_s, [&] { ++connected_events; })) {
    throw InputError("--broker " + a.broker + ": no MQTT broker answers there (tried for " +
                     std::to_string(static_cast<int>(a.connect_timeout_s)) + " s)");
  }
  ensureDir(a.out + "/orders");
  fleet::AgvRobot r;
  r.config = &robot;
  std::optional<sim::Commissioning> taught;
  std::unique_ptr<sim::Simulator> world;
  std::unique_ptr<sim::SimulatorClock> sim_clock;
  std::unique_ptr<ros2::DdsRobot> dds_robot;
  if (sc) {
    if (!a.quiet)
      std::fprintf(stderr, "mmh serve: commissioning %s (taught views, dock offset)\n",
                   sc->name.c_str());
    taught = sim::commission(*sc, true);
    world =
        std::make_unique<sim::Simulator>(sc->world, robot.base, robot.arm, robot.camera, sc->sim,
                                         sc->X_WB0, robot.arm.namedPose(sc->start_arm_pose));
    world->setGripper(robot.gripper);
    sim_clock = std::make_unique<sim::SimulatorClock>(*world, a.realtime);
    r.camera = &world->camera();
    r.base = &world->base();
    r.arm = &world->arm();
    r.gripper = &world->gripper();
    r.clock = sim_clock.get();
    r.arm_pose = sc->task.arm_pose;
    r.commission = [&](mission::RobotLoop& loop) { taught->apply(loop); };
  } else {
    dds_robot = std::make_unique<ros2::DdsRobot>(hw->drivers, robot.camera, robot.arm);
    if (!dds_robot->connect()) {
      throw InputError(a.hardware + ": drivers: no robot answers on DDS domain " +
                       std::to_string(hw->drivers.domain_id) + " within " +
                       std::to_string(hw->drivers.timeout_s) + " s");
    }
    r.camera = &dds_robot->camera();
    r.base = &dds_robot->base();
    r.arm = &dds_robot->arm();
    r.gripper = &dds_robot->gripper();
    r.clock = &dds_robot->clock();
    r.arm_pose = hw->arm_pose;
    r.commission = [&](mission::RobotLoop& loop) { hw->apply(loop); };
  }
  int bad_outgoing = 0;
  auto publish = [&](const std::string& topic, const fleet::Json& msg, int qos, bool retained) {
    if (const std::string why = validator.check(topic, msg); !why.empty()) {
      ++bad_outgoing;
      std::fprintf(stderr, "mmh serve: internal error: an outgoing %s fails its schema: %s\n",
                   topic.c_str(), why.c_str());
    }
    if (link) link->publish(topic, msg.dump(), qos, retained);
  };
  fleet::Agv agv(r, fleet::OrderBook(robot.site, start_before), {a.manufacturer, a.serial},
                 validator, publish);
  agv.state_every_s = a.state_every_s;
  (void)agv.connection("CONNECTIONBROKEN");  // headerId 0: the last will's
  int orders_ended = 0;
  std::size_t releases_before = 0;
  int collisions_before = 0;
  double wall_order0 = wallNow_s();
  fleet::Json summary = {{"mmh", {{"version", version()}, {"commit", commit()}}},
                         {sc ? "scenario" : "hardware", sc ? sc->file : a.hardware},
                         {"manufacturer", a.manufacturer},
                         {"serialNumber", a.serial},
                         {"orders", fleet::Json::array()}};
  std::vector<double> rss_mb;
  std::string memory_csv = "order,orderId,outcome,robot_time_s,wall_time_s,rss_mb\n";
  agv.on_order_end = [&](fleet::Json* report) {
    if (world) (*report)["truth"] = releaseTruth(*world, releases_before, collisions_before);
    rss_mb.push_back(rssMb());
    (*report)["rss_mb"] = rss_mb.back();
    (*report)["wall_time_s"] = wallNow_s() - wall_order0;
    if (world) {
      releases_before = world->releases().size();
      collisions_before = world->collisionCount();
    }
    std::string name = (*report)["orderId"].get<std::string>();
    for (char& ch : name) {
      if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '-' && ch != '_') ch = '_';
    }
    writeFileAtomic(a.out + "/orders/" + name + ".json", report->dump(2) + "\n");
    summary["orders"].push_back({{"orderId", (*report)["orderId"]},
                                 {"outcome", (*report)["outcome"]},
                                 {"file", "orders/" + name + ".json"}});
    writeFileAtomic(a.out + "/serve.json", summary.dump(2) + "\n");
    char row[256];
    std::snprintf(row, sizeof row, "%zu,%s,%s,%.2f,%.2f,%.1f\n", rss_mb.size(), name.c_str(),
                  (*report)["outcome"].get<std::string>().c_str(),
                  (*report)["robot_time_end_s"].get<double>(),
                  (*report)["wall_time_s"].get<double>(), rss_mb.back());
    memory_csv += row;
    writeFileAtomic(a.out + "/memory.csv", memory_csv);
    writeImageAtomic(a.out + "/memory.png", memoryPlot(rss_mb));
    ++orders_ended;
    if (!a.quiet) {
      std::fprintf(stderr, "mmh serve: order %s %s (robot time %.1f s)\n", name.c_str(),
                   (*report)["outcome"].get<std::string>().c_str(),
                   (*report)["robot_time_end_s"].get<double>() -
                       (*report)["robot_time_start_s"].get<double>());
    }
  };
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  if (!a.quiet) {
    std::fprintf(stderr, "mmh serve: %s on %s, site map '%s', first node '%s'\n", prefix.c_str(),
                 a.broker.c_str(), robot.site.map_id.c_str(), start_before.c_str());
  }
  std::optional<ros2::Ros2Publisher> dds;
  if (a.dds) dds.emplace(a.dds_domain);
  int seen_connections = 0;
  bool was_active = false;
  while (!g_stop && (a.max_orders <= 0 || orders_ended < a.max_orders)) {
    if (const int c = connected_events.load(); c != seen_connections) {
      // (Re)connected: say so, and what the robot is and does.
      seen_connections = c;
      publish("connection", agv.connection("ONLINE"), 1, true);
      agv.publishFactsheet();
      agv.publishState();
    }
    for (const auto& [topic, payload] : link->poll()) agv.receive(topic, payload);
    if (!was_active && agv.book().active()) wall_order0 = wallNow_s();
    was_active = agv.book().active();
    const bool worked = agv.step(wallNow_s());
    if (worked && dds) {
      ros2::RobotSnapshot snap;
      const drivers::Odometry odom = r.base->odometry();
      snap.stamp_s = odom.stamp_s;
      snap.X_OB = odom.X_OB;
      snap.v_mps = odom.v_mps;
      snap.omega_radps = odom.omega_radps;
      snap.cmd_v_mps = agv.commandedSpeed();
      snap.cmd_omega_radps = agv.commandedTurnRate();
      snap.joint_names = ros2::urdfJointNames();
      snap.q = r.arm->state().q;
      snap.X_BC = robot.arm.cameraPose(snap.q);
      dds->publish(snap);
    }
    if (!worked) {
      if (sim_clock) sim_clock->resync();
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  publish("connection", agv.connection("OFFLINE"), 1, true);
  link->disconnect();
  if (dds_robot) dds_robot->finish();
  writeFileAtomic(a.out + "/serve.json", summary.dump(2) + "\n");
  if (!a.quiet) std::fprintf(stderr, "mmh serve: offline after %d orders\n", orders_ended);
  return bad_outgoing > 0 ? 3 : 0;
}

}  // namespace mmh::app
