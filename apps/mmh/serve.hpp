#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>

namespace mmh::sim {
class Simulator;
}

namespace mmh::app {

struct ServeArgs {
  std::string broker = "tcp://127.0.0.1:1883";
  std::string manufacturer = "mmh";
  std::string serial = "mmh-0001";
  std::string sim;       ///< scenario of the simulated robot and its world
  std::string hardware;  ///< a real robot's drivers (not yet)
  std::string site;      ///< the robot's site file, in place of the scenario's
  std::string out = "out/serve";
  std::string schemas;  ///< the VDA 5050 JSON Schemas (default: CONFIG/vda5050)
  long seed = -1;
  bool varied = false;
  bool realtime = false;
  int max_orders = 0;  ///< exit after this many orders ended (0: until SIGINT / SIGTERM)
  double connect_timeout_s = 30.0;
  double state_every_s = 30.0;
  bool quiet = false;
  bool dds = false;    ///< also publish ROS 2 topics over DDS (mmh::ros2)
  int dds_domain = 0;  ///< ROS_DOMAIN_ID
};

/// `mmh serve`: the robot as a VDA 5050 v2.0 AGV on an MQTT broker, its loop running in the
/// built-in simulator (--sim). Returns the exit code; InputError for bad input.
int serveCommand(const ServeArgs& args, const std::string& config_dir);

/// The ground truth since the given counts: collisions, where each workpiece let go came to rest
/// against the fixture it rests on, the base's true pose, whether the fingers hold it.
nlohmann::json releaseTruth(const sim::Simulator& sim, std::size_t releases_before,
                            int collisions_before);

}  // namespace mmh::app
