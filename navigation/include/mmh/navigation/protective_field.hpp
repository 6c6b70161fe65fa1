#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "mmh/common/config.hpp"
#include "mmh/common/geometry.hpp"
#include "mmh/mapping/obstacle_map.hpp"

namespace mmh::navigation {

/// A safety scanner's protective field, on the camera's obstacle feet of the latest frame: the
/// floor the robot's driving outline sweeps along its current arc before it could stop. A foot
/// inside it stops the robot at once, whatever the map says (the map needs several sightings to
/// mark a cell, and a person walking at 1.2 m/s is in a cell for one or two frames); the robot
/// drives on once the field at its cruising speed has been clear for `clear_s`.
struct ProtectiveFieldOptions {
  bool enabled = true;
  double brake_decel_mps2 = 0.8;  ///< the base's braking (at most its wheel acceleration limit)
  double reaction_s = 0.15;       ///< frame age and one control period: driven before braking
  double margin_m = 0.05;         ///< ahead, on top of the stopping distance
  double side_margin_m = 0.02;    ///< beside the outline (the detours pass 0.15 m clear)
  /// Feet (image columns) in the field before it trips: a speck of misclassified floor is one or
  /// two columns; a person's leg at 2 m spans dozens.
  int min_feet = 6;
  double clear_s = 1.0;           ///< the field clear this long before driving on
  double blocked_after_s = 10.0;  ///< stopped by it this long: the mission ends blocked
  /// Held this long with a foot still in the field: back up back_up_m and plan the way on again
  /// from there (at most back_ups times per leg; 0: never), before blocked_after_s ends it.
  double back_up_after_s = 3.0;
  double back_up_m = 1.2;
  int back_ups = 1;
  /// A column cut off by the image's bottom is explained by a mapped cell within this of its line
  /// of sight (cutColumnSpan), if that cell has been occupied static_after_s (a person's cells are
  /// newer: where they walk, they leave cells behind them).
  double cut_explain_m = 0.15;
  double static_after_s = 1.0;
};

ProtectiveFieldOptions loadProtectiveFieldOptions(const ConfigNode& node);

/// Where an image column's obstacle may stand on the floor, in B: its foot (a == b) or, for an
/// obstacle that runs out of the image's bottom (its foot hidden before the view), the stretch of
/// the column's line of sight over the floor from the view's near edge back towards the camera:
/// anywhere on it (with the camera turned into a bend that line runs slanted across the floor
/// before the robot, not straight ahead), or at ahead_B: the nearest it can be straight ahead, or,
/// where a mapped obstacle explains the column, that obstacle's mapped cell.
struct FootSpan {
  Eigen::Vector2d a_B{0, 0}, b_B{0, 0};
  std::optional<Eigen::Vector2d> ahead_B;
};

/// The span seen from a base that has moved since: X_B2B1 is the old base frame B1 in the new B2.
FootSpan movedSpan(const FootSpan& f, const Pose2& X_B2B1);

/// The span of a column cut off by the image's bottom: from the floor point of its bottom pixel
/// (p_B_near) back along its line of sight to the camera's floor point, ending at the first point
/// within explain_m of a cell of mapped_B (cells that have stood still, in B): the obstacle passed
/// beside, mapped while it was in view, is what the column shows (its hidden side lies up to a
/// few cells from its mapped face). That cell is then the span's ahead_B: the obstacle stands
/// there, and it may stand in the field itself.
FootSpan cutColumnSpan(const Eigen::Vector2d& p_B_near, const Eigen::Vector2d& p_B_camera,
                       const std::vector<Eigen::Vector2d>& mapped_B, double explain_m);

class ProtectiveField {
 public:
  /// The driving outline (mission::footprintOf), in B.
  ProtectiveField(const ProtectiveFieldOptions& options, const mapping::Footprint& outline);

  /// How far past the outline's front edge the field reaches at speed v (m).
  double reachM(double v_mps) const;
  /// The nearest of the feet (floor points in B, now) inside the field of a robot driving at v_mps
  /// along the arc of turn rate omega_radps (its outline swept along the arc for reachM(v), less
  /// the floor it stands on), when at least min_feet are; none when the field is clear or the
  /// robot is not driving forward.
  std::optional<Eigen::Vector2d> intrusion(const std::vector<Eigen::Vector2d>& feet_B, double v_mps,
                                           double omega_radps) const;
  /// The same for the columns' spans: a span whose any point (every 2 cm) lies in the field counts
  /// as one foot, the nearest such point is returned.
  std::optional<Eigen::Vector2d> intrusion(const std::vector<FootSpan>& spans_B, double v_mps,
                                           double omega_radps) const;
  const ProtectiveFieldOptions& options() const { return o_; }
  double frontEdgeX() const { return x_front_; }  ///< the outline's, in B

 private:
  bool inField(const Eigen::Vector2d& p_B, double kappa, double reach) const;

  ProtectiveFieldOptions o_;
  double x_back_, x_front_, half_width_;
};

}  // namespace mmh::navigation
