#pragma once

#include <Eigen/Core>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "mmh/common/geometry.hpp"
#include "mmh/mapping/obstacle_map.hpp"
#include "mmh/navigation/avoidance.hpp"
#include "mmh/navigation/path_curve.hpp"
#include "mmh/navigation/path_tracker.hpp"

namespace mmh::navigation {

/// The POH at one pose and the VFH's choice on it: what the loop steers by and what `mmh map
/// poh` draws from a dumped map, computed by the same code.
struct PohDecision {
  std::vector<double> free_B;  ///< free distance per sector (base frame)
  std::vector<uint8_t> open;   ///< its Schmitt-triggered binary state (eq. 8)
  SchmittThresholds thresholds;
  std::optional<double> direction_B_rad;  ///< the open direction cheapest towards target_B
};

/// Eq. (8) on occupied cells (in B) for a robot at rest (a first update binarises with tau),
/// and the open direction cheapest towards `target_B_rad`: `mmh map poh`.
PohDecision pohAt(const std::vector<Eigen::Vector2d>& cells_B, double cell_m,
                  const AvoidanceOptions& o, double v_max_mps, double target_B_rad = 0.0);

/// A detour the controller planned, for the plots: where it was planned and the curve (in O).
struct PlannedDetour {
  double t_s = 0.0;
  std::vector<Eigen::Vector2d> points_O;
  double direction_B_rad = 0.0;
  std::vector<double> free_B;                ///< the POH it was planned on
  std::vector<uint8_t> open;                 ///< and its binary state
  double tau_high_m = 0.0, tau_low_m = 0.0;  ///< the Schmitt trigger's thresholds (eq. 8)
};

/// One cycle's input: the tracker's curve and command, and the obstacle map.
struct AvoidanceInput {
  double t_s = 0.0;
  Pose2 X_OB;
  const PathCurve* tracked = nullptr;  ///< the path tracker's curve (not empty)
  double tracked_s_m = 0.0;            ///< the robot's place on it (the tracker's last s)
  bool goal_known = false;             ///< the curve ends at the goal's stop point
  /// The goal ring's centre (when known) and how far before it, along the path, the base's origin
  /// stops (its front edge's x plus the stop distance): obstacles past where its front will
  /// stand do not block, and a detour rejoins the path before the stop point.
  std::optional<Eigen::Vector2d> goal_O;
  double stop_short_m = 0.0;
  const mapping::ObstacleMap* map = nullptr;
  TrackCommand track;  ///< path following's command this cycle
  /// The floor before the outline's front edge the camera does not see (to its view's near
  /// edge), m: a blockage nearer than this is backed away from (AvoidanceOptions::backups).
  double blind_m = 0.0;
};

/// What happened this cycle, for the supervisor.
enum class AvoidanceEvent {
  kNone,
  kDetourPlanned,  ///< an obstacle in the corridor: on a detour now
  kRejoined,       ///< back on the path past the obstacle
  kBlocked,        ///< stopped before an obstacle with no open detour for blocked_after_s
  kBackUp,         ///< ... with the obstacle on unseen floor: backing up to see it again
};

struct AvoidanceCommand {
  TrackCommand track;  ///< the command to send: the tracker's, a detour's, or capped to stop
  AvoidanceEvent event = AvoidanceEvent::kNone;
  std::string cause;        ///< of the event
  bool on_detour = false;   ///< steering by a detour
  double free_ahead_m = 0;  ///< free distance along the driven curve (path or detour)
  /// The VFH's choice this cycle on the Schmitt-triggered POH (base frame) and on the POH
  /// binarised with the single threshold tau (what eq. 8 prevents); NaN without an obstacle in
  /// the window or an opening.
  double vfh_direction_B_rad = std::numeric_limits<double>::quiet_NaN();
  double vfh_direction_single_B_rad = std::numeric_limits<double>::quiet_NaN();
};

/// The vision VFH on top of path following (§III.D): the POH from the map around the robot and
/// its Schmitt trigger, the corridor along the path checked for obstacles, a Bezier detour to
/// the cheapest open side whose footprint FCL finds clear of the map, followed until the path is
/// rejoined (rechecked as the map grows, replanned back when the path moves), the speed capped
/// so that the robot can always stop short of the first obstacle on the driven curve, and
/// `blocked` when stopped with no open detour. Pure logic on its inputs: the caller owns the map.
class AvoidanceController {
 public:
  AvoidanceController(const AvoidanceOptions& options, const PathTrackerOptions& tracking,
                      const mapping::Footprint& footprint, double cell_m);

