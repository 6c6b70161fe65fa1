#pragma once

#include <string>

#include "mmh/mapping/obstacle_map.hpp"

namespace mmh::mapping {

/// A map dump read back: OctoMap `.bt`, PCD `.pcd` or ROS map_server `.yaml` (+ its `.pgm`; a
/// `.pgm` is read through the `.yaml` beside it).
struct MapFile {
  std::string path;
  std::string format;          ///< "octomap-bt", "pcd", "map_server"
  std::string frame_id;        ///< as the file names it, empty when it names none
  OccupancySlice grid;         ///< the 2D occupancy (a cloud's points rasterised as occupied cells)
  std::size_t points = 0;      ///< PCD: points
  std::size_t tree_nodes = 0;  ///< OctoMap: nodes
};

/// Reads a map dump with the ecosystem's own readers (OctoMap's readBinary, PCL's loadPCDFile,
/// OpenCV's PGM reader), after checking its structure so that a truncated or corrupt file is
/// refused instead of read half-way. `cloud_resolution_m` rasterises PCD points. InputError names
/// the file and what is wrong.
struct MapReadOptions {
  double cloud_resolution_m = 0.05;  ///< cell size for a PCD's points
  /// OctoMap: only leaves whose height extent overlaps [z_min_m, z_max_m] enter the grid (a
  /// pruned leaf counts by its extent, not its centre).
  double z_min_m = -1e9, z_max_m = 1e9;
};
MapFile readMapFile(const std::string& path, const MapReadOptions& options = {});

/// Metric bounds of the grid: [x0, x1] x [y0, y1] in its frame.
struct Bounds {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};
Bounds boundsOf(const OccupancySlice& s);

}  // namespace mmh::mapping
