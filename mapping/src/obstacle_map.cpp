#include "mmh/mapping/obstacle_map.hpp"

#include <octomap/OcTree.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "mmh/common/error.hpp"
#include "mmh/common/io.hpp"

namespace mmh::mapping {

struct ObstacleMap::Impl {
  ObstacleMapOptions options;
  pcl::PointCloud<pcl::PointXYZ> cloud;
  octomap::OcTree tree;
  explicit Impl(const ObstacleMapOptions& o) : options(o), tree(o.resolution_m) {}
};

ObstacleMap::ObstacleMap(const ObstacleMapOptions& options)
    : impl_(std::make_unique<Impl>(options)) {}
ObstacleMap::~ObstacleMap() = default;
ObstacleMap::ObstacleMap(ObstacleMap&&) noexcept = default;
ObstacleMap& ObstacleMap::operator=(ObstacleMap&&) noexcept = default;

void ObstacleMap::insertGroundPoints(const std::vector<Eigen::Vector2d>& p_OQ,
                                     const Eigen::Vector3d& p_OC) {
  octomap::Pointcloud scan;
  const auto z = static_cast<float>(impl_->options.obstacle_height_m);
  for (const auto& p : p_OQ) {
    const auto x = static_cast<float>(p.x()), y = static_cast<float>(p.y());
    impl_->cloud.push_back(pcl::PointXYZ(x, y, z));
    scan.push_back(x, y, z);
  }
  // discretize: one ray per end cell, much cheaper for dense ground points.
  impl_->tree.insertPointCloud(
      scan,
      octomap::point3d(static_cast<float>(p_OC.x()), static_cast<float>(p_OC.y()),
                       static_cast<float>(p_OC.z())),
      -1.0, false, true);
  // FCL and queries on inner nodes need them up to date (lazy evaluation leaves the root free).
  impl_->tree.updateInnerOccupancy();
}

std::size_t ObstacleMap::cloudSize() const { return impl_->cloud.size(); }

bool ObstacleMap::occupied(const Eigen::Vector3d& p_O) const {
  const octomap::OcTreeNode* n = impl_->tree.search(p_O.x(), p_O.y(), p_O.z());
  return n != nullptr && impl_->tree.isNodeOccupied(n);
}

OccupancySlice ObstacleMap::slice() const {
  OccupancySlice s;
  s.resolution_m = impl_->options.resolution_m;
  double x0, y0, z0, x1, y1, z1;
  impl_->tree.getMetricMin(x0, y0, z0);
  impl_->tree.getMetricMax(x1, y1, z1);
  if (impl_->tree.size() == 0) return s;
  const double r = s.resolution_m;
  s.origin_x_m = std::floor(x0 / r) * r;
  s.origin_y_m = std::floor(y0 / r) * r;
  s.width = static_cast<int>(std::ceil((x1 - s.origin_x_m) / r));
  s.height = static_cast<int>(std::ceil((y1 - s.origin_y_m) / r));
  s.cells.assign(static_cast<std::size_t>(s.width) * s.height, -1);
  for (auto it = impl_->tree.begin_leafs(); it != impl_->tree.end_leafs(); ++it) {
    const double z = it.getZ();
    if (z < impl_->options.slice_z_min_m || z > impl_->options.slice_z_max_m) continue;
    // A leaf may be a coarser (pruned) node: paint every slice cell it covers.
    const double half = 0.5 * it.getSize();
    const int c0 = static_cast<int>(std::floor((it.getX() - half - s.origin_x_m) / r + 1e-6));
    const int c1 = static_cast<int>(std::ceil((it.getX() + half - s.origin_x_m) / r - 1e-6));
    const int r0 = static_cast<int>(std::floor((it.getY() - half - s.origin_y_m) / r + 1e-6));
    const int r1 = static_cast<int>(std::ceil((it.getY() + half - s.origin_y_m) / r - 1e-6));
    const bool occ = impl_->tree.isNodeOccupied(*it);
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

void ObstacleMap::writePcd(const std::string& path) const {
  const std::string tmp = path + ".tmp";
  if (impl_->cloud.empty()) throw InputError(path + ": cannot write PCD of an empty cloud");
  int rc = -1;
  try {
    rc = pcl::io::savePCDFileBinary(tmp, impl_->cloud);
  } catch (const pcl::IOException&) {
    rc = -1;
  }
  if (rc != 0) throw InputError(path + ": cannot write PCD file");
  replaceFile(tmp, path);
}

void ObstacleMap::writeBt(const std::string& path) const {
  const std::string tmp = path + ".tmp";
  if (!impl_->tree.writeBinaryConst(tmp)) throw InputError(path + ": cannot write OctoMap file");
  replaceFile(tmp, path);
}

void ObstacleMap::writeSlice(const std::string& stem) const {
  const OccupancySlice s = slice();
  const std::string pgm = stem + ".pgm", yaml = stem + ".yaml";
  {
    std::ofstream out(pgm + ".tmp", std::ios::binary);
    if (!out) throw InputError(pgm + ": cannot write file");
    out << "P5\n" << s.width << " " << s.height << "\n255\n";
    for (const int8_t c : s.cells) {
      // map_server, trinary mode: 0 (black) occupied, 254 free, 205 unknown.
      out.put(static_cast<char>(c == 100 ? 0 : (c == 0 ? 254 : 205)));
    }
    if (!out.flush()) throw InputError(pgm + ": write failed");
  }
  replaceFile(pgm + ".tmp", pgm);
  {
    std::ofstream out(yaml + ".tmp");
    if (!out) throw InputError(yaml + ": cannot write file");
    out << "image: " << std::filesystem::path(pgm).filename().string() << "\n"
        << "mode: trinary\n"
        << "resolution: " << s.resolution_m << "\n"
        << "origin: [" << s.origin_x_m << ", " << s.origin_y_m << ", 0.0]\n"
        << "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
    if (!out.flush()) throw InputError(yaml + ": write failed");
  }
  replaceFile(yaml + ".tmp", yaml);
}

}  // namespace mmh::mapping
