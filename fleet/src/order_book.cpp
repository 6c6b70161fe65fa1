#include "mmh/fleet/order_book.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace mmh::fleet {

const char* toString(ActionStatus s) {
  switch (s) {
    case ActionStatus::kWaiting:
      return "WAITING";
    case ActionStatus::kInitializing:
      return "INITIALIZING";
    case ActionStatus::kRunning:
      return "RUNNING";
    case ActionStatus::kPaused:
      return "PAUSED";
    case ActionStatus::kFinished:
      return "FINISHED";
    case ActionStatus::kFailed:
      return "FAILED";
  }
  return "FAILED";
}

namespace {
constexpr double kNodePositionToleranceM = 0.25;  ///< a node's position against the site's ring

bool ended(ActionStatus s) { return s == ActionStatus::kFinished || s == ActionStatus::kFailed; }

VdaError orderError(const std::string& key, const std::string& value, const std::string& why) {
  return {"orderError", {{key, value}}, why, false};
}
}  // namespace

OrderBook::OrderBook(navigation::Site site, std::string first_node)
    : site_(std::move(site)), node_ahead_(std::move(first_node)) {}

std::vector<VdaError> OrderBook::parse(const Json& order, std::vector<Node>* nodes,
                                       std::vector<Edge>* edges) const {
  std::vector<VdaError> errors;
  for (const Json& n : order.at("nodes")) {
    nodes->push_back({n.at("nodeId").get<std::string>(), n.at("sequenceId").get<uint32_t>(),
                      n.at("released").get<bool>(), n.value("nodePosition", Json()),
                      n.at("actions")});
  }
  for (const Json& e : order.at("edges")) {
    if (!e.at("actions").empty()) {
      errors.push_back(orderError("edgeId", e.at("edgeId").get<std::string>(),
                                  "edge actions are not supported (node actions pick, drop)"));
    }
    edges->push_back({e.at("edgeId").get<std::string>(), e.at("sequenceId").get<uint32_t>(),
                      e.at("released").get<bool>(), e.at("startNodeId").get<std::string>(),
                      e.at("endNodeId").get<std::string>()});
  }
  if (nodes->empty()) return {orderError("orderId", order.at("orderId"), "the order has no nodes")};
  const auto by_seq = [](const auto& a, const auto& b) { return a.seq < b.seq; };
  std::sort(nodes->begin(), nodes->end(), by_seq);
  std::sort(edges->begin(), edges->end(), by_seq);
  if (edges->size() + 1 != nodes->size()) {
    return {orderError("orderId", order.at("orderId"),
                       "an order has one edge fewer than nodes (" + std::to_string(nodes->size()) +
                           " nodes, " + std::to_string(edges->size()) + " edges)")};
  }
  bool horizon = false;
  std::set<std::string> action_ids;
  for (std::size_t i = 0; i < nodes->size(); ++i) {
    const Node& n = (*nodes)[i];
    const navigation::Station* s = site_.findNode(n.id);
    if (!s) {
      errors.push_back(orderError("nodeId", n.id, "no node '" + n.id + "' in the site's graph"));
      continue;
    }
    if (!n.position.is_null()) {
      const double tol =
          std::max(kNodePositionToleranceM, n.position.value("allowedDeviationXY", 0.0));
      const Eigen::Vector2d p(n.position.at("x").get<double>(), n.position.at("y").get<double>());
      if (n.position.at("mapId").get<std::string>() != site_.map_id) {
        errors.push_back(orderError("nodeId", n.id,
                                    "nodePosition.mapId '" +
                                        n.position.at("mapId").get<std::string>() +
                                        "' is not the site's map '" + site_.map_id + "'"));
      } else if (s->p_M && (p - *s->p_M).norm() > tol) {
        errors.push_back(orderError(
            "nodeId", n.id,
            "nodePosition is " + std::to_string((p - *s->p_M).norm()) + " m from the ring of '" +
                n.id + "' on the site's map (allowed " + std::to_string(tol) + " m)"));
      }
    }
    for (const Json& a : n.actions) {
      const std::string id = a.at("actionId"), type = a.at("actionType");
      if (!action_ids.insert(id).second) {
        errors.push_back({"orderError", {{"actionId", id}}, "actionId '" + id + "' twice", false});
      } else if (type != "pick" && type != "drop") {
        errors.push_back({"orderError",
                          {{"actionId", id}, {"actionType", type}},
                          "node action '" + type + "' is not supported (pick, drop)",
                          false});
      } else if (s->kind != navigation::NodeKind::kStation) {
        errors.push_back({"orderError",
                          {{"actionId", id}, {"nodeId", n.id}},
                          "'" + n.id + "' is a junction: a " + type + " needs a station",
                          false});
      }
    }
    if (i > 0) {
      const Edge& e = (*edges)[i - 1];
      const Node& prev = (*nodes)[i - 1];
      if (!(prev.seq < e.seq && e.seq < n.seq) || e.start != prev.id || e.end != n.id) {
        errors.push_back(orderError("edgeId", e.id,
                                    "edge '" + e.id + "' (" + e.start + " -> " + e.end +
                                        ") does not join nodes '" + prev.id + "' and '" + n.id +
                                        "' in sequence"));
      } else {
        const auto out = site_.outgoing(e.start);
        const bool known = std::any_of(
            out.begin(), out.end(), [&](const navigation::SiteEdge* g) { return g->to == e.end; });
        if (!known) {
          errors.push_back(
              {"noRouteError",
               {{"edgeId", e.id}, {"startNodeId", e.start}, {"endNodeId", e.end}},
               "no mark path leads from '" + e.start + "' to '" + e.end + "' in the site's graph",
               false});
        }
      }
      if (horizon && e.released) {
        errors.push_back(orderError("edgeId", e.id, "a released edge after the horizon began"));
      }
      horizon = horizon || !e.released;
    } else if (!n.released) {
      errors.push_back(orderError("nodeId", n.id, "the first node must be released"));
    }
    if (horizon && n.released) {
      errors.push_back(orderError("nodeId", n.id, "a released node after the horizon began"));
    }
    horizon = horizon || !n.released;
  }
  return errors;
}

