#pragma once

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace mmh::fleet {

/// The robot's link to an MQTT broker (Eclipse Paho C++): its topics under
/// `prefix` (uagv/v2/MANUFACTURER/SERIAL), the last will on `prefix/connection` (retained,
/// QoS 1), automatic reconnection, and the fleet manager's messages queued for the robot's
/// thread. Messages published while the broker is away are buffered (up to 1000) and sent on
/// reconnection.
class MqttLink {
 public:
  /// `will_payload`: the connection message the broker publishes if the link breaks.
  MqttLink(const std::string& broker_uri, const std::string& prefix, const std::string& client_id,
           const std::string& will_payload);
  ~MqttLink();
  MqttLink(const MqttLink&) = delete;
  MqttLink& operator=(const MqttLink&) = delete;

  /// Connects (retrying until timeout_s); false when the broker cannot be reached. After each
  /// (re)connection the link subscribes to order and instantActions and calls on_connected
  /// (from the client's thread: it may only publish).
  bool connect(double timeout_s, std::function<void()> on_connected);
  /// QoS 0 or 1; a publish that cannot be sent or buffered is dropped (false).
  bool publish(const std::string& topic, const std::string& payload, int qos, bool retained);
  /// The messages received since the last call: (topic below the prefix, payload).
  std::vector<std::pair<std::string, std::string>> poll();
  bool connected() const;
  /// Reconnections after the first connection.
  int reconnections() const;
  /// A clean disconnect (the will is not sent).
  void disconnect();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mmh::fleet
