#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "mmh/common/config.hpp"
#include "mmh/common/geometry.hpp"
#include "mmh/navigation/marks.hpp"
#include "mmh/navigation/steering.hpp"

namespace mmh::navigation {

struct PathTrackerOptions {
  SteeringOptions steering;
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
};

/// Path tracking along strip marks (§III.C, eqs. 5-7). Marks are kept in the odometry frame O, so
/// the robot keeps following the last ray between sightings (and between frames).
class PathTracker {
 public:
  explicit PathTracker(const PathTrackerOptions& options);

  /// Folds the strip observations made at X_OB into the remembered rays (rings are ignored here).
  void observe(const Pose2& X_OB, const std::vector<MarkObservation>& marks);
  /// Any other mark that proves the robot is still on its path (a ring) resets the lost distance.
  void markSeen() { travelled_since_mark_m_ = 0.0; }
  /// Steering and speed at X_OB; also advances the travelled distance.
  TrackCommand update(const Pose2& X_OB);

  const std::vector<PathRay>& rays() const { return rays_; }
  /// The ray followed now; nullptr before the first mark.
  const PathRay* activeRay() const;
  bool acquired() const { return !rays_.empty(); }
  double travelledSinceMark() const { return travelled_since_mark_m_; }
  const PathTrackerOptions& options() const { return o_; }

 private:
  void addStrip(const Pose2& X_OB, const MarkObservation& m);
  bool shouldSwitch(int i, const Eigen::Vector2d& p_OB) const;
  PathTrackerOptions o_;
  std::vector<PathRay> rays_;
  int active_ = -1;
  double travelled_since_mark_m_ = 0.0;
  std::optional<Pose2> last_pose_;
  bool lost_ = false;
};

}  // namespace mmh::navigation