OrderBook::Planned OrderBook::stepsFor(const std::vector<Node>& nodes, bool reached, bool docked,
                                       bool loaded, bool first_actions_done,
                                       std::vector<VdaError>* errors) const {
  std::size_t last = 0;
  while (last + 1 < nodes.size() && nodes[last + 1].released) ++last;
  Planned out;
  std::vector<navigation::RouteTurn> turns;
  bool merges = false;
  std::vector<uint32_t> via;
  std::string docked_at = docked ? nodes.front().id : "";
  const auto leave = [&] {
    if (docked_at.empty()) return;
    out.steps.push_back({{mission::StepKind::kLeave, docked_at, {}}, {}, {}, ""});
    docked_at.clear();
  };
  for (std::size_t i = 0; i <= last; ++i) {
    const Node& n = nodes[i];
    const bool at = i == 0 && reached;
    const bool junction = site_.findNode(n.id)->kind == navigation::NodeKind::kJunction;
    for (const navigation::SiteEdge* g :
         i > 0 ? site_.outgoing(nodes[i - 1].id) : std::vector<const navigation::SiteEdge*>{}) {
      if (g->to == n.id && g->merges) merges = true;
    }
    if (!at && n.actions.empty() && i < last) {
      via.push_back(n.seq);
    } else if (!at && junction) {
      errors->push_back(orderError("nodeId", n.id,
                                   "the released base ends at the junction '" + n.id +
                                       "': the robot stops only at a station's ring"));
      return {};
    } else if (!at) {
      leave();
      out.steps.push_back({{mission::StepKind::kNavigate, n.id, turns, merges}, via, n.seq, ""});
      turns.clear();
      merges = false;
      via.clear();
    }
    for (const Json& a : n.actions) {
      if (i == 0 && first_actions_done) break;
      const std::string id = a.at("actionId"), type = a.at("actionType");
      const bool pick = type == "pick";
      if (pick == loaded) {
        errors->push_back({"orderError",
                           {{"actionId", id}, {"nodeId", n.id}},
                           pick ? "the deck holds a load already: drop it before the pick"
                                : "no load on the deck to drop",
                           false});
        return {};
      }
      if (docked_at != n.id) {
        leave();
        out.steps.push_back({{mission::StepKind::kDock, n.id, {}}, {}, {}, id});
        docked_at = n.id;
      }
      out.steps.push_back(
          {{pick ? mission::StepKind::kPick : mission::StepKind::kPlace, n.id, {}}, {}, {}, id});
      loaded = pick;
    }
    if (junction && i < last && !at) {
      for (const navigation::SiteEdge* g : site_.outgoing(n.id)) {
        if (g->to == nodes[i + 1].id && g->turn) turns.push_back({n.id, *g->turn});
      }
    }
  }
  out.end_docked = !docked_at.empty();
  out.end_loaded = loaded;
  out.last = last;
  return out;
}

