#include "mmh/navigation/site.hpp"

#include <cmath>
#include <limits>
#include <map>
#include <queue>
#include <set>

#include "mmh/common/geometry.hpp"

namespace mmh::navigation {

const char* toString(NodeKind k) { return k == NodeKind::kJunction ? "junction" : "station"; }

const char* toString(Turn t) {
  switch (t) {
    case Turn::kLeft:
      return "left";
    case Turn::kStraight:
      return "straight";
    case Turn::kRight:
      return "right";
  }
  return "?";
}

std::optional<Turn> turnOf(const std::string& s) {
  for (const Turn t : {Turn::kLeft, Turn::kStraight, Turn::kRight}) {
    if (s == toString(t)) return t;
  }
  return std::nullopt;
}

Turn turnOfAngle(double angle_rad, double branch_split_rad) {
  if (angle_rad > branch_split_rad) return Turn::kLeft;
  if (angle_rad < -branch_split_rad) return Turn::kRight;
  return Turn::kStraight;
}

const Station* Site::find(const std::string& name) const {
  for (const auto& s : stations) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

const Station* Site::findNode(const std::string& name) const {
  if (const Station* s = find(name)) return s;
  for (const auto& j : junctions) {
    if (j.name == name) return &j;
  }
  return nullptr;
}

const Station* Site::identify(double r) const {
  const Station* best = nullptr;
  double best_err = ring_code_tolerance_m;
  for (const auto* nodes : {&stations, &junctions}) {
    for (const auto& s : *nodes) {
      const double err = std::abs(s.ring_outer_radius_m - r);
      if (err <= best_err) {
        best_err = err;
        best = &s;
      }
    }
  }
  return best;
}

std::vector<const SiteEdge*> Site::outgoing(const std::string& node) const {
  std::vector<const SiteEdge*> out;
  for (const auto& e : edges) {
    if (e.from == node) out.push_back(&e);
  }
  return out;
}

std::optional<Route> Site::route(const std::string& from, const std::string& to) const {
  if (!findNode(from) || !find(to)) return std::nullopt;
  if (from == to || !hasGraph()) {
    Route r;
    r.nodes = from == to ? std::vector<std::string>{to} : std::vector<std::string>{from, to};
    return r;
  }
  // Dijkstra over the edge lengths.
  std::map<std::string, double> dist;
  std::map<std::string, const SiteEdge*> via;
  using Item = std::pair<double, std::string>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  dist[from] = 0.0;
  open.push({0.0, from});
  while (!open.empty()) {
    const auto [d, u] = open.top();
    open.pop();
    if (d > dist[u]) continue;
    if (u == to) break;
    for (const SiteEdge* e : outgoing(u)) {
      const double nd = d + e->length_m;
      const auto it = dist.find(e->to);
      if (it == dist.end() || nd < it->second) {
        dist[e->to] = nd;
        via[e->to] = e;
        open.push({nd, e->to});
      }
    }
  }
  if (!dist.count(to)) return std::nullopt;
  Route r;
  r.length_m = dist[to];
  std::vector<const SiteEdge*> path;
  for (std::string n = to; n != from; n = via[n]->from) path.push_back(via[n]);
  r.nodes.push_back(from);
  for (auto it = path.rbegin(); it != path.rend(); ++it) {
    if ((*it)->turn) r.turns.push_back({(*it)->from, *(*it)->turn});
    r.merges = r.merges || (*it)->merges;
    r.nodes.push_back((*it)->to);
  }
  return r;
}

SiteProblem Site::validate() const {
  std::vector<const Station*> nodes;
  for (const auto& s : stations) nodes.push_back(&s);
  for (const auto& j : junctions) nodes.push_back(&j);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    for (std::size_t j = i + 1; j < nodes.size(); ++j) {
      if (nodes[i]->name == nodes[j]->name)
        return {"stations", "node '" + nodes[i]->name + "' twice"};
      if (std::abs(nodes[i]->ring_outer_radius_m - nodes[j]->ring_outer_radius_m) <=
          2.0 * ring_code_tolerance_m) {
        return {"stations", "rings of '" + nodes[i]->name + "' and '" + nodes[j]->name +
                                "' are too close in size to be told apart (need more than 2 x "
                                "ring_code_tolerance_m)"};
      }
    }
  }
  if (!junctions.empty() && edges.empty()) {
    return {"junctions", "junctions need the site graph's edges (which branch goes where)"};
  }
  std::set<std::pair<std::string, std::string>> seen;
  for (const SiteEdge& e : edges) {
    const std::string name = "edge " + e.from + " -> " + e.to;
    if (!findNode(e.from)) return {"edges", name + ": no node '" + e.from + "'"};
    if (!findNode(e.to)) return {"edges", name + ": no node '" + e.to + "'"};
    if (e.from == e.to) return {"edges", name + ": leads back to where it starts"};
    if (!seen.insert({e.from, e.to}).second) return {"edges", name + " twice"};
    const bool junction = findNode(e.from)->kind == NodeKind::kJunction;
    if (junction && !e.turn)
      return {"edges", name + ": leaves a junction, needs turn: left|straight|right"};
    if (!junction && e.turn)
      return {"edges", name + ": turn is only for edges that leave a junction"};
  }
  for (const Station* n : nodes) {
    const auto out = outgoing(n->name);
    if (n->kind == NodeKind::kJunction) {
      if (out.size() < 2)
        return {"edges", "junction '" + n->name + "' needs at least two edges leaving it"};
      std::set<Turn> turns;
      for (const SiteEdge* e : out) {
        if (!turns.insert(*e->turn).second) {
          return {"edges",
                  "junction '" + n->name + "' has two " + toString(*e->turn) + " branches"};
        }
      }
    } else if (out.size() > 1) {
      return {"edges", "'" + n->name +
                           "' has two edges leaving it: the marks may branch only after a "
                           "junction's ring"};
    }
  }
  return {};
}

namespace {
std::vector<Station> loadNodes(const ConfigNode& root, const std::string& key, NodeKind kind) {
  std::vector<Station> out;
  if (!root.has(key)) return out;
  for (const ConfigNode& n : root.list(key)) {
    Station s;
    s.name = n.string("name");
    s.ring_outer_radius_m = n.number("ring_outer_radius_m", 0.02, 2.0);
    s.kind = kind;
    if (n.has("xy_m")) {
      const auto xy = n.numbers("xy_m", 2, -1e5, 1e5);
      s.p_M = Eigen::Vector2d(xy[0], xy[1]);
    }
    out.push_back(s);
  }
  return out;
}
}  // namespace

Site loadSiteFile(const std::string& path) {
  const ConfigNode root = ConfigNode::loadFile(path);
  Site site;
  site.ring_code_tolerance_m = root.number("ring_code_tolerance_m", 0.001, 0.5);
  if (root.has("map_id")) site.map_id = root.string("map_id");
  const ConfigNode marks = root.child("marks");
  site.strip_length_m = marks.number("strip_length_m", 0.02, 10.0);
  site.strip_width_m = marks.number("strip_width_m", 0.005, 10.0);
  if (site.strip_width_m >= site.strip_length_m) {
    marks.fail("strip_width_m", "a strip must be longer than it is wide");
  }
  site.ring_inner_ratio = marks.number("ring_inner_ratio", 0.05, 0.95);
  const ConfigNode dock = root.child("docking");
  site.docking.ring_ahead_m = dock.number("ring_ahead_m", 0.1, 10.0);
  const auto d = dock.numbers("mark_xy_m", 2, -3.0, 3.0);
  site.docking.p_BD = {d[0], d[1]};
  const auto sz = dock.numbers("mark_size_m", 2, 0.01, 2.0);
  site.docking.mark_length_m = sz[0];
  site.docking.mark_width_m = sz[1];
  if (sz[1] >= sz[0]) dock.fail("mark_size_m", "the mark must be longer than it is wide");
  const auto top = dock.numbers("pick_top_xyz_m", 3, -5.0, 5.0);
  site.docking.p_B_pick_top = {top[0], top[1], top[2]};
  site.stations = loadNodes(root, "stations", NodeKind::kStation);
  if (site.stations.empty()) root.fail("stations", "needs at least one station");
  site.junctions = loadNodes(root, "junctions", NodeKind::kJunction);
  site.branch_split_rad =
      deg2rad(root.numberOr("branch_split_deg", rad2deg(site.branch_split_rad), 5.0, 80.0));
  if (root.has("edges")) {
    for (const ConfigNode& n : root.list("edges")) {
      SiteEdge e;
      e.from = n.string("from");
      e.to = n.string("to");
      e.length_m = n.number("length_m", 0.01, 1e5);
      if (n.has("turn")) e.turn = turnOf(n.choice("turn", {"left", "straight", "right"}));
      e.merges = n.booleanOr("merge", false);
      site.edges.push_back(e);
    }
  }
  if (const SiteProblem p = site.validate()) root.fail(p.key, p.message);
  root.finish();
  return site;
}

}  // namespace mmh::navigation
