#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "mmh/common/config.hpp"
#include "mmh/common/geometry.hpp"
#include "mmh/navigation/marks.hpp"

namespace mmh::navigation {

/// A station of the site, told apart from the others by the size of its ring mark: the ring's
/// outer radius is the station's code (read by perception on the floor).
struct Station {
  std::string name;
  double ring_outer_radius_m = 0.12;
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

/// config/site.yaml: the stations the robot may be sent to.
struct Site {
  DockingLayout docking;
  double ring_code_tolerance_m = 0.02;  ///< a ring matches a code within this
  std::vector<Station> stations;
  /// The marks' geometry on the floor (the one place the scenarios and perception read it).
  double strip_length_m = 0.30, strip_width_m = 0.05;
  double ring_inner_ratio = 0.5;  ///< a ring's inner radius / its outer radius

  const Station* find(const std::string& name) const;
  /// The station whose code matches a measured ring radius; nullptr when none does.
  const Station* identify(double ring_outer_radius_m) const;
  /// Empty when valid: names are unique and codes lie more than two tolerances apart.
  std::string validate() const;
};

Site loadSiteFile(const std::string& path);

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