  /// Only while following a path (follow, approach, avoid).
  AvoidanceCommand update(const AvoidanceInput& in);
  bool onDetour() const { return detour_.has_value(); }
  /// Back up straight from X_OB on odometry, dropping the detour under way, then plan again from
  /// there with what the map holds by then: the protective field's recovery when it holds the
  /// robot at a foot the way on passes too close to. The camera does not see behind: the back-up
  /// is `distance_m` or less, up to where the footprint would come within the safety distance of
  /// a cell the map holds (an obstacle passed on a detour, not on the line straight back).
  /// Returns the distance it backs up; below `min_m` it does not back up and returns 0.
  double backUp(const mapping::ObstacleMap& map, const Pose2& X_OB, double distance_m,
                double min_m);
  /// The free distance of the last update (the floor model's lane check uses it).
  double freeAheadM() const { return free_ahead_m_; }
  const std::vector<PlannedDetour>& detours() const { return detours_; }
  /// Forgets the detour and the trigger's state (a new leg of the route).
  void reset();

  /// The footprint along [s0, s1] of `curve` is free of the map and safety_m from it (FCL).
  bool curveClear(const mapping::ObstacleMap& map, const PathCurve& curve, double s0_m, double s1_m,
                  double safety_m) const;

 private:
  void buildPath(const AvoidanceInput& in);
  void choose(const std::vector<Eigen::Vector2d>& cells_B, const Pose2& X_OB, double s_robot,
              AvoidanceCommand* out);
  void followDetour(const AvoidanceInput& in, const Blockage& block,
                    const std::vector<Eigen::Vector2d>& corridor_cells_O, double s_robot,
                    AvoidanceCommand* out);
  /// A planned detour is clear of the map: the safety distance along it (half of it over its
  /// first footprint length when the robot plans from beside an obstacle), and its tail on the
  /// path clear of the path's corridor (`corridor_cells_O`) and of contact.
  bool detourClear(const mapping::ObstacleMap& map, const Detour& d,
                   const std::vector<Eigen::Vector2d>& corridor_cells_O) const;
  bool planDetour(const AvoidanceInput& in, const Blockage& block,
                  const std::vector<double>& free_B,
                  const std::vector<Eigen::Vector2d>& corridor_cells_O, AvoidanceCommand* out);
  /// How far of `distance_m` the footprint backs straight from X_OB before it comes within the
  /// safety distance of a mapped cell.
  double clearBehindM(const mapping::ObstacleMap& map, const Pose2& X_OB, double distance_m) const;
  void capSpeed(const AvoidanceInput& in, const Blockage& block,
                const std::vector<Eigen::Vector2d>& confirmed_O, double s_robot,
                AvoidanceCommand* out);

  AvoidanceOptions o_;
  PathTrackerOptions tracking_;
  mapping::Footprint footprint_;
  double cell_m_;
  SchmittHistogram schmitt_, single_;
  SchmittThresholds thresholds_;
  std::optional<Detour> detour_;
  double detour_s_ = 0.0;
  std::vector<PathKnot> knots_;
  PathCurve path_;  ///< the path the avoidance plans on (see buildPath)
  /// This cycle, on path_: where the corridor ends (the goal's stop point plus the front edge and
  /// the safety distance, or the path's end at the goal, or nowhere), and the stop point itself.
  double s_end_ = 0.0;
  std::optional<double> s_stop_;
  std::optional<double> last_direction_B_;
  std::optional<double> last_vfh_B_, last_vfh_single_B_;
  double free_ahead_m_ = std::numeric_limits<double>::infinity();
  std::optional<double> stopped_since_s_;
  std::optional<Pose2> backing_from_;     ///< backing up from here (odometry)
  double backing_m_ = 0.0;                ///< ... this far
  int backups_done_ = 0;                  ///< since the robot last drove on past where they began
  std::optional<Pose2> first_backup_at_;  ///< where the first of them began
  int cycles_on_detour_ = 0;
  std::vector<PlannedDetour> detours_;
};

}  // namespace mmh::navigation
