// `mmh serve` on a real broker: a mosquitto started on a free localhost port, two robots (each
// `mmh serve` with its own simulator), and this test as the scripted fleet manager over Paho.
// Transport orders end to end on the ring world (robot 1: A -> C, C -> B, B -> C), 50 malformed
// messages rejected one by one, the broker killed and restarted mid-order, the clean exit
// (OFFLINE) and the broken link (the last will).
#include <arpa/inet.h>
#include <dds/dds.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <mqtt/async_client.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <thread>
#include <tuple>

#include "../ros2/dds_test_util.hpp"
#include "ros2_msgs.h"
#include "vda_messages.hpp"

namespace mmh::fleet {
namespace {

namespace fs = std::filesystem;
using mmh::test::ddsOnLoopback;
using mmh::test::Process;
using test::N;
using test::order;

int freePort() {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  getsockname(s, reinterpret_cast<sockaddr*>(&a), &n);
  close(s);
  return ntohs(a.sin_port);
}

class Broker {
 public:
  explicit Broker(const fs::path& dir) : dir_(dir), port_(freePort()) { start(); }
  void start() {
    const fs::path conf = dir_ / "mosquitto.conf";
    std::ofstream(conf) << "listener " << port_
                        << " 127.0.0.1\nallow_anonymous true\npersistence false\n";
    proc_ = std::make_unique<Process>(std::vector<std::string>{MMH_MOSQUITTO, "-c", conf.string()},
                                      (dir_ / "mosquitto.log").string());
    ASSERT_GT(proc_->pid, 0) << "cannot start " << MMH_MOSQUITTO;
  }
  void kill() { proc_.reset(); }
  std::string uri() const { return "tcp://127.0.0.1:" + std::to_string(port_); }

 private:
  fs::path dir_;
  int port_;
  std::unique_ptr<Process> proc_;
};

/// The scripted fleet manager: every message of every robot, kept in arrival order.
class FleetManager {
 public:
  explicit FleetManager(const std::string& uri)
      : client_(uri, "fleet-manager-" + std::to_string(getpid())) {
    client_.set_message_callback([this](mqtt::const_message_ptr m) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (m->to_string().empty()) return;
      messages_.push_back({m->get_topic(), Json::parse(m->to_string(), nullptr, false)});
    });
    client_.set_connected_handler(
        [this](const std::string&) { client_.subscribe("uagv/v2/mmh/#", 1); });
    mqtt::connect_options o;
    o.set_clean_session(true);
    o.set_automatic_reconnect(1, 2);
    for (int i = 0; i < 100; ++i) {
      try {
        client_.connect(o)->wait();
        break;
      } catch (const mqtt::exception&) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    }
  }
  ~FleetManager() {
    try {
      client_.disconnect()->wait_for(std::chrono::seconds(2));
    } catch (const mqtt::exception&) {
    }
  }
  void send(const std::string& serial, const std::string& topic, const std::string& payload) {
    for (int i = 0; i < 100; ++i) {  // the broker may be restarting
      try {
        client_.publish("uagv/v2/mmh/" + serial + "/" + topic, payload, 1, false)->wait();
        return;
      } catch (const mqtt::exception&) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    }
    ADD_FAILURE() << "cannot publish to " << serial << "/" << topic;
  }
  /// Waits (up to timeout_s of wall time: a hang, not a speed figure) for a message of `serial`
  /// on `topic` after the index `from` for which `pred` holds; returns its index.
  std::optional<std::size_t> waitFor(const std::string& serial, const std::string& topic,
                                     const std::function<bool(const Json&)>& pred,
                                     std::size_t from = 0, double timeout_s = 300.0) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    const std::string t = "uagv/v2/mmh/" + serial + "/" + topic;
    while (std::chrono::steady_clock::now() < end) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        for (std::size_t i = from; i < messages_.size(); ++i) {
          if (messages_[i].first == t && pred(messages_[i].second)) return i;
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return std::nullopt;
  }
  Json message(std::size_t i) {
    std::lock_guard<std::mutex> lock(mutex_);
    return messages_.at(i).second;
  }
  std::size_t count() {
    std::lock_guard<std::mutex> lock(mutex_);
    return messages_.size();
  }

