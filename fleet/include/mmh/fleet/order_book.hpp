#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "mmh/fleet/messages.hpp"
#include "mmh/mission/plan.hpp"
#include "mmh/navigation/site.hpp"

namespace mmh::fleet {

/// VDA 5050 action states.
enum class ActionStatus { kWaiting, kInitializing, kRunning, kPaused, kFinished, kFailed };
const char* toString(ActionStatus s);  ///< "WAITING", ...

/// A step of the robot loop's plan and what it does of the order: a navigate reaches its target
/// node (and passes the `via` nodes on the way), a dock / pick / place carries out a node action.
struct OrderStep {
  mission::Step step;
  std::vector<uint32_t> via_sequence_ids;    ///< navigate: the nodes passed, in order
  std::optional<uint32_t> node_sequence_id;  ///< navigate: the node it stops at
  std::string action_id;                     ///< dock, pick, place: the node action's
};

/// The orders a fleet manager sends one robot, as VDA 5050 v2.0 says they are handled: a new
/// order, an update of the running one (stitched at the last node of its base, its horizon
/// replaced), or a rejection that leaves the running work untouched. Nodes are the site graph's
/// stations and junctions, edges its mark paths (one-way, in the direction driven); node actions
/// `pick` (the workpiece onto the deck) and `drop` (from the deck onto the station's fixture) are
/// the plan's dock + pick and dock + place. Pure logic: what the robot did comes in through
/// nodeReached / actionStatus, the state's order fields go out through fillState.
class OrderBook {
 public:
  /// `first_node`: the node of the site graph the robot meets first from where it stands (it
  /// stands before it, not docked).
  OrderBook(navigation::Site site, std::string first_node);

  struct Decision {
    enum class Kind { kRejected, kIgnored, kNewOrder, kUpdate };
    Kind kind = Kind::kRejected;
    std::vector<OrderStep> steps;  ///< new order: the plan; update: the steps to append
    std::vector<VdaError> errors;  ///< rejected: why (references as the spec names them)
  };
  /// An order message that passed the schema. Rejected: nothing of it is kept.
  Decision receive(const Json& order);

  /// The robot reached the node of this sequence id (and every released node before it).
  void nodeReached(uint32_t sequence_id);
  void setActionStatus(const std::string& action_id, ActionStatus s,
                       const std::string& result = "");
  /// An instant action, WAITING until it is done (or FINISHED / FAILED at once).
  void addInstantAction(const std::string& id, const std::string& type, ActionStatus s,
                        const std::string& result = "");
  /// cancelOrder once the robot stands: every action not finished fails, the nodes and edges not
  /// traversed are dropped; the robot stands before `node_ahead` ("" : at the last node reached,
  /// docked there when `docked`). False when there is no order to cancel.
  bool cancel(const std::string& node_ahead, bool docked);
  /// The robot failed an action (or a drive): the order cannot go on until it is cancelled.
  void fail() { failed_ = true; }

  bool hasOrder() const { return !order_id_.empty(); }
  /// Counts every change of what fillState reports: the state is due again when it moved.
  uint64_t revision() const { return revision_; }
  /// The node of this sequence id is released and not reached yet, and is `node_id`.
  bool pending(uint32_t sequence_id, const std::string& node_id) const;
  /// The first released node not reached yet ("" when none).
  std::string nextReleasedNode() const;
  /// Released nodes not reached yet or node actions not ended: the order runs.
  bool active() const;
  bool failed() const { return failed_; }
  const std::string& orderId() const { return order_id_; }
  uint32_t orderUpdateId() const { return order_update_id_; }
  const std::string& lastNodeId() const { return last_node_id_; }
  /// The robot stands docked at the last node reached (after a pick or a drop).
  bool docked() const { return docked_; }
  /// A load on the deck (after a pick, until its drop).
  bool loaded() const { return loaded_; }
  /// orderId, orderUpdateId, lastNodeId, lastNodeSequenceId, nodeStates, edgeStates,
  /// actionStates of the state message.
  void fillState(Json* state) const;
  const navigation::Site& site() const { return site_; }

 private:
  struct Node {
    std::string id;
    uint32_t seq = 0;
    bool released = false;
    Json position;  ///< nodePosition, or null
    Json actions;
  };
  struct Edge {
    std::string id;
    uint32_t seq = 0;
    bool released = false;
    std::string start, end;
  };
  struct ActionEntry {
    std::string id, type;
    ActionStatus status = ActionStatus::kWaiting;
    std::string result;
  };
  /// The order's nodes and edges in sequence, checked against the site; errors when they fail.
  std::vector<VdaError> parse(const Json& order, std::vector<Node>* nodes,
                              std::vector<Edge>* edges) const;
  struct Planned {
    std::vector<OrderStep> steps;
    bool end_docked = false, end_loaded = false;  ///< at the base's last node
    std::size_t last = 0;                         ///< the base's last node (index)
  };
  /// The plan for the released nodes (the first is where the robot is: at it when `reached`,
  /// docked there when `docked`, else before it); `loaded`: the deck's load before;
  /// `first_actions_done`: the first node's actions are not run (an update's stitching node).
  Planned stepsFor(const std::vector<Node>& nodes, bool reached, bool docked, bool loaded,
                   bool first_actions_done, std::vector<VdaError>* errors) const;

  navigation::Site site_;
  std::string order_id_;
  uint32_t order_update_id_ = 0;
  std::vector<Node> nodes_;  ///< nodeStates: not yet traversed
  std::vector<Edge> edges_;  ///< edgeStates: not yet traversed
  std::vector<ActionEntry> actions_;
  std::string last_node_id_;
  uint32_t last_node_seq_ = 0;
  std::string node_ahead_;  ///< the robot stands before it (not reached); "" : at last_node_id_
  bool docked_ = false, loaded_ = false, failed_ = false;
  uint64_t revision_ = 0;
  /// The base's last released node and what the robot will be there: docked, loaded.
  std::string base_end_id_;
  uint32_t base_end_seq_ = 0;
  bool base_end_docked_ = false, base_end_loaded_ = false;
};

}  // namespace mmh::fleet
