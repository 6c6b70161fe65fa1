#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mmh/common/config.hpp"

namespace mmh::mapping {

struct ObstacleMapOptions {
  std::string frame_id = "odom";  ///< the frame the map is kept in (O), written into the dumps
  double resolution_m = 0.05;     ///< OctoMap leaf size
  double prob_hit = 0.7;          ///< OctoMap sensor model: an obstacle foot in the cell
  double prob_miss = 0.4;         ///< the cell's floor seen free
  double clamp_min = 0.1192, clamp_max = 0.971;  ///< OctoMap's clamping thresholds
  double cloud_voxel_m = 0.02;  ///< the feet cloud keeps one point per voxel of this size
  double slice_z_min_m = 0.0;   ///< the 2D slice covers this height band
  double slice_z_max_m = 0.5;

  /// Empty when valid, else what is wrong.
  std::string validate() const;
};

ObstacleMapOptions loadObstacleMapOptions(const ConfigNode& node);
/// Reads config/mapping.yaml; InputError names the file, line and key.
ObstacleMapOptions loadMappingFile(const std::string& path);

/// A 2D occupancy slice in the ROS map_server convention: row 0 is the top (largest y), cells
/// -1 unknown, 0 free, 100 occupied.
struct OccupancySlice {
  double resolution_m = 0.05;
  double origin_x_m = 0.0, origin_y_m = 0.0;  ///< position in O of the bottom-left cell's corner
  int width = 0, height = 0;
  std::vector<int8_t> cells;  ///< row-major, row 0 at the top
  int8_t at(int col, int row_from_top) const {
    return cells[static_cast<std::size_t>(row_from_top) * width + col];
  }
  /// The cell holding point (x, y) of O: -1 outside the slice too.
  int8_t atPoint(double x_m, double y_m) const;
};

/// The robot's footprint for collision checks: a box on the floor, in B (x forward, y left).
struct Footprint {
  double length_m = 0.80, width_m = 0.60, height_m = 0.80;
  double center_x_m = 0.0;  ///< the box centre along x_B
};

/// A footprint at poses along a curve against the map (FCL on the map's OcTree).
struct FootprintCheck {
  bool collision = false;
  int first_collision = -1;     ///< index of the first pose in collision
  double min_distance_m = 1e9;  ///< least FCL distance from the footprint to an occupied cell
  int first_too_close = -1;     ///< index of the first pose closer than the safety distance
};

struct CellCounts {
  long occupied = 0, free = 0, unknown = 0;
};
CellCounts countCells(const OccupancySlice& s);

/// What one image column saw, in the odometry frame O: the floor is free from `from_O` to `to_O`
/// and, when `hit`, an obstacle stands at `to_O` (its foot).
struct FloorRay {
  Eigen::Vector2d from_O{0, 0}, to_O{0, 0};
  bool hit = false;
};

/// Obstacle feet on the floor (from monocular ground projection) lifted into a PCL cloud and an
/// OctoMap, with a 2D slice. The floor is a plane: the map is one layer of OctoMap leaves on it
/// (z in [0, resolution)), updated by 2D rays over the floor instead of 3D rays from the camera.
/// The header keeps PCL and OctoMap out of the caller's build.
class ObstacleMap {
 public:
  explicit ObstacleMap(const ObstacleMapOptions& options = {});
  ~ObstacleMap();
  ObstacleMap(ObstacleMap&&) noexcept;
  ObstacleMap& operator=(ObstacleMap&&) noexcept;

  /// One frame's rays: every floor cell a ray crosses gets one miss, the cell of each foot one hit
  /// (a hit wins over misses in the same frame), as OctoMap's discretised insertion does. Inner
  /// nodes on the updated paths are brought up to date before this returns; the feet join the
  /// cloud (voxel-filtered when it has doubled).
  void insertFloorRays(const std::vector<FloorRay>& rays);

  std::size_t cloudSize() const;
  /// Leaves of the tree (all are floor cells).
  std::size_t leafCount() const;
  /// True when the leaf holding the floor point (x, y) of O is occupied.
  bool occupied(double x_m, double y_m) const;
  /// True when the floor cell holding (x, y) has been observed (free or occupied).
  bool known(double x_m, double y_m) const;
  /// The root's occupancy log-odds (inner nodes are maxima of their children).
  float rootLogOdds() const;
  OccupancySlice slice() const;
  /// Centres (in O) of the occupied floor cells within `radius_m` of `centre_O` whose log-odds
  /// reach `min_log_odds` (0: every occupied cell; one hit gives 0.85 with the shipped sensor
  /// model), and that have stayed occupied through at least `min_updates` calls of
  /// insertFloorRays (frames) since they became occupied: what stands still, not where a person
  /// walked. From an index kept with the leaves, not a walk of the tree.
  std::vector<Eigen::Vector2d> occupiedCells(const Eigen::Vector2d& centre_O, double radius_m,
                                             double min_log_odds = 0.0,
                                             uint64_t min_updates = 0) const;
  /// The footprint at each pose (x, y, yaw in O) against the occupied cells, by FCL: a box
  /// against an fcl::OcTree of this map (FCL's continuous collision does not take octrees, so the
  /// caller samples the poses densely), then fcl::distance for poses not in collision, stopping
  /// at the first pose in collision. Unknown cells are free here (the camera does not see beside
  /// or behind the robot); the inner nodes FCL prunes by are always up to date in this map.
  /// With `distances` false the safety test is a second collide of the footprint grown by
  /// safety_m on every side (a box: conservative at its corners by up to 0.41 safety_m), several
  /// times cheaper than fcl::distance; min_distance_m is then only 0 (in collision) or unknown
  /// (1e9). What a planner that needs the verdict, not the distance, calls.
  FootprintCheck checkFootprint(const std::vector<Eigen::Vector3d>& poses_O, const Footprint& f,
                                double safety_m, bool distances = true) const;
  const ObstacleMapOptions& options() const { return options_; }

  /// Writers in the formats their ecosystems read, each naming the frame in a comment line the
  /// readers skip; each writes through a temporary file and a rename. InputError when the file
  /// cannot be written.
  void writePcd(const std::string& path) const;  ///< binary PCD (pcl_viewer)
  void writeBt(const std::string& path) const;   ///< OctoMap binary tree (octovis)
  /// `<stem>.pgm` and `<stem>.yaml` (ROS map_server).
  void writeSlice(const std::string& stem) const;

 private:
  struct Impl;
  ObstacleMapOptions options_;
  std::unique_ptr<Impl> impl_;
};

/// Writes `<stem>.pgm` and `<stem>.yaml` for a slice (trinary map_server files), atomically.
void writeMapServer(const OccupancySlice& s, const std::string& stem, const std::string& frame_id);

}  // namespace mmh::mapping
