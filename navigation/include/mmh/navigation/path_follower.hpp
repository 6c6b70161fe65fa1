#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "mmh/common/config.hpp"
#include "mmh/common/geometry.hpp"
#include "mmh/navigation/steering.hpp"

namespace mmh::navigation {

/// A floor mark as perception reports it, in the base frame B.
struct MarkObservation {
  enum class Type { kStrip, kRing } type = Type::kStrip;
  Eigen::Vector2d p_BK{0, 0};      ///< centre on the floor, m
  double orientation_B_rad = 0.0;  ///< strips: axis angle from x_B, modulo pi
};

struct PathFollowerOptions {
  SteeringOptions steering;
  double stop_distance_m = 0.60;   ///< paper: ring centre 60 cm ahead of the front edge
  double front_edge_x_m = 0.40;    ///< from B to the footprint's front edge (robot geometry)
  double decel_mps2 = 0.25;        ///< braking towards the stop point
  double creep_speed_mps = 0.02;   ///< slowest approach speed before the stop
  double merge_radius_m = 0.20;    ///< observations this close are the same mark
  double switch_lead_m = 0.05;     ///< take the next mark's ray this far before reaching it
  double search_speed_mps = 0.10;  ///< straight ahead until the first mark is seen
  double lost_distance_m = 3.0;    ///< travelled without a mark in sight: give up

  std::string validate() const;
};

/// Reads the `path_following` section (steering keys inline).
PathFollowerOptions loadPathFollowerOptions(const ConfigNode& node, double front_edge_x_m);

enum class NavMode { kSearch, kFollow, kApproach, kArrived, kLost };
const char* toString(NavMode m);

/// A strip mark remembered in the odometry frame O: a ray the robot should follow (§III.C).
struct PathRay {
  Eigen::Vector2d p_OK{0, 0};
  double theta_O_rad = 0.0;  ///< direction of travel along the mark
  int observations = 0;
};

struct NavCommand {
  double v_mps = 0.0;
  double omega_radps = 0.0;
  NavMode mode = NavMode::kSearch;
  bool has_reference = false;
  double d_m = 0.0;            ///< eq. (5) lateral error against the active ray
  double theta_err_rad = 0.0;  ///< eq. (5) heading error
  double theta_steer_rad = 0.0;
  double stop_remaining_m =
      0.0;  ///< distance still to go to the stop point (when the ring is known)
};

/// Path following along strip marks and the stop at the goal ring (§III.C, §V.B). Marks are kept in
/// the odometry frame, so the robot keeps following the last ray between sightings.
class PathFollower {
 public:
  explicit PathFollower(const PathFollowerOptions& options);

  NavCommand update(const Pose2& X_OB, const std::vector<MarkObservation>& marks);

  const std::vector<PathRay>& rays() const { return rays_; }
  /// The ray followed now; nullptr before the first mark.
  const PathRay* activeRay() const;
  std::optional<Eigen::Vector2d> ringO() const { return ring_O_; }
  bool acquired() const { return !rays_.empty(); }

 private:
  void integrate(const Pose2& X_OB, const std::vector<MarkObservation>& marks);
  bool shouldSwitch(int i, const Eigen::Vector2d& p_OB) const;
  PathFollowerOptions o_;
  std::vector<PathRay> rays_;
  int active_ = -1;
  std::optional<Eigen::Vector2d> ring_O_;
  Eigen::Vector2d last_seen_at_{0, 0};
  double travelled_since_mark_m_ = 0.0;
  std::optional<Pose2> last_pose_;
  NavMode mode_ = NavMode::kSearch;
};

}  // namespace mmh::navigation
