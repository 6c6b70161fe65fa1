#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "mmh/common/config.hpp"
#include "mmh/common/geometry.hpp"
#include "mmh/navigation/marks.hpp"
#include "mmh/navigation/site.hpp"

namespace mmh::navigation {

struct StationApproachOptions {
  double stop_distance_m = 0.60;      ///< §V.B: ring centre 60 cm ahead of the front edge
  double front_edge_x_m = 0.40;       ///< from B to the footprint's front edge (robot geometry)
  double decel_mps2 = 0.25;           ///< braking towards the stop point
  double creep_speed_mps = 0.02;      ///< slowest approach speed before the stop
  double ring_merge_radius_m = 0.30;  ///< ring sightings this close are the same ring
  int min_sightings = 2;              ///< a ring is identified after this many sightings

  std::string validate() const;
};

/// Reads the `station_approach` section; the front edge comes from the robot's geometry.
StationApproachOptions loadStationApproachOptions(const ConfigNode& node, double front_edge_x_m);

/// A ring mark remembered in O, with its mean measured radius and the station it identifies.
struct RingTrack {
  Eigen::Vector2d p_OK{0, 0};
  double outer_radius_m = 0.0;
  int sightings = 0;
  std::string station;  ///< empty while the radius matches no station's code
};

struct ApproachCommand {
  bool goal_known = false;
  bool arrived = false;
  double stop_remaining_m = 0.0;  ///< to the stop point, along the heading
  double v_mps = 0.0;             ///< the requested speed capped by braking to the stop point
};

/// `marks` (in B, seen from X_OB) without the strips whose centre lies within the outer radius of
/// a ring: one of `rings` (tracked, in O) or one seen in `marks` itself. Such a "strip" is an arc
/// of the ring that something standing on it (a person's legs) cut off from the rest: the ring's
/// centre is no strip's, and steering onto it turned the robot off its path at the station.
std::vector<MarkObservation> withoutRingFragments(const std::vector<MarkObservation>& marks,
                                                  const Pose2& X_OB,
                                                  const std::vector<RingTrack>& rings);

/// The stop at the goal station's ring (§V.B): rings of other stations are recognised by their
/// code and driven past.
class StationApproach {
 public:
  /// `goal` must be a station of `site` (std::invalid_argument otherwise: a programming error, the
  /// task loader checks it for the user).
  StationApproach(const StationApproachOptions& options, const Site& site, const std::string& goal);

  void observe(const Pose2& X_OB, const std::vector<MarkObservation>& marks);
  /// Caps the speed `v_mps` requested by path tracking; arrived once the stop point is reached.
  ApproachCommand update(const Pose2& X_OB, double v_mps) const;

  /// The ring identified as the goal station's; nullptr until then.
  const RingTrack* goal() const;
  const std::vector<RingTrack>& rings() const { return rings_; }
  const std::string& goalStation() const { return goal_; }

 private:
  StationApproachOptions o_;
  Site site_;
  std::string goal_;
  std::vector<RingTrack> rings_;
};

}  // namespace mmh::navigation
