// The AGV on the simulator, in one process (no broker): a fleet manager's orders, updates and
// cancellations carried out on the shipped loop site, graded in the simulator's ground truth.
#include "mmh/fleet/agv.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "mmh/scenario/run.hpp"
#include "mmh/scenario/scenario.hpp"
#include "mmh/scenario/sim_clock.hpp"
#include "mmh/sim/simulator.hpp"
#include "vda_messages.hpp"

namespace mmh::fleet {
namespace {

using test::N;
using test::order;

/// The transfer_loop world with an AGV on it; every message it publishes is kept (and checked
/// against its schema).
class AgvOnLoop : public ::testing::Test {
 protected:
  void SetUp() override {
    sc_ = sim::loadScenario(MMH_CONFIG_DIR "/scenarios/transfer_loop.yaml");
    taught_ = sim::commission(sc_, true);
    const mission::RobotConfig& robot = sc_.robot;
    world_ =
        std::make_unique<sim::Simulator>(sc_.world, robot.base, robot.arm, robot.camera, sc_.sim,
                                         sc_.X_WB0, robot.arm.namedPose(sc_.start_arm_pose));
    world_->setGripper(robot.gripper);
    clock_ = std::make_unique<sim::SimulatorClock>(*world_);
    AgvRobot r;
    r.config = &sc_.robot;
    r.camera = &world_->camera();
    r.base = &world_->base();
    r.arm = &world_->arm();
    r.gripper = &world_->gripper();
    r.clock = clock_.get();
    r.commission = [this](mission::RobotLoop& loop) { taught_.apply(loop); };
    validator_ = std::make_unique<MessageValidator>(MMH_CONFIG_DIR "/vda5050");
    agv_ = std::make_unique<Agv>(
        r, OrderBook(robot.site, sc_.task.start_before), AgvIdentity{"mmh", "mmh-0001"},
        *validator_, [this](const std::string& topic, const Json& msg, int, bool) {
          EXPECT_EQ(validator_->check(topic, msg), "") << topic << ": " << msg.dump();
          if (topic == "state") states_.push_back(msg);
        });
    agv_->on_order_end = [this](Json* report) { reports_.push_back(*report); };
  }

  void send(const Json& order_msg) { agv_->receive("order", order_msg.dump()); }
  void instant(const std::string& type, const std::string& id) {
    agv_->receive("instantActions", test::instantAction(++header_, type, id).dump());
  }
  /// Steps the AGV until `done` or max_s of the robot's time (the wall clock counted by cycles).
  bool runUntil(const std::function<bool()>& done, double max_s) {
    const double t0 = world_->time();
    while (!done()) {
      wall_s_ += 0.05;
      if (!agv_->step(wall_s_) && !done()) return false;  // idle, and never done
      if (world_->time() - t0 > max_s) return false;
    }
    return true;
  }
  std::string actionStatus(const std::string& id) const {
    const Json state = agv_->state();
    for (const Json& a : state["actionStates"]) {
      if (a["actionId"] == id) return a["actionStatus"];
    }
    return "";
  }
  /// Every lastNodeId the published states went through, in order.
  std::vector<std::string> nodesReached() const {
    std::vector<std::string> out;
    for (const Json& s : states_) {
      const std::string n = s["lastNodeId"];
      if (!n.empty() && (out.empty() || out.back() != n)) out.push_back(n);
    }
    return out;
  }
  /// The last release onto the fixture of `station`: its rest against the fixture's pose.
  std::optional<double> placedErrorM(const std::string& station) const {
    const sim::PlaceFixture* f = world_->world().findFixture(station);
    for (auto it = world_->releases().rbegin(); f && it != world_->releases().rend(); ++it) {
      if (it->support != f->name) continue;
      return (f->X_WPlace().inverse() * it->X_WP).translation().head<2>().norm();
    }
    return std::nullopt;
  }

