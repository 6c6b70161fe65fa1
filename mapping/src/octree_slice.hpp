#pragma once
// The 2D slice of any OcTree (internal to the mapping module).
#include <fcntl.h>
#include <octomap/OcTree.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "mmh/mapping/obstacle_map.hpp"

namespace mmh::mapping {

/// While alive, stderr (std::cerr and fprintf) goes nowhere: OctoMap's library reports its
/// progress there ("Reading binary octree type OcTree", " done.").
class QuietStderr {
 public:
  QuietStderr() : cerr_buf_(std::cerr.rdbuf(sink_.rdbuf())) {
    std::fflush(stderr);
    saved_ = dup(STDERR_FILENO);
    null_ = open("/dev/null", O_WRONLY);
    if (saved_ >= 0 && null_ >= 0) dup2(null_, STDERR_FILENO);
  }
  ~QuietStderr() {
    std::fflush(stderr);
    if (saved_ >= 0) {
      dup2(saved_, STDERR_FILENO);
      close(saved_);
    }
    if (null_ >= 0) close(null_);
    std::cerr.rdbuf(cerr_buf_);
  }
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  std::ostringstream sink_;
  std::streambuf* cerr_buf_;
  int saved_ = -1, null_ = -1;
};

/// The slice of any OcTree: every leaf whose height extent overlaps the band paints the cells it
/// covers (a pruned leaf covers several); occupied wins over free. A slice of more than
/// `max_cells` cells throws std::length_error naming its size (a file's tree at a fine resolution
/// spans up to 65536 x 65536 cells: 4 GB).
inline OccupancySlice sliceOfTree(const octomap::OcTree& tree, double z_min, double z_max,
                                  double max_cells = std::numeric_limits<double>::infinity()) {
  OccupancySlice s;
  s.resolution_m = tree.getResolution();
  if (tree.size() == 0) return s;
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    const double half = 0.5 * it.getSize(), z = it.getZ();
    if (z + half <= z_min || z - half >= z_max) continue;
    x0 = std::min(x0, it.getX() - half);
    x1 = std::max(x1, it.getX() + half);
    y0 = std::min(y0, it.getY() - half);
    y1 = std::max(y1, it.getY() + half);
  }
  if (x0 > x1) return s;
  const double r = s.resolution_m;
  s.origin_x_m = std::floor(x0 / r + 1e-6) * r;
  s.origin_y_m = std::floor(y0 / r + 1e-6) * r;
  s.width = static_cast<int>(std::ceil((x1 - s.origin_x_m) / r - 1e-6));
  s.height = static_cast<int>(std::ceil((y1 - s.origin_y_m) / r - 1e-6));
  if (static_cast<double>(s.width) * s.height > max_cells) {
    throw std::length_error("its slice spans " + std::to_string(s.width) + " x " +
                            std::to_string(s.height) + " cells");
  }
  s.cells.assign(static_cast<std::size_t>(s.width) * s.height, -1);
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    const double half = 0.5 * it.getSize(), z = it.getZ();
    if (z + half <= z_min || z - half >= z_max) continue;
    const int c0 = static_cast<int>(std::floor((it.getX() - half - s.origin_x_m) / r + 1e-6));
    const int c1 = static_cast<int>(std::ceil((it.getX() + half - s.origin_x_m) / r - 1e-6));
    const int r0 = static_cast<int>(std::floor((it.getY() - half - s.origin_y_m) / r + 1e-6));
    const int r1 = static_cast<int>(std::ceil((it.getY() + half - s.origin_y_m) / r - 1e-6));
    const bool occ = tree.isNodeOccupied(*it);
    for (int row = std::max(0, r0); row < std::min(s.height, r1); ++row) {
      for (int col = std::max(0, c0); col < std::min(s.width, c1); ++col) {
        int8_t& cell = s.cells[static_cast<std::size_t>(s.height - 1 - row) * s.width + col];
        if (occ) {
          cell = 100;
        } else if (cell != 100) {
          cell = 0;
        }
      }
    }
  }
  return s;
}

}  // namespace mmh::mapping
