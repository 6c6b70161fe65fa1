#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "mmh/mapping/map_file.hpp"
#include "mmh/mapping/obstacle_map.hpp"

namespace mmh::app {

/// Writes `<stem>.bt`, `<stem>.pcd` (when there are feet), `<stem>.pgm` and `<stem>.yaml`;
/// returns the files written.
std::vector<std::string> writeMapDumps(const mapping::ObstacleMap& map, const std::string& stem);

/// `mmh map info`: format, frame, resolution, bounds, cell counts, points.
nlohmann::json mapInfoJson(const mapping::MapFile& m);
std::string mapInfoText(const mapping::MapFile& m);

/// The odometry path (x_odom_m, y_odom_m columns) of a run's trajectory.csv, frame O.
std::vector<Eigen::Vector2d> readOdometryPath(const std::string& csv_path);

/// Top view: free white, occupied black, unknown grey; the path in red when given. `scale` pixels
/// per cell (0: chosen so the longer side is about 800 px).
cv::Mat renderMap(const mapping::OccupancySlice& s, const std::vector<Eigen::Vector2d>* path,
                  int scale = 0);

/// `mmh map diff`: cells whose state differs between two maps on the same grid.
struct MapDiff {
  long compared = 0, changed = 0;
  long free_to_occupied = 0, occupied_to_free = 0, unknown_to_free = 0, unknown_to_occupied = 0,
       free_to_unknown = 0, occupied_to_unknown = 0;
  mapping::OccupancySlice a, b;  ///< both on the union grid
};
/// InputError when the resolutions differ or the grids are not aligned.
MapDiff diffMaps(const mapping::MapFile& a, const mapping::MapFile& b);
nlohmann::json mapDiffJson(const MapDiff& d);
/// B's map dimmed, cells that became occupied red, became free green, became unknown orange.
cv::Mat renderDiff(const MapDiff& d, int scale = 0);

}  // namespace mmh::app
