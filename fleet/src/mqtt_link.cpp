#include "mmh/fleet/mqtt_link.hpp"

#include <mqtt/async_client.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

namespace mmh::fleet {

namespace {
constexpr int kMaxBuffered = 1000;
constexpr int kKeepAliveS = 5;  ///< the broker declares the link broken after 1.5 of these
}  // namespace

struct MqttLink::Impl {
  std::string prefix;
  mqtt::async_client client;
  mqtt::connect_options options;
  std::mutex mutex;
  std::vector<std::pair<std::string, std::string>> inbox;
  std::function<void()> on_connected;
  std::atomic<int> connections{0};

  Impl(const std::string& uri, std::string p, const std::string& id)
      : prefix(std::move(p)),
        client(uri, id, mqtt::create_options(MQTTVERSION_3_1_1, kMaxBuffered)) {}
};

MqttLink::MqttLink(const std::string& broker_uri, const std::string& prefix,
                   const std::string& client_id, const std::string& will_payload)
    : impl_(std::make_unique<Impl>(broker_uri, prefix, client_id)) {
  Impl& m = *impl_;
  m.options.set_clean_session(true);
  m.options.set_keep_alive_interval(kKeepAliveS);
  m.options.set_connect_timeout(2);
  m.options.set_automatic_reconnect(1, 4);
  m.options.set_will(mqtt::will_options(prefix + "/connection", will_payload, 1, true));
  m.client.set_message_callback([this](mqtt::const_message_ptr msg) {
    std::string topic = msg->get_topic();
    if (topic.rfind(impl_->prefix + "/", 0) == 0) topic = topic.substr(impl_->prefix.size() + 1);
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->inbox.emplace_back(topic, msg->to_string());
  });
  m.client.set_connected_handler([this](const std::string&) {
    // Subscriptions do not outlive a clean session: made again on every connection.
    impl_->client.subscribe(impl_->prefix + "/order", 1);
    impl_->client.subscribe(impl_->prefix + "/instantActions", 1);
    ++impl_->connections;
    if (impl_->on_connected) impl_->on_connected();
  });
}

MqttLink::~MqttLink() {
  try {
    if (impl_->client.is_connected()) impl_->client.disconnect()->wait_for(std::chrono::seconds(2));
  } catch (const std::exception&) {
    // Going away: nothing left to tell the broker.
  }
}

bool MqttLink::connect(double timeout_s, std::function<void()> on_connected) {
  impl_->on_connected = std::move(on_connected);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    try {
      impl_->client.connect(impl_->options)->wait();
      return true;
    } catch (const mqtt::exception&) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  }
  return false;
}

bool MqttLink::publish(const std::string& topic, const std::string& payload, int qos,
                       bool retained) {
  try {
    impl_->client.publish(impl_->prefix + "/" + topic, payload.data(), payload.size(), qos,
                          retained);
    return true;
  } catch (const mqtt::exception&) {
    return false;  // not connected and the buffer full (or never connected)
  }
}

std::vector<std::pair<std::string, std::string>> MqttLink::poll() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  std::vector<std::pair<std::string, std::string>> out;
  out.swap(impl_->inbox);
  return out;
}

bool MqttLink::connected() const { return impl_->client.is_connected(); }

int MqttLink::reconnections() const { return std::max(0, impl_->connections.load() - 1); }

void MqttLink::disconnect() {
  try {
    impl_->client.disconnect()->wait_for(std::chrono::seconds(2));
  } catch (const mqtt::exception&) {
    // Already gone.
  }
}

}  // namespace mmh::fleet