OrderBook::Decision OrderBook::receive(const Json& order) {
  Decision d;
  const std::string id = order.at("orderId");
  const uint32_t update = order.at("orderUpdateId");
  const auto reject = [&](std::vector<VdaError> errors) {
    for (VdaError& e : errors) {
      e.references.insert(e.references.begin(), {"orderUpdateId", std::to_string(update)});
      e.references.insert(e.references.begin(), {"orderId", id});
    }
    d.kind = Decision::Kind::kRejected;
    d.errors = std::move(errors);
    return d;
  };
  const bool same = hasOrder() && id == order_id_;
  if (same && update < order_update_id_) {
    return reject({{"orderUpdateError",
                    {},
                    "orderUpdateId " + std::to_string(update) +
                        " is older than the running update " + std::to_string(order_update_id_),
                    false}});
  }
  if (same && update == order_update_id_) {
    d.kind = Decision::Kind::kIgnored;  // the same update again (an MQTT resend): discarded
    return d;
  }
  std::vector<Node> nodes;
  std::vector<Edge> edges;
  if (auto errors = parse(order, &nodes, &edges); !errors.empty()) return reject(errors);
  std::vector<VdaError> errors;
  Planned plan;
  if (same) {
    if (!active() && failed_) {
      return reject({{"orderUpdateError", {}, "the order failed: cancel it first", false}});
    }
    if (nodes.front().id != base_end_id_ || nodes.front().seq != base_end_seq_) {
      return reject({{"orderUpdateError",
                      {{"nodeId", nodes.front().id}},
                      "an update starts at the base's last node '" + base_end_id_ +
                          "' (sequenceId " + std::to_string(base_end_seq_) + "), not at '" +
                          nodes.front().id + "' (" + std::to_string(nodes.front().seq) + ")",
                      false}});
    }
    plan = stepsFor(nodes, true, base_end_docked_, base_end_loaded_, true, &errors);
  } else {
    if (active() || failed_) {
      return reject({orderError(
          "orderId", order_id_,
          failed_ ? "order '" + order_id_ + "' failed: cancel it first"
                  : "order '" + order_id_ + "' still runs: update it or cancel it first")});
    }
    const std::string& here = node_ahead_.empty() ? last_node_id_ : node_ahead_;
    if (nodes.front().id != here) {
      return reject({{"noRouteError",
                      {{"nodeId", nodes.front().id}},
                      "the robot stands " + std::string(node_ahead_.empty() ? "at" : "before") +
                          " '" + here + "': a new order starts there",
                      false}});
    }
    plan = stepsFor(nodes, node_ahead_.empty(), docked_, loaded_, false, &errors);
  }
  if (!errors.empty()) return reject(errors);
  base_end_id_ = nodes[plan.last].id;
  base_end_seq_ = nodes[plan.last].seq;
  base_end_docked_ = plan.end_docked;
  base_end_loaded_ = plan.end_loaded;
  if (!same) {
    order_id_ = id;
    nodes_.clear();
    edges_.clear();
    actions_.clear();
    failed_ = false;
  } else {
    // The horizon is replaced; the stitching node is already there.
    nodes_.erase(
        std::remove_if(nodes_.begin(), nodes_.end(), [](const Node& n) { return !n.released; }),
        nodes_.end());
    edges_.erase(
        std::remove_if(edges_.begin(), edges_.end(), [](const Edge& e) { return !e.released; }),
        edges_.end());
    nodes.erase(nodes.begin());
  }
  order_update_id_ = update;
  ++revision_;
  for (const Node& n : nodes) {
    for (const Json& a : n.actions) {
      if (n.released)
        actions_.push_back({a.at("actionId"), a.at("actionType"), ActionStatus::kWaiting, ""});
    }
  }
  nodes_.insert(nodes_.end(), nodes.begin(), nodes.end());
  edges_.insert(edges_.end(), edges.begin(), edges.end());
  if (!same && node_ahead_.empty()) nodeReached(nodes.front().seq);
  d.kind = same ? Decision::Kind::kUpdate : Decision::Kind::kNewOrder;
  d.steps = std::move(plan.steps);
  return d;
}

