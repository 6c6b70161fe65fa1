#include "mmh/navigation/avoidance.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_set>

namespace mmh::navigation {

std::string AvoidanceOptions::validate() const {
  if (noise_band_m >= 2.0 * tau_margin_m) {
    return "noise_band_m must be below twice tau_margin_m (tau_low would reach the stopping "
           "distance)";
  }
  return {};
}

AvoidanceOptions loadAvoidanceOptions(const ConfigNode& node, double robot_half_width_m,
                                      double front_edge_x_m) {
  AvoidanceOptions o;
  o.enabled = node.boolean("enabled");
  o.poh.sectors = node.integer("sectors", 8, 720);
  o.poh.window_m = node.number("window_m", 0.5, 20.0);
  o.poh.safety_m = node.number("safety_m", 0.0, 1.0);
  o.poh.robot_radius_m = robot_half_width_m;
  o.robot_half_width_m = robot_half_width_m;
  o.front_edge_x_m = front_edge_x_m;
  o.corridor_margin_m = node.number("corridor_margin_m", 0.0, 1.0);
  o.corridor_half_width_m = robot_half_width_m + o.corridor_margin_m;
  o.look_ahead_m = node.number("look_ahead_m", 0.1, 10.0);
  o.decel_mps2 = node.number("decel_mps2", 0.01, 10.0);
  o.tau_margin_m = node.number("tau_margin_m", 0.0, 5.0);
  o.noise_band_m = node.number("noise_band_m", 0.0, 5.0);
  o.detour_clearance_m = node.number("detour_clearance_m", 0.0, 2.0);
  if (o.detour_clearance_m < o.poh.safety_m) {
    node.fail("detour_clearance_m", "must be at least safety_m (" + std::to_string(o.poh.safety_m) +
                                        "): the FCL check would refuse every detour");
  }
  o.max_detour_offset_m = node.number("max_detour_offset_m", 0.1, 20.0);
  o.max_curvature_1pm = node.number("max_curvature_1pm", 0.1, 100.0);
  o.rejoin_after_m = node.number("rejoin_after_m", 0.1, 10.0);
  o.obstacle_depth_m = node.number("obstacle_depth_m", 0.0, 10.0);
  o.stop_margin_m = node.number("stop_margin_m", 0.0, 2.0);
  o.blocked_after_s = node.number("blocked_after_s", 0.0, 600.0);
  o.backups = node.integer("backups", 0, 10);
  o.backup_speed_mps = node.number("backup_speed_mps", 0.01, 1.0);
  if (node.has("backup_room_m")) o.backup_room_m = node.number("backup_room_m", 0.0, 5.0);
  if (const auto e = o.validate(); !e.empty()) node.fail("noise_band_m", e);
  return o;
}

SchmittThresholds avoidanceThresholds(const AvoidanceOptions& o, double v_max_mps) {
  return schmittThresholds(v_max_mps, o.decel_mps2,
                           o.tau_margin_m + std::max(0.0, o.front_edge_x_m - o.poh.robot_radius_m),
                           o.noise_band_m);
}

Blockage corridorBlockage(const PathCurve& path, double s_robot_m,
                          const std::vector<Eigen::Vector2d>& cells_O, const AvoidanceOptions& o,
                          double s_end_m) {
  Blockage b;
  if (path.empty()) return b;
  // A cell blocks when its centre is in the corridor: the obstacle's surface lies somewhere in
  // the cell, and the feet it was mapped from err by a few cm towards the camera.
  const double half = o.corridor_half_width_m;
  b.s_robot_m = s_robot_m;
  double nearest = 1e9;
  std::vector<CurveProjection> near;
  for (const Eigen::Vector2d& c : cells_O) {
    const CurveProjection p =
        path.project(c, s_robot_m + 0.5 * o.look_ahead_m, 0.5 * o.look_ahead_m + half + 0.5);
    if (std::abs(p.d_m) <= o.max_detour_offset_m) near.push_back(p);
    if (p.at.s_m < s_robot_m || p.at.s_m > std::min(s_end_m, s_robot_m + o.look_ahead_m)) continue;
    if (std::abs(p.d_m) > half) continue;
    if (!b.blocked) {
      b.s_first_m = b.s_last_m = p.at.s_m;
    }
    b.blocked = true;
    b.s_first_m = std::min(b.s_first_m, p.at.s_m);
    b.s_last_m = std::max(b.s_last_m, p.at.s_m);
    if (p.at.s_m < nearest) {
      nearest = p.at.s_m;
      b.first_O = c;
    }
  }
  if (b.blocked) {
    b.d_min_m = 1e9;
    b.d_max_m = -1e9;
    for (const CurveProjection& p : near) {
      if (p.at.s_m < b.s_first_m - 0.3 || p.at.s_m > b.s_last_m + 0.3) continue;
      b.d_min_m = std::min(b.d_min_m, p.d_m);
      b.d_max_m = std::max(b.d_max_m, p.d_m);
    }
  }
  return b;
}

std::vector<Detour> planDetours(const PathCurve& path, const Pose2& X_OB, const Blockage& block,
                                const std::vector<double>& free_B, const std::vector<uint8_t>& open,
                                std::optional<double> previous_B_rad, const AvoidanceOptions& o) {
  std::vector<Detour> out;
  if (!block.blocked || path.empty()) return out;
  const int n = o.poh.sectors;
  const Eigen::Vector2d p_OB(X_OB.x, X_OB.y);
  const double d_robot = path.project(p_OB, block.s_robot_m, 1.0).d_m;
  // Past its last mark the path is taken to bend on as it did (a turn whose next marks the
  // obstacle hides), not along the curve's straight extension.
  const auto pathAt = [&](double s) {
    return s > path.lastKnotS() ? path.extrapolated(s) : path.at(s);
  };
  const double s_mid = 0.5 * (block.s_first_m + block.s_last_m);
  const CurvePoint mid = pathAt(s_mid);
  // The target direction: towards the path beyond the obstacle.
  const Pose2 X_BO = X_OB.inverse();
  const Eigen::Vector2d beyond_B = X_BO.apply(pathAt(block.s_last_m + o.rejoin_after_m).p);
  const double target_B = std::atan2(beyond_B.y(), beyond_B.x());
  const auto directions =
      rankDirections(openSectors(open), n, target_B, 0.0, previous_B_rad, o.choice);
  const double w = 2.0 * kPi / n;
  const double half_robot = o.robot_half_width_m;
  // The side of the obstacle a direction passes it on, from where the robot is (it may already be
  // beside the path): the obstacle's centre (the middle of its mapped extent across the path)
  // right of the direction means passing it on its left. Angle from the direction to the centre:
  const Eigen::Vector2d normal(-std::sin(mid.theta_rad), std::cos(mid.theta_rad));
  const Eigen::Vector2d to_centre = mid.p + 0.5 * (block.d_min_m + block.d_max_m) * normal - p_OB;
  const double centre_O = std::atan2(to_centre.y(), to_centre.x());
  const auto towardsCentre = [&](double dir_B) { return wrapAngle(centre_O - X_OB.yaw - dir_B); };
  for (const double dir_B : directions) {
    const double to_c = towardsCentre(dir_B);
    if (std::abs(to_c) < 0.5 * w) continue;     // straight at the obstacle
    if (std::abs(dir_B) > 0.5 * kPi) continue;  // a detour starts forwards
    if (free_B[static_cast<std::size_t>(sectorOf(dir_B, n))] < o.stop_margin_m + 0.2) continue;
    const bool left = to_c < 0.0;  // the centre lies right of the direction
    bool side_taken = false;
    for (const Detour& e : out)
      side_taken = side_taken || (towardsCentre(e.direction_B_rad) < 0.0) == left;
    if (side_taken) continue;  // one detour per side: the cheapest direction on it
    const double offset = left ? block.d_max_m + half_robot + o.detour_clearance_m
                               : block.d_min_m - half_robot - o.detour_clearance_m;
    // Out to the offset over the length the shift from where the robot is needs (a cubic S with
    // parallel ends bends 6 h / L^2 at its ends), reached 0.3 m before the obstacle when possible.
    const auto shiftLength = [&](double h) {
      return 1.1 * std::sqrt(6.0 * std::abs(h) / o.max_curvature_1pm);
    };
    const double s_in = std::max(block.s_first_m - 0.3,
                                 block.s_robot_m + std::max(0.4, shiftLength(offset - d_robot)));
    // Beside it until 0.3 m past its far end; an obstacle seen only by its front face is taken to
    // be obstacle_depth_m deep (the floor behind it is unknown, and FCL counts unknown as free).
    const double s_out =
        std::max(std::max(block.s_last_m, block.s_first_m + o.obstacle_depth_m) + 0.3, s_in + 0.2);
    const auto beside = [&](double s) {
      const CurvePoint c = pathAt(s);
      return PathKnot{c.p + offset * Eigen::Vector2d(-std::sin(c.theta_rad), std::cos(c.theta_rad)),
                      c.theta_rad};
    };
    if (std::abs(offset) > o.max_detour_offset_m) continue;  // wider than the aisle
    Detour d;
    d.direction_B_rad = dir_B;
    const PathKnot in = beside(s_in), out_knot = beside(s_out);
    // Back onto the path over the length a lateral shift h needs to stay within the curvature
    // limit (a cubic S with parallel ends bends 6 h / L^2 at its ends).
    const double path_s_rejoin = s_out + std::max(o.rejoin_after_m - 0.2, shiftLength(offset));
    const CurvePoint rejoin = pathAt(path_s_rejoin);
    d.subgoal_O = in.p;
    d.rejoin_O = rejoin.p;
    d.past_O = pathAt(s_out).p;
    d.first_O = block.first_O;
    d.path_s_rejoin_m = path_s_rejoin;
    const std::vector<PathKnot> knots = {
        {p_OB, X_OB.yaw}, in, out_knot, {rejoin.p, rejoin.theta_rad}};
    d.curve = PathCurve(knots, 0.5, 2.0);
    d.s_start_m = d.curve.firstKnotS();
    d.s_rejoin_m = d.curve.lastKnotS();
    if (d.curve.maxCurvature(d.s_start_m, d.s_rejoin_m) > o.max_curvature_1pm) continue;
    out.push_back(std::move(d));
  }
  return out;
}

std::optional<Detour> returnToPath(const PathCurve& path, const Pose2& X_OB, double s_robot_m,
                                   const AvoidanceOptions& o) {
  if (path.empty()) return std::nullopt;
  const Eigen::Vector2d p_OB(X_OB.x, X_OB.y);
  const CurveProjection here = path.project(p_OB, s_robot_m, 1.0);
  const double length =
      std::max(0.5, 1.1 * std::sqrt(6.0 * std::abs(here.d_m) / o.max_curvature_1pm));
  const double s_rejoin = here.at.s_m + length;
  const CurvePoint rejoin =
      s_rejoin > path.lastKnotS() ? path.extrapolated(s_rejoin) : path.at(s_rejoin);
  Detour d;
  d.curve = PathCurve({{p_OB, X_OB.yaw}, {rejoin.p, rejoin.theta_rad}}, 0.5, 2.0);
  d.s_start_m = d.curve.firstKnotS();
  d.s_rejoin_m = d.curve.lastKnotS();
  if (d.curve.maxCurvature(d.s_start_m, d.s_rejoin_m) > o.max_curvature_1pm) return std::nullopt;
  d.direction_B_rad = 0.0;
  d.subgoal_O = d.rejoin_O = rejoin.p;
  d.path_s_rejoin_m = s_rejoin;
  return d;
}

std::vector<Eigen::Vector2d> clusteredCells(const std::vector<Eigen::Vector2d>& cells,
                                            double cell_m) {
  const auto key = [](long ix, long iy) {  // two 32-bit cell indices in one 64-bit key
    return (static_cast<uint64_t>(static_cast<uint32_t>(ix)) << 32) |
           static_cast<uint64_t>(static_cast<uint32_t>(iy));
  };
  const auto index = [&](double v) { return static_cast<long>(std::floor(v / cell_m)); };
  std::unordered_set<uint64_t> occupied;
  occupied.reserve(cells.size() * 2);
  for (const auto& c : cells) occupied.insert(key(index(c.x()), index(c.y())));
  std::vector<Eigen::Vector2d> out;
  for (const auto& c : cells) {
    const long ix = index(c.x()), iy = index(c.y());
    bool neighbour = false;
    for (long dx = -1; dx <= 1 && !neighbour; ++dx) {
      for (long dy = -1; dy <= 1 && !neighbour; ++dy) {
        neighbour = (dx != 0 || dy != 0) && occupied.count(key(ix + dx, iy + dy)) > 0;
      }
    }
    if (neighbour) out.push_back(c);
  }
  return out;
}

double stoppingSpeed(double free_m, const AvoidanceOptions& o) {
  return std::sqrt(2.0 * o.decel_mps2 * std::max(0.0, free_m - o.stop_margin_m));
}

}  // namespace mmh::navigation
