#pragma once
// Hand-written VDA 5050 v2.0 messages for the fleet tests (a scripted fleet manager's).
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "mmh/fleet/messages.hpp"

namespace mmh::fleet::test {

struct N {  ///< a node: id, released, node actions (type, id)
  std::string id;
  bool released = true;
  std::vector<std::pair<std::string, std::string>> actions = {};
};

inline Json header(int id, const std::string& serial = "mmh-0001") {
  return {{"headerId", id},
          {"timestamp", "2026-12-17T12:00:00.000Z"},
          {"version", "2.0.0"},
          {"manufacturer", "mmh"},
          {"serialNumber", serial}};
}

/// An order over `nodes` in sequence (sequenceIds 0, 2, 4 ... for nodes, 1, 3 ... for edges;
/// an edge is released when the node after it is).
inline Json order(const std::string& order_id, int update, const std::vector<N>& nodes,
                  int first_sequence_id = 0, const std::string& serial = "mmh-0001") {
  Json o = header(100 + update, serial);
  o["orderId"] = order_id;
  o["orderUpdateId"] = update;
  o["nodes"] = Json::array();
  o["edges"] = Json::array();
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    Json acts = Json::array();
    for (const auto& [type, id] : nodes[i].actions) {
      acts.push_back({{"actionType", type}, {"actionId", id}, {"blockingType", "HARD"}});
    }
    const int seq = first_sequence_id + 2 * static_cast<int>(i);
    o["nodes"].push_back({{"nodeId", nodes[i].id},
                          {"sequenceId", seq},
                          {"released", nodes[i].released},
                          {"actions", acts}});
    if (i == 0) continue;
    o["edges"].push_back({{"edgeId", nodes[i - 1].id + "->" + nodes[i].id},
                          {"sequenceId", seq - 1},
                          {"released", nodes[i].released},
                          {"startNodeId", nodes[i - 1].id},
                          {"endNodeId", nodes[i].id},
                          {"actions", Json::array()}});
  }
  return o;
}

inline Json instantAction(int header_id, const std::string& type, const std::string& id,
                          const Json& parameters = Json::array(),
                          const std::string& serial = "mmh-0001") {
  Json m = header(header_id, serial);
  m["actions"] = Json::array({{{"actionType", type},
                               {"actionId", id},
                               {"blockingType", "HARD"},
                               {"actionParameters", parameters}}});
  return m;
}

}  // namespace mmh::fleet::test