bool OrderBook::active() const {
  for (const Node& n : nodes_) {
    if (n.released) return true;
  }
  for (const ActionEntry& a : actions_) {
    if ((a.type == "pick" || a.type == "drop") && !ended(a.status)) return true;
  }
  return false;
}

bool OrderBook::pending(uint32_t sequence_id, const std::string& node_id) const {
  return std::any_of(nodes_.begin(), nodes_.end(), [&](const Node& n) {
    return n.released && n.seq == sequence_id && n.id == node_id;
  });
}

std::string OrderBook::nextReleasedNode() const {
  for (const Node& n : nodes_) {
    if (n.released) return n.id;
  }
  return "";
}

void OrderBook::nodeReached(uint32_t sequence_id) {
  const auto it = std::find_if(nodes_.begin(), nodes_.end(),
                               [&](const Node& n) { return n.seq == sequence_id; });
  if (it == nodes_.end()) return;
  ++revision_;
  last_node_id_ = it->id;
  last_node_seq_ = it->seq;
  node_ahead_.clear();
  docked_ = false;
  nodes_.erase(nodes_.begin(), it + 1);
  edges_.erase(std::remove_if(edges_.begin(), edges_.end(),
                              [&](const Edge& e) { return e.seq < sequence_id; }),
               edges_.end());
}

void OrderBook::setActionStatus(const std::string& action_id, ActionStatus s,
                                const std::string& result) {
  for (ActionEntry& a : actions_) {
    if (a.id != action_id) continue;
    revision_ += a.status != s || a.result != result;
    a.status = s;
    a.result = result;
    if (s == ActionStatus::kFinished && (a.type == "pick" || a.type == "drop")) {
      docked_ = true;
      loaded_ = a.type == "pick";
    }
  }
}

void OrderBook::addInstantAction(const std::string& id, const std::string& type, ActionStatus s,
                                 const std::string& result) {
  actions_.push_back({id, type, s, result});
  ++revision_;
}

bool OrderBook::cancel(const std::string& node_ahead, bool docked) {
  if (!active() && !failed_) return false;
  for (ActionEntry& a : actions_) {
    if ((a.type == "pick" || a.type == "drop") && !ended(a.status)) {
      a.status = ActionStatus::kFailed;
      a.result = "cancelled (cancelOrder)";
    }
  }
  nodes_.clear();
  edges_.clear();
  ++revision_;
  node_ahead_ = node_ahead;
  docked_ = docked;
  failed_ = false;
  return true;
}

void OrderBook::fillState(Json* state) const {
  Json& s = *state;
  s["orderId"] = order_id_;
  s["orderUpdateId"] = order_update_id_;
  s["lastNodeId"] = last_node_id_;
  s["lastNodeSequenceId"] = last_node_seq_;
  s["nodeStates"] = Json::array();
  for (const Node& n : nodes_) {
    Json j = {{"nodeId", n.id}, {"sequenceId", n.seq}, {"released", n.released}};
    if (!n.position.is_null()) j["nodePosition"] = n.position;
    s["nodeStates"].push_back(j);
  }
  s["edgeStates"] = Json::array();
  for (const Edge& e : edges_) {
    s["edgeStates"].push_back({{"edgeId", e.id}, {"sequenceId", e.seq}, {"released", e.released}});
  }
  s["actionStates"] = Json::array();
  for (const ActionEntry& a : actions_) {
    Json j = {{"actionId", a.id}, {"actionType", a.type}, {"actionStatus", toString(a.status)}};
    if (!a.result.empty()) j["resultDescription"] = a.result;
    s["actionStates"].push_back(j);
  }
}

}  // namespace mmh::fleet