  sim::Scenario sc_;
  sim::Commissioning taught_;
  std::unique_ptr<sim::Simulator> world_;
  std::unique_ptr<sim::SimulatorClock> clock_;
  std::unique_ptr<MessageValidator> validator_;
  std::unique_ptr<Agv> agv_;
  std::vector<Json> states_, reports_;
  double wall_s_ = 0.0;
  int header_ = 0;
};

TEST_F(AgvOnLoop, AnOrderUpdatedMidRouteFetchesFromAAndDropsOnCsFixture) {
  // Base: to A and pick there; horizon B, C (not released yet).
  send(order("o1", 0,
             {{"station_a", true, {{"pick", "p1"}}}, {"station_b", false}, {"station_c", false}}));
  ASSERT_TRUE(runUntil([&] { return actionStatus("p1") == "RUNNING"; }, 120.0));
  // While it picks: released on over B to C, and the drop there.
  send(order("o1", 1,
             {{"station_a", true, {{"pick", "p1"}}},
              {"station_b"},
              {"station_c", true, {{"drop", "d1"}}}}));
  ASSERT_TRUE(runUntil([&] { return !agv_->book().active(); }, 400.0));
  const Json s = agv_->state();
  EXPECT_EQ(s["lastNodeId"], "station_c");
  EXPECT_EQ(s["orderUpdateId"], 1);
  EXPECT_EQ(actionStatus("p1"), "FINISHED");
  EXPECT_EQ(actionStatus("d1"), "FINISHED");
  EXPECT_TRUE(s["nodeStates"].empty());
  EXPECT_TRUE(s["errors"].empty());
  // B was reported passed on the way (its ring behind the robot), before C was reached.
  EXPECT_EQ(nodesReached(), (std::vector<std::string>{"station_a", "station_b", "station_c"}));
  // Ground truth: on C's fixture (the transfer campaigns' place: 1.4 mm max), no collision.
  const auto err = placedErrorM("station_c");
  ASSERT_TRUE(err.has_value());
  EXPECT_LT(*err, 0.003);
  EXPECT_EQ(world_->collisionCount(), 0);
  EXPECT_FALSE(world_->graspTruth().holding);
  ASSERT_EQ(reports_.size(), 1u);
  EXPECT_EQ(reports_[0]["outcome"], "finished");
}

TEST_F(AgvOnLoop, CancelOrderMidRouteStopsTheBaseAndTheNextOrderGoesOnFromThere) {
  send(order("o1", 0,
             {{"station_a", true, {{"pick", "p1"}}},
              {"station_b"},
              {"station_c", true, {{"drop", "d1"}}}}));
  // On the way to A (its stop point is reached after ~8 s).
  ASSERT_TRUE(
      runUntil([&] { return world_->time() > 3.0 && agv_->state()["driving"].get<bool>(); }, 6.0));
  instant("cancelOrder", "c1");
  const Json s = agv_->state();
  EXPECT_EQ(actionStatus("c1"), "FINISHED");
  EXPECT_EQ(actionStatus("p1"), "FAILED");
  EXPECT_EQ(actionStatus("d1"), "FAILED");
  EXPECT_TRUE(s["nodeStates"].empty());
  EXPECT_FALSE(s["driving"].get<bool>());
  EXPECT_FALSE(agv_->book().active());
  // It stands: the true base does not move while nothing is commanded.
  const Pose2 X0 = world_->X_WB();
  world_->step(1.0);
  EXPECT_LT(std::hypot(world_->X_WB().x - X0.x, world_->X_WB().y - X0.y), 1e-3);
  // A second cancel: nothing to cancel.
  instant("cancelOrder", "c2");
  EXPECT_EQ(actionStatus("c2"), "FAILED");
  EXPECT_EQ(agv_->state()["errors"].back()["errorType"], "noOrderToCancel");
  // The next order starts before A, where the robot still stands, and drives there.
  send(order("o2", 0, {{"station_a"}}));
  ASSERT_TRUE(runUntil([&] { return !agv_->book().active(); }, 120.0));
  EXPECT_EQ(agv_->state()["lastNodeId"], "station_a");
  // Stopped before A's ring (at the loop's stop point, short of the ring at x = 2.6 m).
  EXPECT_LT(world_->X_WB().x, 2.6);
  EXPECT_GT(world_->X_WB().x, 1.0);
  EXPECT_EQ(world_->collisionCount(), 0);
  ASSERT_EQ(reports_.size(), 2u);
  EXPECT_EQ(reports_[0]["outcome"], "cancelled");
  EXPECT_EQ(reports_[1]["outcome"], "finished");
}

TEST_F(AgvOnLoop, PausedTheRobotHoldsStillAndGoesOnWhenResumed) {
  send(order("o1", 0, {{"station_a"}}));
  ASSERT_TRUE(runUntil([&] { return world_->time() > 3.0; }, 6.0));
  instant("startPause", "s1");
  EXPECT_TRUE(agv_->state()["paused"].get<bool>());
  const double t = world_->time();
  for (int i = 0; i < 20; ++i) EXPECT_FALSE(agv_->step(wall_s_ += 0.05));
  EXPECT_EQ(world_->time(), t);  // nothing is stepped: the robot stands
  instant("stopPause", "s2");
  ASSERT_TRUE(runUntil([&] { return !agv_->book().active(); }, 120.0));
  EXPECT_EQ(agv_->state()["lastNodeId"], "station_a");
  EXPECT_EQ(actionStatus("s1"), "FINISHED");
  // An order of only the node where the robot stands: nothing to do, ended at once; then an
  // update of that ended order releases the way on to B.
  send(order("o2", 0, {{"station_a"}}));
  ASSERT_EQ(reports_.size(), 2u);
  EXPECT_EQ(reports_[1]["orderId"], "o2");
  EXPECT_EQ(reports_[1]["outcome"], "finished");
  send(order("o2", 1, {{"station_a"}, {"station_b"}}));
  EXPECT_TRUE(agv_->book().active());
  ASSERT_TRUE(runUntil([&] { return !agv_->book().active(); }, 120.0));
  EXPECT_EQ(agv_->state()["lastNodeId"], "station_b");
  ASSERT_EQ(reports_.size(), 3u);
  EXPECT_EQ(reports_[2]["orderId"], "o2");
  EXPECT_EQ(reports_[2]["updates"], Json::array({1}));
  EXPECT_EQ(world_->collisionCount(), 0);
}

}  // namespace
}  // namespace mmh::fleet