 private:
  mqtt::async_client client_;
  std::mutex mutex_;
  std::vector<std::pair<std::string, Json>> messages_;
};

std::string actionStatus(const Json& state, const std::string& id) {
  for (const Json& a : state["actionStates"]) {
    if (a["actionId"] == id) return a["actionStatus"];
  }
  return "";
}

Process serve(const std::string& uri, const std::string& serial, const fs::path& dir,
              std::vector<std::string> more = {}) {
  std::vector<std::string> argv = {MMH_BINARY,      "serve",
                                   "--broker",      uri,
                                   "--sim",         MMH_CONFIG_DIR "/scenarios/serve_ring.yaml",
                                   "--serial",      serial,
                                   "--out",         (dir / serial).string(),
                                   "--state-every", "1",
                                   "--quiet"};
  argv.insert(argv.end(), more.begin(), more.end());
  return Process(argv, (dir / (serial + ".log")).string());
}

/// A plain Cyclone DDS reader of robot 2's rt/odom (ROS 2's nav_msgs/Odometry on the wire).
struct OdomReader {
  dds_entity_t participant, topic, reader;
  explicit OdomReader(int domain) {
    participant = dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr);
    topic = dds_create_topic(participant, &nav_msgs_msg_dds__Odometry__desc, "rt/odom", nullptr,
                             nullptr);
    dds_qos_t* qos = dds_create_qos();
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 10);
    reader = dds_create_reader(participant, topic, qos, nullptr);
    dds_delete_qos(qos);
  }
  ~OdomReader() { dds_delete(participant); }
  /// The samples received since the last call, and the last one's frames and x.
  int take(std::string* frame, std::string* child, double* x) {
    int got = 0;
    for (;;) {
      void* samples[1] = {nullptr};
      dds_sample_info_t info[1];
      const int n = dds_take(reader, samples, info, 1, 1);
      if (n <= 0) return got;
      if (info[0].valid_data) {
        const auto* m = static_cast<const nav_msgs_msg_dds__Odometry_*>(samples[0]);
        *frame = m->header.frame_id;
        *child = m->child_frame_id;
        *x = m->pose.pose.position.x;
        ++got;
      }
      dds_return_loan(reader, samples, n);
    }
  }
};

const auto isConnection = [](const char* state) {
  return [state](const Json& m) { return m.value("connectionState", "") == state; };
};

/// 50 malformed messages of the kinds a fleet manager gets wrong, each answered by one error.
std::vector<std::pair<std::string, std::string>> malformed() {
  std::vector<std::pair<std::string, std::string>> out;
  for (int i = 0; i < 10; ++i)
    out.push_back({"order", "{\"headerId\": " + std::to_string(i)});  // not JSON
  for (int i = 0; i < 10; ++i) {
    Json o = order("bad-schema", 0, {{"station_a"}, {"station_b"}}, 0, "robot-1");
    o["headerId"] = 100 + i;
    if (i % 2)
      o.erase("orderUpdateId");
    else
      o["nodes"][0]["released"] = "yes";
    out.push_back({"order", o.dump()});
  }
  for (int i = 0; i < 10; ++i) {
    out.push_back({"order", order("bad-node-" + std::to_string(i), 0,
                                  {{"station_a"}, {"station_q"}}, 0, "robot-1")
                                .dump()});
  }
  for (int i = 0; i < 10; ++i) {  // the marks run A -> B, not A -> C
    out.push_back({"order", order("bad-edge-" + std::to_string(i), 0,
                                  {{"station_a"}, {"station_c"}}, 0, "robot-1")
                                .dump()});
  }
  for (int i = 0; i < 5; ++i) {
    out.push_back(
        {"order",
         order("not-mine-" + std::to_string(i), 0, {{"station_a"}}, 0, "someone-else").dump()});
  }
  for (int i = 0; i < 5; ++i) {
    Json a = test::instantAction(200 + i, "stateRequest", "s", Json::array(), "robot-1");
    a["actions"][0].erase("blockingType");
    out.push_back({"instantActions", a.dump()});
  }
  return out;
}

