// OrderBook against VDA 5050 v2.0's order rules, worked out by hand on the shipped loop site
// (config/sites/loop.yaml: A -> B -> C -> junction_1 -> straight A / right D -> A).
#include "mmh/fleet/order_book.hpp"

#include <gtest/gtest.h>

#include "mmh/mission/robot_config.hpp"
#include "vda_messages.hpp"

namespace mmh::fleet {
namespace {

using mission::StepKind;
using test::N;
using test::order;

navigation::Site loopSite() { return navigation::loadSiteFile(MMH_CONFIG_DIR "/sites/loop.yaml"); }

std::string kinds(const std::vector<OrderStep>& steps) {
  std::string s;
  for (const OrderStep& st : steps) {
    s += (s.empty() ? "" : " ") + std::string(mission::toString(st.step.kind)) + ":" +
         st.step.station;
  }
  return s;
}

Json stateOf(const OrderBook& b) {
  Json s;
  b.fillState(&s);
  return s;
}

const Json& action(const Json& state, const std::string& id) {
  for (const Json& a : state["actionStates"]) {
    if (a["actionId"] == id) return a;
  }
  static const Json none;
  return none;
}

TEST(OrderBook, ATransferOrderIsThePlanOfAJobWithTheNodesPassedOnTheWay) {
  OrderBook book(loopSite(), "station_a");
  const auto d = book.receive(order("o1", 0,
                                    {{"station_a", true, {{"pick", "p1"}}},
                                     {"station_b"},
                                     {"station_c", true, {{"drop", "d1"}}}}));
  ASSERT_EQ(d.kind, OrderBook::Decision::Kind::kNewOrder);
  EXPECT_EQ(kinds(d.steps),
            "navigate:station_a dock:station_a pick:station_a leave:station_a navigate:station_c "
            "dock:station_c place:station_c");
  EXPECT_EQ(d.steps[0].node_sequence_id, 0u);
  EXPECT_TRUE(d.steps[0].via_sequence_ids.empty());
  EXPECT_EQ(d.steps[4].via_sequence_ids, std::vector<uint32_t>{2});  // B passed on the way
  EXPECT_EQ(d.steps[4].node_sequence_id, 4u);
  EXPECT_EQ(d.steps[1].action_id, "p1");
  EXPECT_EQ(d.steps[2].action_id, "p1");
  EXPECT_EQ(d.steps[6].action_id, "d1");
  const Json s = stateOf(book);
  EXPECT_EQ(s["orderId"], "o1");
  EXPECT_EQ(s["lastNodeId"], "");  // the robot stands before A: nothing reached yet
  EXPECT_EQ(s["nodeStates"].size(), 3u);
  EXPECT_EQ(s["edgeStates"].size(), 2u);
  EXPECT_EQ(action(s, "p1")["actionStatus"], "WAITING");
  EXPECT_TRUE(book.active());
  // The robot's progress: A reached, the pick done, B passed, C reached and the drop done.
  book.nodeReached(0);
  book.setActionStatus("p1", ActionStatus::kFinished);
  EXPECT_TRUE(book.loaded());
  book.nodeReached(2);
  EXPECT_EQ(stateOf(book)["lastNodeId"], "station_b");
  EXPECT_EQ(stateOf(book)["edgeStates"].size(), 1u);  // A -> B traversed
  book.nodeReached(4);
  book.setActionStatus("d1", ActionStatus::kFinished);
  EXPECT_FALSE(book.active());
  EXPECT_FALSE(book.loaded());
  EXPECT_TRUE(book.docked());
  EXPECT_TRUE(stateOf(book)["nodeStates"].empty());
  EXPECT_TRUE(stateOf(book)["edgeStates"].empty());
  EXPECT_EQ(stateOf(book)["lastNodeSequenceId"], 4);
}

TEST(OrderBook, ARouteOverTheJunctionTakesTheBranchOfTheOrdersEdge) {
  OrderBook book(loopSite(), "station_c");
  // Into the spur: C -> junction_1 (right) -> D; and on round the loop: junction_1 straight to A.
  const auto d = book.receive(order("o1", 0, {{"station_c"}, {"junction_1"}, {"station_d"}}));
  ASSERT_EQ(d.kind, OrderBook::Decision::Kind::kNewOrder);
  ASSERT_EQ(kinds(d.steps), "navigate:station_d");
  ASSERT_EQ(d.steps[0].step.turns.size(), 1u);
  EXPECT_EQ(d.steps[0].step.turns[0].junction, "junction_1");
  EXPECT_EQ(d.steps[0].step.turns[0].turn, navigation::Turn::kRight);
  EXPECT_EQ(d.steps[0].via_sequence_ids, (std::vector<uint32_t>{0, 2}));
  OrderBook book2(loopSite(), "station_c");
  const auto d2 = book2.receive(order("o2", 0, {{"station_c"}, {"junction_1"}, {"station_a"}}));
  ASSERT_EQ(d2.steps.size(), 1u);
  ASSERT_EQ(d2.steps[0].step.turns.size(), 1u);
  EXPECT_EQ(d2.steps[0].step.turns[0].turn, navigation::Turn::kStraight);
  EXPECT_FALSE(d.steps[0].step.merges);
  EXPECT_FALSE(d2.steps[0].step.merges);  // passes the spur's merge on the loop
  // Out of the spur: D -> A is the edge that merges with the loop (loop.yaml's `merge: true`);
  // driving on to B after A does not carry it over to the next step.
  OrderBook book3(loopSite(), "station_d");
  const auto d3 = book3.receive(order("o3", 0,
                                      {{"station_d"},
                                       {"station_a", true, {{"pick", "p1"}}},
                                       {"station_b", true, {{"drop", "d1"}}}}));
  ASSERT_EQ(kinds(d3.steps),
            "navigate:station_a dock:station_a pick:station_a leave:station_a navigate:station_b "
            "dock:station_b place:station_b");
  EXPECT_TRUE(d3.steps[0].step.merges);
  EXPECT_FALSE(d3.steps[4].step.merges);
}

/// Rejected: the errors, and the book as it was.
void expectRejected(OrderBook& book, const Json& msg, const std::string& type,
                    const std::string& ref_key, const std::string& ref_value) {
  const Json before = stateOf(book);
  const auto d = book.receive(msg);
  ASSERT_EQ(d.kind, OrderBook::Decision::Kind::kRejected) << msg.dump();
  ASSERT_FALSE(d.errors.empty());
  EXPECT_EQ(d.errors[0].type, type) << d.errors[0].description;
  bool found = false;
  for (const auto& [k, v] : d.errors[0].references)
    found = found || (k == ref_key && v == ref_value);
  EXPECT_TRUE(found) << ref_key << "=" << ref_value << " not among the references of "
                     << d.errors[0].toJson().dump();
  EXPECT_EQ(stateOf(book), before) << "a rejected order changed the book";
  EXPECT_TRUE(d.steps.empty());
}

TEST(OrderBook, BadOrdersAreRejectedWithTheSpecsErrorTypesAndChangeNothing) {
  OrderBook book(loopSite(), "station_a");
  // An unknown node; an edge the site's marks do not run (C -> A: the loop runs C -> junction_1).
  expectRejected(book, order("x", 0, {{"station_a"}, {"station_z"}}), "orderError", "nodeId",
                 "station_z");
  expectRejected(book, order("x", 0, {{"station_a"}, {"station_c"}}), "noRouteError", "edgeId",
                 "station_a->station_c");
  // Not where the robot stands.
  expectRejected(book, order("x", 0, {{"station_b"}, {"station_c"}}), "noRouteError", "nodeId",
                 "station_b");
  // A drop with nothing on the deck; a pick at a junction; an unsupported action.
  expectRejected(book, order("x", 0, {{"station_a"}, {"station_b", true, {{"drop", "d"}}}}),
                 "orderError", "actionId", "d");
  expectRejected(book,
                 order("x", 0,
                       {{"station_a"},
                        {"station_b"},
                        {"station_c"},
                        {"junction_1", true, {{"pick", "p"}}},
                        {"station_a"}}),
                 "orderError", "actionId", "p");
  expectRejected(book, order("x", 0, {{"station_a", true, {{"jump", "j"}}}}), "orderError",
                 "actionType", "jump");
  // The base ends at a junction (the robot stops only at stations).
  expectRejected(book, order("x", 0, {{"station_a"}, {"station_b"}, {"station_c"}, {"junction_1"}}),
                 "orderError", "nodeId", "junction_1");
  // A released node after the horizon.
  expectRejected(book, order("x", 0, {{"station_a"}, {"station_b", false}, {"station_c", true}}),
                 "orderError", "edgeId", "station_b->station_c");
  // An edge that does not join its nodes.
  Json bad = order("x", 0, {{"station_a"}, {"station_b"}});
  bad["edges"][0]["endNodeId"] = "station_c";
  expectRejected(book, bad, "orderError", "edgeId", "station_a->station_b");
  // A node position off the site's ring, or on another map.
  Json far = order("x", 0, {{"station_a"}, {"station_b"}});
  far["nodes"][1]["nodePosition"] = {{"x", 6.8}, {"y", 5.0}, {"mapId", "loop"}};
  expectRejected(book, far, "orderError", "nodeId", "station_b");
  far["nodes"][1]["nodePosition"] = {{"x", 6.8}, {"y", 4.0}, {"mapId", "hall_2"}};
  expectRejected(book, far, "orderError", "nodeId", "station_b");
  far["nodes"][1]["nodePosition"] = {{"x", 6.9}, {"y", 4.1}, {"mapId", "loop"}};
  EXPECT_EQ(book.receive(far).kind, OrderBook::Decision::Kind::kNewOrder);  // within 0.25 m
}

TEST(OrderBook, AnUpdateStitchesAtTheBaseEndReplacesTheHorizonAndStaleUpdatesAreRejected) {
  OrderBook book(loopSite(), "station_a");
  // Base: to A and pick; horizon: B, C.
  const auto d0 = book.receive(
      order("o1", 0,
            {{"station_a", true, {{"pick", "p1"}}}, {"station_b", false}, {"station_c", false}}));
  ASSERT_EQ(d0.kind, OrderBook::Decision::Kind::kNewOrder);
  EXPECT_EQ(kinds(d0.steps), "navigate:station_a dock:station_a pick:station_a");
  EXPECT_EQ(stateOf(book)["nodeStates"].size(), 3u);
  // The same update again: discarded silently.
  EXPECT_EQ(book.receive(order("o1", 0, {{"station_a", true, {{"pick", "p1"}}}})).kind,
            OrderBook::Decision::Kind::kIgnored);
  // An update that does not start at the base's last node (A, sequenceId 0).
  expectRejected(book, order("o1", 1, {{"station_b"}, {"station_c"}}, 2), "orderUpdateError",
                 "orderId", "o1");
  // The update: from A (stitching, its pick not repeated) over B to C, and the drop there.
  const auto d1 = book.receive(order("o1", 1,
                                     {{"station_a", true, {{"pick", "p1"}}},
                                      {"station_b"},
                                      {"station_c", true, {{"drop", "d1"}}}}));
  ASSERT_EQ(d1.kind, OrderBook::Decision::Kind::kUpdate);
  EXPECT_EQ(kinds(d1.steps), "leave:station_a navigate:station_c dock:station_c place:station_c");
  const Json s = stateOf(book);
  EXPECT_EQ(s["orderUpdateId"], 1);
  EXPECT_EQ(s["nodeStates"].size(), 3u);  // A (not reached yet), B, C: the horizon replaced
  for (const Json& n : s["nodeStates"]) EXPECT_TRUE(n["released"].get<bool>());
  EXPECT_EQ(s["actionStates"].size(), 2u);
  // An older update now.
  expectRejected(book, order("o1", 0, {{"station_a"}}), "orderUpdateError", "orderUpdateId", "0");
  // A new order while this one runs.
  expectRejected(book, order("o2", 0, {{"station_a"}}), "orderError", "orderId", "o1");
}

TEST(OrderBook, CancelFailsTheOpenActionsAndTheNextOrderStartsWhereTheRobotStands) {
  OrderBook book(loopSite(), "station_a");
  EXPECT_FALSE(book.cancel("", false));  // no order to cancel
  ASSERT_EQ(book.receive(order("o1", 0,
                               {{"station_a", true, {{"pick", "p1"}}},
                                {"station_b"},
                                {"station_c", true, {{"drop", "d1"}}}}))
                .kind,
            OrderBook::Decision::Kind::kNewOrder);
  book.nodeReached(0);
  book.setActionStatus("p1", ActionStatus::kFinished);
  // Cancelled on the way to B: the robot stands before B, the workpiece on its deck.
  ASSERT_TRUE(book.cancel("station_b", false));
  const Json s = stateOf(book);
  EXPECT_TRUE(s["nodeStates"].empty());
  EXPECT_TRUE(s["edgeStates"].empty());
  EXPECT_EQ(action(s, "p1")["actionStatus"], "FINISHED");
  EXPECT_EQ(action(s, "d1")["actionStatus"], "FAILED");
  EXPECT_FALSE(book.active());
  EXPECT_TRUE(book.loaded());
  // The next order must start before B (where the robot is); its drop may follow.
  expectRejected(book, order("o2", 0, {{"station_a"}}), "noRouteError", "nodeId", "station_a");
  const auto d =
      book.receive(order("o2", 0, {{"station_b"}, {"station_c", true, {{"drop", "d2"}}}}));
  ASSERT_EQ(d.kind, OrderBook::Decision::Kind::kNewOrder);
  EXPECT_EQ(kinds(d.steps), "navigate:station_c dock:station_c place:station_c");
  EXPECT_EQ(d.steps[0].via_sequence_ids, std::vector<uint32_t>{0});
}

TEST(OrderBook, FromADockedStationTheRobotLeavesFirst) {
  OrderBook book(loopSite(), "station_a");
  ASSERT_EQ(book.receive(order("o1", 0, {{"station_a", true, {{"pick", "p1"}}}})).kind,
            OrderBook::Decision::Kind::kNewOrder);
  book.nodeReached(0);
  book.setActionStatus("p1", ActionStatus::kFinished);
  EXPECT_FALSE(book.active());
  // Docked at A with the load: on to C and drop; the first node is A (reached).
  const auto d = book.receive(
      order("o2", 0, {{"station_a"}, {"station_b"}, {"station_c", true, {{"drop", "d"}}}}));
  ASSERT_EQ(d.kind, OrderBook::Decision::Kind::kNewOrder);
  EXPECT_EQ(kinds(d.steps), "leave:station_a navigate:station_c dock:station_c place:station_c");
  EXPECT_EQ(stateOf(book)["lastNodeId"], "station_a");
  EXPECT_EQ(stateOf(book)["nodeStates"].size(), 2u);  // B, C: A is where it stands
}

}  // namespace
}  // namespace mmh::fleet
