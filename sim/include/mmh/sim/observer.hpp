#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "mmh/common/geometry.hpp"
#include "mmh/drivers/base.hpp"
#include "mmh/sim/world.hpp"

namespace mmh::sim {

/// The designated path in W: the world's `path` when it states one (the curve the marks were laid
/// along), else the polyline through the strip marks' centres in their order in the scenario,
/// ending at the goal ring's centre; either extended back along its start. A world with neither
/// has the line from the start through the ring as its path.
class TruePath {
 public:
  /// Throws InputError when the world has no ring named `goal_ring`.
  TruePath(const World& world, const std::string& goal_ring, const Eigen::Vector2d& p_W_start,
           double back_extension_m = 20.0);
  /// Distance of p_W from the polyline, positive to the left of the direction of travel.
  double signedDistance(const Eigen::Vector2d& p_W) const;
  /// Arc length (from the polyline's start) and signed distance of p_W's closest point.
  struct Projection {
    double s_m = 0.0, d_m = 0.0;
  };
  Projection project(const Eigen::Vector2d& p_W) const;
  const std::vector<Eigen::Vector2d>& points() const { return p_W_; }

 private:
  std::vector<Eigen::Vector2d> p_W_;
};

/// Ground-truth scores of a run, computed outside the control loop from the true pose only.
struct Scores {
  double rms_lateral_error_m = 0.0;  ///< every sample, from the start
  double max_lateral_error_m = 0.0;
  double settled_rms_lateral_error_m = 0.0;   ///< samples after the first 2 m of travel
  double rms_lateral_error_after_1m_m = 0.0;  ///< samples after the first metre (curve scores)
  double max_lateral_error_after_1m_m = 0.0;
  double stop_distance_m = 0.0;        ///< front edge to the goal ring centre, along x_B
  double stop_error_m = 0.0;           ///< stop_distance_m minus the designated distance
  double stop_lateral_offset_m = 0.0;  ///< goal ring centre's offset from the robot's x axis
  double min_clearance_m = 1e9;        ///< FCL distance of the footprint to the nearest solid
  /// Obstacles (not stations) standing in the robot's lane along the true path (within half its
  /// width + 5 cm of it), and the largest lateral error more than 1.5 m past the last of them
  /// (has the robot rejoined its path?); 0 without such obstacles.
  int obstacles_on_path = 0;
  double max_lateral_error_past_obstacles_m = 0.0;
};

/// Scores a run from the simulator's ground truth: the true path, the true pose, FCL clearance.
class Observer {
 public:
  Observer(const World& world, const std::string& goal_ring, const Eigen::Vector2d& p_W_start,
           const drivers::BaseConfig& base, double designated_stop_distance_m,
           double settle_distance_m = 2.0);
  /// One sample of the true base pose; returns its signed lateral error from the true path.
  double record(const Pose2& X_WB);
  void recordClearance(double clearance_m);
  /// Stop scores from the final true pose; returns all scores.
  Scores finish(const Pose2& X_WB_final);
  const TruePath& path() const { return path_; }

 private:
  TruePath path_;
  Eigen::Vector2d p_W_ring_;
  drivers::BaseConfig base_;
  double designated_stop_m_, settle_m_;
  double s_rejoined_m_ = std::numeric_limits<double>::infinity();
  Scores s_;
  double sum_sq_ = 0.0, sum_sq_settled_ = 0.0, sum_sq_1m_ = 0.0, travelled_m_ = 0.0;
  int n_ = 0, n_settled_ = 0, n_1m_ = 0;
  bool has_last_ = false;
  Pose2 last_;
};

}  // namespace mmh::sim