TEST(MmhServe, TwoRobotsTakeTransportOrdersOverMqttThroughMalformedMessagesAndABrokerRestart) {
  const fs::path dir = fs::temp_directory_path() / ("mmh_serve_test_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  Broker broker(dir);
  FleetManager fm(broker.uri());
  const int domain = ddsOnLoopback();
  OdomReader odom(domain);
  Process r1 = serve(broker.uri(), "robot-1", dir);
  // Robot 2 also speaks ROS 2 over DDS (mmh serve --dds).
  Process r2 =
      serve(broker.uri(), "robot-2", dir, {"--dds", "--dds-domain", std::to_string(domain)});
  for (const char* serial : {"robot-1", "robot-2"}) {
    ASSERT_TRUE(fm.waitFor(serial, "connection", isConnection("ONLINE"))) << serial;
    ASSERT_TRUE(fm.waitFor(serial, "factsheet", [](const Json& m) {
      return m["typeSpecification"]["agvKinematic"] == "DIFF";
    }));
  }
  // Robot 1: 50 malformed messages, each rejected with its error; the next good order is taken.
  const std::size_t before = fm.count();
  for (const auto& [topic, payload] : malformed()) fm.send("robot-1", topic, payload);
  const auto rejected = fm.waitFor(
      "robot-1", "state", [](const Json& s) { return s["errors"].size() == 50; }, before);
  ASSERT_TRUE(rejected) << "the robot did not report 50 errors";
  std::map<std::string, int> types;
  const Json rejecting = fm.message(*rejected);
  for (const Json& e : rejecting["errors"]) ++types[e["errorType"].get<std::string>()];
  EXPECT_EQ(types["validationError"], 30);  // not JSON, off the schema, not addressed to it
  EXPECT_EQ(types["orderError"], 10);       // an unknown node
  EXPECT_EQ(types["noRouteError"], 10);     // an edge the marks do not run
  // Both robots: A -> pick, over B, C -> drop (robot 2's order names the node positions).
  Json o1 = order(
      "transfer-1", 0,
      {{"station_a", true, {{"pick", "p1"}}}, {"station_b"}, {"station_c", true, {{"drop", "d1"}}}},
      0, "robot-1");
  Json o2 = order(
      "transfer-2", 0,
      {{"station_a", true, {{"pick", "p2"}}}, {"station_b"}, {"station_c", true, {{"drop", "d2"}}}},
      0, "robot-2");
  o2["nodes"][1]["nodePosition"] = {{"x", 6.8}, {"y", 4.0}, {"mapId", "ring"}};
  fm.send("robot-1", "order", o1.dump());
  fm.send("robot-2", "order", o2.dump());
  const auto taken = fm.waitFor(
      "robot-1", "state",
      [](const Json& s) { return s["orderId"] == "transfer-1" && s["errors"].empty(); }, *rejected);
  ASSERT_TRUE(taken) << "the good order after the malformed ones was not taken";
  // Mid-order (robot 1 past B, its workpiece on the deck): the broker dies and comes back.
  ASSERT_TRUE(fm.waitFor(
      "robot-1", "state", [](const Json& s) { return s["lastNodeId"] == "station_b"; }, *taken));
  const std::size_t at_kill = fm.count();
  broker.kill();
  std::this_thread::sleep_for(std::chrono::seconds(2));
  broker.start();
  for (const char* serial : {"robot-1", "robot-2"}) {
    EXPECT_TRUE(fm.waitFor(serial, "connection", isConnection("ONLINE"), at_kill))
        << serial << " did not reconnect";
    EXPECT_TRUE(fm.waitFor(
        serial, "state", [](const Json&) { return true; }, at_kill))
        << serial;
  }
  // Both orders end: every node reached, every action finished.
  for (const auto& robot :
       {std::pair<std::string, std::string>{"robot-1", "1"}, {"robot-2", "2"}}) {
    const std::string drop = "d" + robot.second;  // (a lambda may not capture a binding in C++17)
    const auto done = fm.waitFor(robot.first, "state", [&](const Json& s) {
      return s["lastNodeId"] == "station_c" && actionStatus(s, drop) == "FINISHED";
    });
    ASSERT_TRUE(done) << robot.first << " did not finish its order";
  }
  // Robot 2's odometry came over DDS as ROS 2's nav_msgs/Odometry, odom -> base_link, driven.
  std::string frame, child;
  double x = 0.0;
  EXPECT_GT(odom.take(&frame, &child, &x), 0) << "no rt/odom sample from robot 2";
  EXPECT_EQ(frame, "odom");
  EXPECT_EQ(child, "base_link");
  EXPECT_GT(x, 1.0);  // it drove on from its start
  // Robot 1 goes on: the workpiece from C's fixture round the ring past A to B's, and back to C.
  const auto finished = [&](const std::string& serial, const std::string& drop,
                            const std::string& at) {
    return fm.waitFor(serial, "state", [&](const Json& st) {
      return st["lastNodeId"] == at && actionStatus(st, drop) == "FINISHED" &&
             st["nodeStates"].empty();
    });
  };
  fm.send("robot-1", "order",
          order("transfer-3", 0,
                {{"station_c", true, {{"pick", "p3"}}},
                 {"station_a"},
                 {"station_b", true, {{"drop", "d3"}}}},
                0, "robot-1")
              .dump());
  ASSERT_TRUE(finished("robot-1", "d3", "station_b"));
  fm.send("robot-1", "order",
          order("transfer-4", 0,
                {{"station_b", true, {{"pick", "p4"}}}, {"station_c", true, {{"drop", "d4"}}}}, 0,
                "robot-1")
              .dump());
  ASSERT_TRUE(finished("robot-1", "d4", "station_c"));
  // Ground truth (the simulator's, in each robot's order report): on the fixture, no collision.
  std::vector<double> rss_mb;
  for (const auto& [serial, id, fixture] :
       {std::tuple<std::string, std::string, std::string>{"robot-2", "transfer-2", "fixture_c"},
        {"robot-1", "transfer-1", "fixture_c"},
        {"robot-1", "transfer-3", "fixture_b"},
        {"robot-1", "transfer-4", "fixture_c"}}) {
    const fs::path report = dir / serial / "orders" / (id + ".json");
    for (int i = 0; i < 100 && !fs::exists(report); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::ifstream in(report);
    ASSERT_TRUE(in) << report;
    const Json r = Json::parse(in);
    EXPECT_EQ(r["outcome"], "finished") << id;
    EXPECT_EQ(r["truth"]["collisions"], 0) << id;
    ASSERT_EQ(r["truth"]["releases"].size(), 2u) << id;  // onto the deck, onto the fixture
    EXPECT_EQ(r["truth"]["releases"][1]["support"], fixture) << id;
    // The soak of the same orders on the same world: 0.37 mm / 0.20 deg at most (README).
    EXPECT_LT(r["truth"]["releases"][1]["position_error_m"].get<double>(), 0.00075) << id;
    EXPECT_LT(std::abs(r["truth"]["releases"][1]["yaw_error_deg"].get<double>()), 0.4) << id;
    if (serial == "robot-1") rss_mb.push_back(r["rss_mb"].get<double>());
  }
  // Its memory stays bounded from order to order: the first orders of each kind warm its caches
  // (the first fixture pick and the place at B), then an order adds less than 5 MB
  // (scripts/soak.sh, README "Joining a fleet": 173 MB after the 9th order, 170 after the 5th).
  ASSERT_EQ(rss_mb.size(), 3u);
  EXPECT_LT(rss_mb[2] - rss_mb[1], 10.0)
      << "RSS after the orders: " << rss_mb[0] << ", " << rss_mb[1] << ", " << rss_mb[2] << " MB";
  // A clean exit says OFFLINE; a robot that dies leaves its last will.
  const std::size_t at_exit = fm.count();
  EXPECT_EQ(r1.stop(SIGTERM), 0);
  EXPECT_TRUE(fm.waitFor("robot-1", "connection", isConnection("OFFLINE"), at_exit, 30.0));
  r2.stop(SIGKILL);
  EXPECT_TRUE(fm.waitFor("robot-2", "connection", isConnection("CONNECTIONBROKEN"), at_exit, 60.0));
  fs::remove_all(dir);
}

TEST(MmhServe, OnAHardwareFileTheRobotTakesAnOrderThroughItsDdsDrivers) {
  const fs::path dir = fs::temp_directory_path() / ("mmh_serve_hw_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  Broker broker(dir);
  FleetManager fm(broker.uri());
  const int domain = ddsOnLoopback();
  // The robot: the simulator as a ROS 2 robot on DDS (its drivers' topics), lock-step; it writes
  // the hardware file of a robot process on it (every station's taught views).
  Process world({MMH_BINARY, "sim-robot", MMH_CONFIG_DIR "/scenarios/serve_ring.yaml", "--out",
                 (dir / "world").string(), "--domain", std::to_string(domain), "--lockstep",
                 "--every-station", "--timeout", "120", "--quiet"},
                (dir / "world.log").string());
  const fs::path hardware = dir / "world" / "hardware.yaml";
  for (int i = 0; i < 1200 && !fs::exists(dir / "world" / "task.yaml"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_TRUE(fs::exists(hardware));
  // mmh serve on that hardware file: no simulator in its process, the robot's drivers on DDS.
  Process agv(
      {MMH_BINARY, "serve", "--broker", broker.uri(), "--hardware", hardware.string(), "--serial",
       "robot-hw", "--out", (dir / "robot-hw").string(), "--state-every", "1", "--quiet"},
      (dir / "robot-hw.log").string());
  ASSERT_TRUE(fm.waitFor("robot-hw", "connection", isConnection("ONLINE")));
  fm.send("robot-hw", "order",
          order("hw-1", 0,
                {{"station_a", true, {{"pick", "p1"}}},
                 {"station_b"},
                 {"station_c", true, {{"drop", "d1"}}}},
                0, "robot-hw")
              .dump());
  ASSERT_TRUE(fm.waitFor("robot-hw", "state", [](const Json& st) {
    return st["lastNodeId"] == "station_c" && actionStatus(st, "d1") == "FINISHED";
  })) << "the order over the DDS drivers did not finish";
  const fs::path report = dir / "robot-hw" / "orders" / "hw-1.json";
  for (int i = 0; i < 100 && !fs::exists(report); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::ifstream in(report);
  ASSERT_TRUE(in) << report;
  const Json r = Json::parse(in);
  EXPECT_EQ(r["outcome"], "finished");
  EXPECT_FALSE(r.contains("truth"));  // a robot on its drivers has no ground truth
  EXPECT_EQ(agv.stop(SIGTERM), 0);    // the clean exit tells the simulator it is done
  EXPECT_EQ(world.wait(), 0);
  // The world's truth: no collision, onto the deck and then onto C's fixture, within the serve
  // test's place bound (2x the soak's 0.37 mm / 0.20 deg).
  std::ifstream tin(dir / "world" / "truth.json");
  ASSERT_TRUE(tin);
  const Json t = Json::parse(tin);
  EXPECT_EQ(t["collisions"], 0);
  ASSERT_EQ(t["releases"].size(), 2u);
  EXPECT_EQ(t["releases"][1]["support"], "fixture_c");
  EXPECT_LT(t["releases"][1]["position_error_m"].get<double>(), 0.00075);
  EXPECT_LT(std::abs(t["releases"][1]["yaw_error_deg"].get<double>()), 0.4);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mmh::fleet
