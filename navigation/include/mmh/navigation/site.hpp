#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "mmh/common/config.hpp"

namespace mmh::navigation {

/// What a ring on the floor marks: a station to dock at, or a junction where the marks branch.
enum class NodeKind { kStation, kJunction };
const char* toString(NodeKind k);

/// A node of the site, told apart from the others by the size of its ring mark: the ring's outer
/// radius is its code (read by perception on the floor).
struct Station {
  std::string name;
  double ring_outer_radius_m = 0.12;
  NodeKind kind = NodeKind::kStation;
  /// The ring's centre on the site's map (frame M of `map_id`), when the site file gives it:
  /// what a fleet manager's node positions are checked against (mmh::fleet).
  std::optional<Eigen::Vector2d> p_M = std::nullopt;
};

/// Which of a junction's branches an edge leaves by, seen in the direction of travel.
enum class Turn { kLeft, kStraight, kRight };
const char* toString(Turn t);
/// "left" | "straight" | "right"; nullopt for anything else.
std::optional<Turn> turnOf(const std::string& s);
/// The branch a strip's direction belongs to, from its angle to the way in (positive left):
/// straight within +-branch_split_rad, else left or right.
Turn turnOfAngle(double angle_rad, double branch_split_rad);

/// One stretch of marks, driven from `from` to `to` (edges are one-way: the direction the marks'
/// route is driven in). An edge that leaves a junction names the branch it takes there.
struct SiteEdge {
  std::string from, to;
  double length_m = 0.0;
  std::optional<Turn> turn;  ///< set exactly when `from` is a junction
  /// The edge's marks end by merging into another line from the side (`merge: true`): there the
  /// robot kinks onto the line it joins (a merge has no ring).
  bool merges = false;
};

/// Take `turn` at `junction` (a route's decision, in driving order).
struct RouteTurn {
  std::string junction;
  Turn turn = Turn::kStraight;
};

/// The shortest way through the graph.
struct Route {
  std::vector<std::string> nodes;  ///< from the first node met to the goal, both included
  double length_m = 0.0;
  std::vector<RouteTurn> turns;  ///< at every junction on the way (the goal's excluded)
  bool merges = false;           ///< an edge on the way merges into another line
};

/// What is wrong with a site: the file's key and why (empty when nothing is).
struct SiteProblem {
  std::string key;
  std::string message;
  explicit operator bool() const { return !message.empty(); }
};

/// How every station of the site lays out its positioning and docking marks (Fig. 5), relative to
/// the designated pose of B when docked (x along the station, the station on the right).
struct DockingLayout {
  /// The positioning ring's centre lies on the docked base's centreline this far ahead of B; the
  /// positioning strip lies on the centreline at B.
  double ring_ahead_m = 1.00;
  Eigen::Vector2d p_BD{0.15, -0.50};                 ///< the docking mark's centre, docked
  double mark_length_m = 0.16, mark_width_m = 0.10;  ///< its long side along x_B
  /// The pick's top location: the camera's position in B, docked, above the workpiece's place.
  Eigen::Vector3d p_B_pick_top{0.15, -0.85, 1.30};
};

/// config/site.yaml: the stations the robot may be sent to, the junctions where the marks branch,
/// and (optionally) the site graph of the mark paths between them. Without edges the site has one
/// path: the robot follows the marks it sees to its goal's ring.
struct Site {
  DockingLayout docking;
  double ring_code_tolerance_m = 0.02;  ///< a ring matches a code within this
  std::string map_id = "site";          ///< the name of the site's map (VDA 5050 mapId)
  std::vector<Station> stations;
  std::vector<Station> junctions;  ///< kind kJunction
  std::vector<SiteEdge> edges;
  /// A junction's branches are told apart by their strips' directions: straight within this.
  double branch_split_rad = 0.35;
  /// The marks' geometry on the floor (the one place the scenarios and perception read it).
  double strip_length_m = 0.30, strip_width_m = 0.05;
  double ring_inner_ratio = 0.5;  ///< a ring's inner radius / its outer radius

  /// The station named so (junctions are not stations); nullptr when none is.
  const Station* find(const std::string& name) const;
  /// The station or junction named so; nullptr when none is.
  const Station* findNode(const std::string& name) const;
  /// The station or junction whose code matches a measured ring radius; nullptr when none does.
  const Station* identify(double ring_outer_radius_m) const;
  bool hasGraph() const { return !edges.empty(); }
  /// The edges leaving `node`, in file order (a junction's listed left to right).
  std::vector<const SiteEdge*> outgoing(const std::string& node) const;
  /// The shortest route (Dijkstra over edge lengths) from the node `from` (the first met) to the
  /// station `to`; nullopt when the graph has none. Without a graph: the direct route.
  std::optional<Route> route(const std::string& from, const std::string& to) const;
  /// Empty when valid: names are unique, codes lie more than two tolerances apart, and the graph
  /// (if any) joins known nodes, with a junction's edges (at least two) naming distinct turns and
  /// every other node leaving by at most one edge.
  SiteProblem validate() const;
};

/// Reads config/site.yaml (`stations`, `junctions`, `edges: [{from, to, length_m, turn, merge}]`);
/// InputError naming the key when a value or the graph is wrong.
Site loadSiteFile(const std::string& path);

}  // namespace mmh::navigation
