#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "mmh/common/config.hpp"
#include "mmh/common/geometry.hpp"
#include "mmh/navigation/path_curve.hpp"
#include "mmh/navigation/polar_histogram.hpp"

namespace mmh::navigation {

/// The vision VFH (§III.D): when to leave the path, the POH and its Schmitt trigger, the sector
/// and the Bezier detour that rejoins the path.
struct AvoidanceOptions {
  bool enabled = true;
  PolarHistogramOptions poh;         ///< robot_radius_m: the footprint's, set at load
  double look_ahead_m = 1.6;         ///< the path's corridor is checked this far ahead
  double robot_half_width_m = 0.30;  ///< the footprint's, set at load
  double front_edge_x_m = 0.40;      ///< B to the footprint's front edge, set at load
  /// The path is blocked where a mapped obstacle cell's centre lies within the robot's half width
  /// plus this margin of it. Smaller than the POH's safety: mapped feet err a few cm towards the
  /// camera (contact shadows), and an obstacle the robot passes with clearance to spare must not
  /// take it off its path (the paper's second chair, Fig. 8).
  double corridor_margin_m = 0.02;
  double corridor_half_width_m = 0.32;  ///< robot_half_width_m + corridor_margin_m
  double decel_mps2 = 0.25;             ///< tau: the stopping distance at the speed limit ...
  double tau_margin_m = 0.25;           ///< ... plus this
  double noise_band_m = 0.20;           ///< tau_high, tau_low = tau +- half of it
  /// The detour passes the obstacle's mapped extent with this between it and the robot's side
  /// (at least safety_m: the FCL check of the curve would refuse it).
  double detour_clearance_m = 0.15;
  /// A detour leaves the path at most this far (the aisle): an obstacle wider than that blocks.
  double max_detour_offset_m = 1.5;
  /// A detour bends no tighter than this (1/m): the base follows it at its lateral acceleration
  /// limit without crawling, and the arm's camera keeps the obstacle in view.
  double max_curvature_1pm = 4.0;
  /// The detour rejoins the path at least this far past the obstacle (farther when its lateral
  /// shift needs the length to stay within max_curvature_1pm).
  double rejoin_after_m = 1.0;
  /// An obstacle seen only by its front face is taken to be this deep along the path: the detour
  /// stays beside it that long (what lies behind the face is unknown until seen).
  double obstacle_depth_m = 0.4;
  double stop_margin_m = 0.10;   ///< the speed lets the robot stop this short of contact
  double blocked_after_s = 3.0;  ///< stopped with no detour this long: `blocked`
  /// Stopped so, before an obstacle on floor the camera cannot see (nearer than its view's near
  /// edge: a person who walked away, mapped while the robot braked), the robot first backs up
  /// this many times at backup_speed_mps until it sees that floor again, then looks again.
  int backups = 2;
  double backup_speed_mps = 0.10;
  /// The second and later back-ups go at least this far (where the map lets the footprint go):
  /// the first showed the floor and no detour opened, so the robot stood too near the obstacle
  /// for a detour's S to reach its offset (1.1 sqrt(6 h / max_curvature): 1.5 m for 1.2 m).
  double backup_room_m = 0.0;
  SectorChoiceOptions choice;

  std::string validate() const;
};

/// Reads the `avoidance` section; the robot's radius and half width come from its footprint.
/// The POH's disc is the robot's half width (its lane along a sector).
AvoidanceOptions loadAvoidanceOptions(const ConfigNode& node, double robot_half_width_m,
                                      double front_edge_x_m);

/// Eq. (8)'s thresholds at the speed limit: tau is the stopping distance plus tau_margin_m,
/// counted from the front edge (the swept disc touches an obstacle front_edge - radius later than
/// the front edge does), tau_high / tau_low are tau +- half the noise band.
SchmittThresholds avoidanceThresholds(const AvoidanceOptions& o, double v_max_mps);

/// The stretch of the path ahead whose corridor holds an obstacle cell.
struct Blockage {
  bool blocked = false;
  double s_first_m = 0.0, s_last_m = 0.0;  ///< along the path, of the blocking cells
  Eigen::Vector2d first_O{0, 0};           ///< the nearest blocking cell
  /// Lateral extent (offset from the path, positive left) of the cells along the blocked stretch
  /// (+-0.3 m) within max_detour_offset_m of the path: what a detour passes on either side.
  double d_min_m = 0.0, d_max_m = 0.0;
  double s_robot_m = 0.0;
};

/// Cells (O) within the corridor (half width + half a cell's diagonal) of the path between
/// s_robot and s_robot + look_ahead. A cell beside the corridor does not block.
/// `s_end_m` ends the stretch earlier (the goal's stop point: the station beyond it is no
/// obstacle).
Blockage corridorBlockage(const PathCurve& path, double s_robot_m,
                          const std::vector<Eigen::Vector2d>& cells_O, const AvoidanceOptions& o,
                          double s_end_m = 1e9);

/// A planned detour: a smooth curve in O from the robot's pose (its heading as tangent), out to the
/// side the chosen open direction points to, past the obstacle parallel to the path (at the
/// obstacle's lateral extent plus half the robot's width and the safety distance), and back onto
/// the path past it (the path's tangent there).
struct Detour {
  PathCurve curve;
  double direction_B_rad = 0.0;  ///< the open direction it was planned for
  Eigen::Vector2d subgoal_O{0, 0}, rejoin_O{0, 0};
  double s_start_m = 0.0, s_rejoin_m = 0.0;  ///< on `curve`
  double path_s_rejoin_m = 0.0;              ///< on the path
  /// On the path 0.3 m past the far end of the obstacle it goes round (unset for the way back):
  /// until the robot is past it, a clear corridor is no sign that the obstacle is passed (the
  /// mapped gap between two obstacles can be as wide as the corridor until more of it is seen).
  std::optional<Eigen::Vector2d> past_O;
  /// The obstacle's nearest mapped cell in the path's corridor when it was planned (unset for the
  /// way back): once the corridor holds no cell from there on (the cells seen free: a person who
  /// walked on), the obstacle has gone and the robot goes back to the path at once.
  std::optional<Eigen::Vector2d> first_O;
};

/// The detours for every candidate direction of the open sectors, cheapest first (VFH+ cost).
/// `free_B` is the POH (free distance per sector, base frame), `open` its binary state.
std::vector<Detour> planDetours(const PathCurve& path, const Pose2& X_OB, const Blockage& block,
                                const std::vector<double>& free_B, const std::vector<uint8_t>& open,
                                std::optional<double> previous_B_rad, const AvoidanceOptions& o);

/// The way back once the obstacle is passed: a curve from the robot's pose (its heading as
/// tangent) onto the path with its tangent, over the length its offset needs within the curvature
/// limit (at least 0.5 m); nullopt when that curve would still bend too tightly.
std::optional<Detour> returnToPath(const PathCurve& path, const Pose2& X_OB, double s_robot_m,
                                   const AvoidanceOptions& o);

/// The cells (centres, `cell_m` apart) with at least one occupied 8-neighbour.
std::vector<Eigen::Vector2d> clusteredCells(const std::vector<Eigen::Vector2d>& cells,
                                            double cell_m);

/// The speed at which the robot still stops `stop_margin` short of a free distance.
double stoppingSpeed(double free_m, const AvoidanceOptions& o);

}  // namespace mmh::navigation
