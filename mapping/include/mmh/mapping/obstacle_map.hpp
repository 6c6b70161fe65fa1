#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

namespace mmh::mapping {

struct ObstacleMapOptions {
  double resolution_m = 0.05;       ///< OctoMap leaf size
  double obstacle_height_m = 0.05;  ///< obstacle ground points are lifted to this height
  double slice_z_min_m = 0.0;       ///< the 2D slice covers this height band
  double slice_z_max_m = 0.5;
};

/// A 2D occupancy slice in the ROS map_server convention: row 0 is the top (largest y), cells
/// -1 unknown, 0 free, 100 occupied.
struct OccupancySlice {
  double resolution_m = 0.05;
  double origin_x_m = 0.0, origin_y_m = 0.0;  ///< position in O of the bottom-left cell's corner
  int width = 0, height = 0;
  std::vector<int8_t> cells;  ///< row-major, row 0 at the top
  int8_t at(int col, int row_from_top) const { return cells[row_from_top * width + col]; }
};

/// Obstacle points on the floor (from monocular ground projection) lifted into a PCL cloud and an
/// OctoMap, with a 2D slice. The header keeps PCL and OctoMap out of the caller's build.
class ObstacleMap {
 public:
  explicit ObstacleMap(const ObstacleMapOptions& options = {});
  ~ObstacleMap();
  ObstacleMap(ObstacleMap&&) noexcept;
  ObstacleMap& operator=(ObstacleMap&&) noexcept;

  /// Obstacle ground points p_OQ (m, odometry frame O: on board, the only frame there is) seen from
  /// the camera at p_OC: the rays from the camera to the points clear free space, their end cells
  /// become occupied.
  void insertGroundPoints(const std::vector<Eigen::Vector2d>& p_OQ, const Eigen::Vector3d& p_OC);

  std::size_t cloudSize() const;
  /// True when the leaf holding the point (frame O) is occupied (after updating inner nodes).
  bool occupied(const Eigen::Vector3d& p_O) const;
  OccupancySlice slice() const;

  /// Writers in the formats their ecosystems read; each writes through a temporary file and a
  /// rename. Throw InputError when the file cannot be written.
  void writePcd(const std::string& path) const;  ///< binary PCD (pcl_viewer)
  void writeBt(const std::string& path) const;   ///< OctoMap binary tree (octovis)
  /// `<stem>.pgm` and `<stem>.yaml` (ROS map_server).
  void writeSlice(const std::string& stem) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mmh::mapping
