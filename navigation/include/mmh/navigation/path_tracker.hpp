#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "mmh/common/config.hpp"
#include "mmh/common/geometry.hpp"
#include "mmh/navigation/marks.hpp"
#include "mmh/navigation/path_curve.hpp"
#include "mmh/navigation/site.hpp"
#include "mmh/navigation/steering.hpp"

namespace mmh::navigation {

/// What eqs. (5)-(7) take their reference from.
enum class PathModel {
  kCurve,  ///< the closest point of one smooth curve through every remembered mark
  kRays,   ///< the paper's model (§III.C): each mark's ray in turn
};

/// The speed cap on curves: the lateral acceleration v^2 |kappa| stays below a limit, and the
/// robot brakes into a curve it sees ahead.
struct CurveSpeedOptions {
  double lateral_accel_mps2 = 0.12;  ///< v^2 |kappa| at most this
  double decel_mps2 = 0.25;          ///< braking towards a tighter stretch ahead
  double preview_m = 0.6;            ///< how far ahead the curvature is looked at
};

/// The speed at which the lateral acceleration on a curvature reaches the limit (infinite on a
/// line).
double lateralAccelSpeed(double curvature_per_m, double lateral_accel_mps2);

/// The cap at arc length s of `curve`: the lowest sqrt(v_k(s')^2 + 2 decel (s' - s)) over the
/// preview, v_k from lateralAccelSpeed (infinite when the preview is straight).
double curveSpeedCap(const PathCurve& curve, double s_m, const CurveSpeedOptions& o);

struct PathTrackerOptions {
  SteeringOptions steering;
  PathModel model = PathModel::kCurve;
  CurveSpeedOptions curve_speed;
  double lookahead_m = 0.05;       ///< the curvature fed forward is the curve's this far ahead
  double merge_radius_m = 0.20;    ///< observations this close are the same mark
  double switch_lead_m = 0.15;     ///< take the next mark's ray this far before the rays cross
  double search_speed_mps = 0.10;  ///< straight ahead until the first mark is seen
  double lost_distance_m = 3.0;    ///< travelled without a mark in sight: give up

  std::string validate() const;
};

/// Reads the `path_following` section (steering keys inline).
PathTrackerOptions loadPathTrackerOptions(const ConfigNode& node);

/// A strip mark remembered in the odometry frame O: a ray the robot should follow (§III.C).
struct PathRay {
  Eigen::Vector2d p_OK{0, 0};
  double theta_O_rad = 0.0;  ///< direction of travel along the mark
  int observations = 0;
  double weight = 0.0;     ///< the sightings' summed weight, fading with each new sighting
  bool on_branch = false;  ///< past the last junction's ring, on the branch taken there
  /// The first strip of a branch that turns off at a junction: the tape kinks (a corner without
  /// an arc) between the way in and this strip's line.
  bool corner_before = false;
  /// Merging (PathTracker::setMerging): where the way on ran into another line before this strip
  /// (the crossing of the lines, with the joined line's direction).
  std::optional<PathKnot> join_before;
};

enum class TrackStatus {
  kSearching,  ///< no mark yet: straight ahead at the search speed
  kTracking,   ///< following the active ray (eqs. 5-7)
  kLost,       ///< travelled lost_distance_m without seeing a mark: stopped
};

struct TrackCommand {
  TrackStatus status = TrackStatus::kSearching;
  double v_mps = 0.0;
  double omega_radps = 0.0;
  bool has_reference = false;
  double d_m = 0.0;            ///< eq. (5) lateral error against the active ray
  double theta_err_rad = 0.0;  ///< eq. (5) heading error
  double theta_steer_rad = 0.0;
  double curvature_per_m = 0.0;  ///< of the reference, fed forward as v * kappa (curve model)
  double s_m = 0.0;              ///< arc length of the closest point (curve model)
  double speed_cap_mps = 0.0;    ///< the curvature cap (infinite on a line)
};

/// Whether `ray` continues the path from `before` as a smooth line or curve would: the chord
/// between them runs between their two directions (15 deg of slack, or 5 cm across). A strip of a
/// line merging from the side, or of one running beside the path, does not.
bool continuesSmoothly(const PathRay& before, const PathRay& ray);

/// Eqs. (5)-(7) against a curve: the closest point near *s_hint (updated; a global search when
/// negative), the curvature fed forward, the speed capped on curves. The path tracker's curve
/// model and the obstacle detour both steer by it.
TrackCommand followCurve(const PathCurve& curve, const Pose2& X_OB, double* s_hint,
                         const PathTrackerOptions& o);

/// Path tracking along strip marks (§III.C, eqs. 5-7). Marks are kept in the odometry frame O, so
/// the robot keeps following the last ray between sightings (and between frames).
class PathTracker {
 public:
  explicit PathTracker(const PathTrackerOptions& options);

