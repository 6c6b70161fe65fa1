#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "mmh/fleet/messages.hpp"
#include "mmh/fleet/order_book.hpp"
#include "mmh/mission/executor.hpp"
#include "mmh/mission/robot_loop.hpp"

namespace mmh::fleet {

/// What the AGV drives: the robot's configuration and drivers, the clock its cycles are paced
/// on, and what its commissioning taught (handed to every new loop).
struct AgvRobot {
  const mission::RobotConfig* config = nullptr;
  drivers::Camera* camera = nullptr;
  drivers::MobileBase* base = nullptr;
  drivers::Manipulator* arm = nullptr;
  drivers::Gripper* gripper = nullptr;
  mission::Clock* clock = nullptr;
  /// Gives a new loop its taught views and the docking's taught offset.
  std::function<void(mission::RobotLoop&)> commission;
  std::string arm_pose = "navigate";
};

struct AgvIdentity {
  std::string manufacturer = "mmh";
  std::string serial = "mmh-0001";
};

/// A message to publish on the robot's topic (uagv/v2/MANUFACTURER/SERIAL/TOPIC).
using Publish =
    std::function<void(const std::string& topic, const Json& msg, int qos, bool retained)>;

/// The robot as a VDA 5050 v2.0 AGV: orders and instant actions in (checked against the schemas
/// and the site graph; a bad one is answered with an error and changes nothing), the robot loop
/// run on the order's released base, and state (on every change, and at least every
/// state_every_s), visualization (~10 Hz) and factsheet out. Single-threaded: the caller feeds
/// messages and calls step() from one thread.
class Agv {
 public:
  Agv(AgvRobot robot, OrderBook book, AgvIdentity id, MessageValidator validator, Publish publish);

  /// A message from the fleet manager: `topic` "order" or "instantActions".
  void receive(const std::string& topic, const std::string& payload);
  /// One period of work: a cycle of the loop while an order runs, then the clock's period
  /// waited out. Idle or paused the robot stands (nothing is stepped). Publishes what is due
  /// (wall clock `now_s`: state heartbeat, visualization). Returns whether the robot worked.
  bool step(double now_s);

  void publishState();
  void publishFactsheet();
  Json connection(const std::string& state) const;  ///< ONLINE / OFFLINE / CONNECTIONBROKEN
  Json state() const;
  Json visualization() const;
  Json factsheet() const;
  /// Every message is checked against its schema before it goes out (a bug, if one fails).
  const MessageValidator& validator() const { return validator_; }

  const OrderBook& book() const { return book_; }
  const mission::RobotLoop* loop() const { return loop_.get(); }
  bool paused() const { return paused_; }
  /// The base's command of the last cycle (m/s, rad/s); zero while idle, paused or stopped.
  double commandedSpeed() const { return v_mps_; }
  double commandedTurnRate() const { return omega_radps_; }
  /// Each order's end (finished, failed or cancelled): its report, and the loops it ran.
  std::function<void(Json* report)> on_order_end;
  double state_every_s = 30.0;
  double visualization_every_s = 0.1;

 private:
  Json header(const std::string& topic) const;
  void reject(const std::vector<VdaError>& errors);
  void onOrder(const Json& msg);
  void onInstantAction(const Json& action);
  /// Starts a loop on `steps` (or appends them to the running one).
  void run(std::vector<OrderStep> steps, bool append);
  /// What the loop did since the last cycle: nodes reached, actions begun and ended.
  void track();
  void stopOrder(const std::string& cause);
  void finishCancel();
  void endOrder(const std::string& outcome);
  /// What a state reports that changes it: the book's revision, driving, paused, errors.
  using ChangeKey = std::tuple<uint64_t, bool, bool, std::size_t>;
  ChangeKey changeKey() const;

  AgvRobot robot_;
  OrderBook book_;
  AgvIdentity id_;
  MessageValidator validator_;
  Publish publish_;
  std::unique_ptr<mission::RobotLoop> loop_;
  std::vector<OrderStep> tags_;  ///< what each step of the loop's plan does of the order
  std::size_t tracked_ = 0;      ///< steps whose end has been taken into the book
  std::size_t entered_ = 0;      ///< steps whose start has been taken into the book
  std::vector<VdaError> errors_;
  bool paused_ = false;
  std::optional<std::string> cancel_pending_;  ///< a cancelOrder waits for the running action
  std::optional<Pose2> X_MO_;  ///< from initPosition: the odometry frame on the site's map
  mutable std::vector<uint32_t> header_ids_ = std::vector<uint32_t>(8, 0);
  double last_state_s_ = -1e9, last_vis_s_ = -1e9;
  ChangeKey last_key_{};
  bool state_dirty_ = true;
  double odometer_m_ = 0.0, distance_since_node_m_ = 0.0, robot_time_s_ = 0.0;
  std::optional<Pose2> last_X_OB_;
  double v_mps_ = 0.0, omega_radps_ = 0.0;
  bool order_was_active_ = false;
  Json report_;
};

}  // namespace mmh::fleet