  /// Folds the strip observations made at X_OB into the remembered rays (rings are ignored here).
  void observe(const Pose2& X_OB, const std::vector<MarkObservation>& marks);
  /// The goal station's ring lies on the path: the curve ends through it (its direction there is
  /// the chord's from the last strip), so the stop is approached along the path, not along the
  /// last strip's line. Ignored unless it lies ahead of the last strip.
  void setGoalPoint(const Eigen::Vector2d& p_OK);
  /// The goal is left behind (a new leg of the route): the curve runs on through the marks.
  void clearGoalPoint() {
    goal_O_.reset();
    curve_stale_ = true;
  }
  /// A new leg of the route: the branches not taken on the last one are forgotten.
  void clearBranches() {
    branch_.reset();
    ignored_.clear();
  }
  /// A junction's ring identified at p_OJ: from it on the marks branch, and the robot follows the
  /// branch `turn` names. The ring is the last mark before the split: a strip ahead of it that
  /// does not continue the branch taken starts a branch, told apart by its direction against the
  /// way in (straight within branch_split_rad, else left or right); the strips of the other
  /// branches, and every strip that continues one of them, are ignored.
  void takeBranch(const Eigen::Vector2d& p_OJ, Turn turn, double branch_split_rad);
  /// The leg ends by merging into another line from the side (the site graph's edge says so): a
  /// strip that continues both the way on and a line not followed marks where the two join, and
  /// the path kinks onto the joined line there. Without it a line merging into the way on (from
  /// the side, seen while passing) is only ignored.
  void setMerging(bool merging) { merging_ = merging; }
  /// Any other mark that proves the robot is still on its path (a ring) resets the lost distance.
  void markSeen() { travelled_since_mark_m_ = 0.0; }
  /// Steering and speed at X_OB; also advances the travelled distance.
  TrackCommand update(const Pose2& X_OB);

  /// The remembered marks in path order.
  const std::vector<PathRay>& rays() const { return rays_; }
  /// The strips of branches not taken (not followed).
  const std::vector<PathRay>& ignored() const { return ignored_; }
  /// The curve through them (curve model; empty before the first mark or with the ray model).
  const PathCurve& curve() const { return curve_; }
  /// Arc length of the last closest point on curve() (-1 before the first).
  double lastS() const { return s_hint_; }
  /// The ray followed now; nullptr before the first mark.
  const PathRay* activeRay() const;
  bool acquired() const { return !rays_.empty(); }
  double travelledSinceMark() const { return travelled_since_mark_m_; }
  const PathTrackerOptions& options() const { return o_; }

 private:
  void addStrip(const Pose2& X_OB, const MarkObservation& m);
  /// Whether a new strip (not yet remembered) is not the way on: it belongs to a branch not
  /// taken, or it lies ahead beside the path without continuing it smoothly (a line merging from
  /// the side, a parallel one). Marks it on_branch when it starts or continues the branch taken.
  bool offPath(PathRay* ray) const;
  static std::optional<PathKnot> joinPoint(const PathRay& before, const PathRay& line,
                                           const PathRay& ray);
  bool shouldSwitch(int i, const Eigen::Vector2d& p_OB) const;
  void insertRay(const PathRay& ray);
  void followRays(const Pose2& X_OB, TrackCommand* cmd);
  void followCurve(const Pose2& X_OB, TrackCommand* cmd);
  struct Branching {
    Eigen::Vector2d p_OJ;
    double theta_in_rad;  ///< the way in at the junction
    Turn turn;
    double split_rad;
  };
  PathTrackerOptions o_;
  std::vector<PathRay> rays_;
  std::vector<PathRay> ignored_;
  std::optional<Branching> branch_;
  PathCurve curve_;
  bool curve_stale_ = true;
  std::optional<Eigen::Vector2d> goal_O_;
  std::size_t first_knot_ = 0;  ///< the first remembered mark the curve runs through
  std::optional<Eigen::Vector2d> last_foot_O_;  ///< the previous closest point, to find it again
  double s_hint_ = -1.0;
  int active_ = -1;
  double travelled_since_mark_m_ = 0.0;
  std::optional<Pose2> last_pose_;
  bool lost_ = false;
  bool merging_ = false;
};

}  // namespace mmh::navigation
