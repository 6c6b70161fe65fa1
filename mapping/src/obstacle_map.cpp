#include "mmh/mapping/obstacle_map.hpp"

#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>
#include <octomap/OcTree.h>
#include <pcl/console/print.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include "mmh/common/error.hpp"
#include "mmh/common/io.hpp"
#include "octree_slice.hpp"

namespace mmh::mapping {

std::string ObstacleMapOptions::validate() const {
  if (frame_id.empty()) return "frame_id must not be empty";
  if (!(resolution_m >= 0.005 && resolution_m <= 2.0)) return "resolution_m must be in [0.005, 2]";
  if (!(prob_hit > 0.5 && prob_hit < 1.0)) return "prob_hit must be in (0.5, 1)";
  if (!(prob_miss > 0.0 && prob_miss < 0.5)) return "prob_miss must be in (0, 0.5)";
  if (!(clamp_min > 0.0 && clamp_min < 0.5 && clamp_max > 0.5 && clamp_max < 1.0)) {
    return "clamping must be [min < 0.5, max > 0.5] within (0, 1)";
  }
  if (!(cloud_voxel_m > 0.0)) return "cloud_voxel_m must be > 0";
  if (!(slice_z_min_m < slice_z_max_m)) return "slice_z_m needs min < max";
  return {};
}

ObstacleMapOptions loadObstacleMapOptions(const ConfigNode& node) {
  ObstacleMapOptions o;
  o.frame_id = node.string("frame_id");
  o.resolution_m = node.number("resolution_m", 0.005, 2.0);
  o.prob_hit = node.number("prob_hit", 0.5001, 0.9999);
  o.prob_miss = node.number("prob_miss", 0.0001, 0.4999);
  const auto c = node.numbers("clamping", 2, 0.0001, 0.9999);
  o.clamp_min = c[0];
  o.clamp_max = c[1];
  o.cloud_voxel_m = node.number("cloud_voxel_m", 0.001, 10.0);
  const auto z = node.numbers("slice_z_m", 2, -100.0, 100.0);
  o.slice_z_min_m = z[0];
  o.slice_z_max_m = z[1];
  if (const std::string e = o.validate(); !e.empty()) node.fail("resolution_m", e);
  return o;
}

ObstacleMapOptions loadMappingFile(const std::string& path) {
  const ConfigNode root = ConfigNode::loadFile(path);
  const ObstacleMapOptions o = loadObstacleMapOptions(root.child("obstacle_map"));
  root.finish();
  return o;
}

int8_t OccupancySlice::atPoint(double x_m, double y_m) const {
  // Compared as doubles first: a query far off the grid (or not finite) has no int cell index.
  const double col_d = std::floor((x_m - origin_x_m) / resolution_m);
  const double row_d = std::floor((y_m - origin_y_m) / resolution_m);
  if (!(col_d >= 0.0 && row_d >= 0.0 && col_d < width && row_d < height)) return -1;
  return at(static_cast<int>(col_d), height - 1 - static_cast<int>(row_d));
}

CellCounts countCells(const OccupancySlice& s) {
  CellCounts c;
  for (const int8_t v : s.cells) {
    if (v == 100) {
      ++c.occupied;
    } else if (v == 0) {
      ++c.free;
    } else {
      ++c.unknown;
    }
  }
  return c;
}

namespace {

constexpr int kKeyOffset = 32768;  // OctoMap's tree_max_val for 16 levels

/// The first line of a file's text, then `comment`, then the rest.
std::string withCommentAfterFirstLine(const std::string& text, const std::string& comment) {
  const std::size_t eol = text.find('\n');
  if (eol == std::string::npos) return text;
  return text.substr(0, eol + 1) + comment + text.substr(eol + 1);
}

}  // namespace

struct ObstacleMap::Impl {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  std::size_t cloud_filtered_size = 0;
  octomap::OcTree tree;
  uint16_t z_key;
  double inv_res;
  // One frame's cells: 0 untouched, 1 free, 2 occupied, over the frame's bounding box.
  std::vector<uint8_t> scratch;
  // Occupied leaves by their (x, y) key, with their log-odds and the update they became occupied
  // at.
  struct Occupied {
    float log_odds;
    uint64_t since;
  };
  std::unordered_map<uint32_t, Occupied> occupied_keys;
  uint64_t updates = 0;  // insertFloorRays calls

  explicit Impl(const ObstacleMapOptions& o) : tree(o.resolution_m), inv_res(1.0 / o.resolution_m) {
    tree.setProbHit(o.prob_hit);
    tree.setProbMiss(o.prob_miss);
    tree.setClampingThresMin(o.clamp_min);
    tree.setClampingThresMax(o.clamp_max);
    z_key = tree.coordToKey(0.5 * o.resolution_m);
  }
  int index(double x) const { return static_cast<int>(std::floor(x * inv_res)); }

  // The path from the root to the last leaf visited: consecutive cells share most of it.
  static constexpr int kDepth = 16;
  std::array<octomap::OcTreeNode*, kDepth + 1> path{};
  std::array<uint64_t, kDepth + 1> prefix{};
  int path_valid = 0;
  // The inner nodes above this frame's leaves, per depth.
  std::array<std::vector<octomap::OcTreeNode*>, kDepth> touched;

  static uint64_t prefixOf(const octomap::OcTreeKey& k, int d) {
    const int s = kDepth - d;
    return (static_cast<uint64_t>(k[0] >> s) << 32) | (static_cast<uint64_t>(k[1] >> s) << 16) |
           static_cast<uint64_t>(k[2] >> s);
  }

  /// The leaf of `key`, created (or expanded from a pruned node) as needed, descending from the
  /// deepest node the last call shares with it; its ancestors are noted for updateInner().
  octomap::OcTreeNode* leaf(const octomap::OcTreeKey& key) {
    if (!tree.getRoot()) {
      tree.updateNode(key, 0.0f, true);  // creates the root and the path, log-odds unchanged
      path_valid = 0;
    }
    if (path[0] != tree.getRoot()) path_valid = 0;
    path[0] = tree.getRoot();
    int d = 0;
    while (d < path_valid && prefix[static_cast<std::size_t>(d + 1)] == prefixOf(key, d + 1)) ++d;
    octomap::OcTreeNode* node = path[static_cast<std::size_t>(d)];
    bool created = false;
    for (; d < kDepth; ++d) {
      const unsigned pos = octomap::computeChildIdx(key, kDepth - 1 - d);
      if (!tree.nodeChildExists(node, pos)) {
        if (!created && !tree.nodeHasChildren(node)) {
          tree.expandNode(node);  // a pruned node: its children take its value
        } else {
          tree.createNodeChild(node, pos);
          created = true;
        }
      }
      node = tree.getNodeChild(node, pos);
      path[static_cast<std::size_t>(d + 1)] = node;
      prefix[static_cast<std::size_t>(d + 1)] = prefixOf(key, d + 1);
    }
    path_valid = kDepth;
    for (int k = 0; k < kDepth; ++k) {
      auto& t = touched[static_cast<std::size_t>(k)];
      if (t.empty() || t.back() != path[static_cast<std::size_t>(k)]) {
        t.push_back(path[static_cast<std::size_t>(k)]);
      }
    }
    return node;
  }

  /// Brings the inner nodes above the changed leaves up to date, deepest first, each once.
  void updateInner() {
    for (int d = kDepth - 1; d >= 0; --d) {
      auto& t = touched[static_cast<std::size_t>(d)];
      std::sort(t.begin(), t.end());
      t.erase(std::unique(t.begin(), t.end()), t.end());
      for (octomap::OcTreeNode* n : t) {
        if (tree.nodeHasChildren(n)) n->updateOccupancyChildren();
      }
      t.clear();
    }
  }
};

ObstacleMap::ObstacleMap(const ObstacleMapOptions& options)
    : options_(options), impl_(std::make_unique<Impl>(options)) {}
ObstacleMap::~ObstacleMap() = default;
ObstacleMap::ObstacleMap(ObstacleMap&&) noexcept = default;
ObstacleMap& ObstacleMap::operator=(ObstacleMap&&) noexcept = default;

void ObstacleMap::insertFloorRays(const std::vector<FloorRay>& rays) {
  if (rays.empty()) return;
  Impl& m = *impl_;
  ++m.updates;
  int i0 = INT32_MAX, j0 = INT32_MAX, i1 = INT32_MIN, j1 = INT32_MIN;
  for (const FloorRay& r : rays) {
    for (const Eigen::Vector2d& p : {r.from_O, r.to_O}) {
      i0 = std::min(i0, m.index(p.x()));
      i1 = std::max(i1, m.index(p.x()));
      j0 = std::min(j0, m.index(p.y()));
      j1 = std::max(j1, m.index(p.y()));
    }
  }
  // Rays that leave the tree's extent (+-1.6 km at 5 cm) are dropped.
  const int lim = kKeyOffset - 2;
  if (i0 < -lim || j0 < -lim || i1 > lim || j1 > lim) {
    std::vector<FloorRay> inside;
    for (const FloorRay& r : rays) {
      bool ok = true;
      for (const Eigen::Vector2d& p : {r.from_O, r.to_O}) {
        ok = ok && std::abs(m.index(p.x())) <= lim && std::abs(m.index(p.y())) <= lim;
      }
      if (ok) inside.push_back(r);
    }
    if (inside.size() == rays.size()) return;  // (cannot happen: the bounds said otherwise)
    insertFloorRays(inside);
    return;
  }
  // One cell of padding: a traversal that rounding ends one cell off stays inside.
  --i0;
  --j0;
  ++i1;
  ++j1;
  const int w = i1 - i0 + 1, h = j1 - j0 + 1;
  m.scratch.assign(static_cast<std::size_t>(w) * h, 0);
  const auto cell = [&](int i, int j) -> uint8_t& {
    return m.scratch[static_cast<std::size_t>(j - j0) * w + (i - i0)];
  };
  constexpr uint8_t kFree = 1, kHit = 2;
  const double r = options_.resolution_m;
  for (const FloorRay& ray : rays) {
    // Amanatides-Woo traversal of the cells the segment from -> to crosses, both ends included:
    // |di| + |dj| steps, each to the neighbour whose boundary the segment meets first.
    const Eigen::Vector2d a = ray.from_O, b = ray.to_O, d = b - a;
    const int i = m.index(a.x()), j = m.index(a.y());
    const int ie = m.index(b.x()), je = m.index(b.y());
    const int si = d.x() > 0 ? 1 : (d.x() < 0 ? -1 : 0);
    const int sj = d.y() > 0 ? 1 : (d.y() < 0 ? -1 : 0);
    const double inf = std::numeric_limits<double>::infinity();
    double tx = si ? ((i + (si > 0)) * r - a.x()) / d.x() : inf;
    double ty = sj ? ((j + (sj > 0)) * r - a.y()) / d.y() : inf;
    const double dtx = si ? r / std::abs(d.x()) : inf, dty = sj ? r / std::abs(d.y()) : inf;
    uint8_t* p = &cell(i, j);
    const std::ptrdiff_t step_i = si, step_j = static_cast<std::ptrdiff_t>(sj) * w;
    const int n = std::abs(ie - i) + std::abs(je - j);
    *p |= kFree;
    for (int k = 0; k < n; ++k) {
      if (tx < ty) {
        p += step_i;
        tx += dtx;
      } else {
        p += step_j;
        ty += dty;
      }
      *p |= kFree;
    }
    if (ray.hit) cell(ie, je) |= kHit;
  }
  const float hit = m.tree.getProbHitLog(), miss = m.tree.getProbMissLog();
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) {
      const uint8_t s = cell(i, j);
      if (s == 0) continue;
      const bool occupied = (s & kHit) != 0;
      const octomap::OcTreeKey key(static_cast<uint16_t>(i + kKeyOffset),
                                   static_cast<uint16_t>(j + kKeyOffset), m.z_key);
      // As OccupancyOcTreeBase::updateNode: the log-odds update with clamping; inner nodes
      // follow below, once each.
      octomap::OcTreeNode* leaf = m.leaf(key);
      m.tree.updateNodeLogOdds(leaf, occupied ? hit : miss);
      // The index of occupied cells (what avoidance asks for every cycle) follows the leaf.
      const uint32_t packed = (static_cast<uint32_t>(key[0]) << 16) | key[1];
      if (m.tree.isNodeOccupied(leaf)) {
        const auto [it, added] =
            m.occupied_keys.try_emplace(packed, Impl::Occupied{0.0f, m.updates});
        it->second.log_odds = leaf->getLogOdds();
      } else {
        m.occupied_keys.erase(packed);
      }
    }
  }
  m.updateInner();
  for (const FloorRay& ray : rays) {
    if (ray.hit) {
      m.cloud.push_back(
          pcl::PointXYZ(static_cast<float>(ray.to_O.x()), static_cast<float>(ray.to_O.y()), 0.0f));
    }
  }
  if (m.cloud.size() >= 1024 && m.cloud.size() >= 2 * m.cloud_filtered_size) {
    // Bounded: one point per voxel (their centroid) once the cloud has doubled.
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    const auto leaf = static_cast<float>(options_.cloud_voxel_m);
    grid.setLeafSize(leaf, leaf, leaf);
    auto in = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>(std::move(m.cloud));
    grid.setInputCloud(in);
    pcl::PointCloud<pcl::PointXYZ> out;
    grid.filter(out);
    m.cloud = std::move(out);
    m.cloud_filtered_size = m.cloud.size();
  }
}

std::size_t ObstacleMap::cloudSize() const { return impl_->cloud.size(); }
std::size_t ObstacleMap::leafCount() const { return impl_->tree.getNumLeafNodes(); }

bool ObstacleMap::occupied(double x_m, double y_m) const {
  const octomap::OcTreeNode* n = impl_->tree.search(x_m, y_m, 0.5 * options_.resolution_m);
  return n != nullptr && impl_->tree.isNodeOccupied(n);
}

bool ObstacleMap::known(double x_m, double y_m) const {
  return impl_->tree.search(x_m, y_m, 0.5 * options_.resolution_m) != nullptr;
}

std::vector<Eigen::Vector2d> ObstacleMap::occupiedCells(const Eigen::Vector2d& centre_O,
                                                        double radius_m, double min_log_odds,
                                                        uint64_t min_updates) const {
  std::vector<Eigen::Vector2d> out;
  const octomap::OcTree& t = impl_->tree;
  for (const auto& [packed, cell] : impl_->occupied_keys) {
    if (cell.log_odds < min_log_odds || impl_->updates - cell.since < min_updates) continue;
    const octomap::OcTreeKey key(static_cast<uint16_t>(packed >> 16),
                                 static_cast<uint16_t>(packed & 0xffff), impl_->z_key);
    const octomap::point3d p = t.keyToCoord(key);
    const Eigen::Vector2d c(p.x(), p.y());
    if ((c - centre_O).norm() <= radius_m) out.push_back(c);
  }
  return out;
}

FootprintCheck ObstacleMap::checkFootprint(const std::vector<Eigen::Vector3d>& poses_O,
                                           const Footprint& f, double safety_m,
                                           bool distances) const {
  FootprintCheck out;
  if (!impl_->tree.getRoot()) return out;
  // FCL reads the tree through a shared pointer that does not own it (the map does).
  const std::shared_ptr<const octomap::OcTree> tree(std::shared_ptr<void>(), &impl_->tree);
  auto octree = std::make_shared<fcl::OcTreed>(tree);
  const fcl::CollisionObjectd map_obj(octree, fcl::Transform3d::Identity());
  auto box = std::make_shared<fcl::Boxd>(f.length_m, f.width_m, f.height_m);
  auto grown = std::make_shared<fcl::Boxd>(f.length_m + 2.0 * safety_m, f.width_m + 2.0 * safety_m,
                                           f.height_m);
  // Without distances, a pose whose footprint (as its circumscribed disc + the safety + half a
  // cell's diagonal) reaches no occupied cell cannot touch one: FCL is asked only about the rest.
  std::vector<Eigen::Vector2d> cells;
  double reach2 = 0.0;
  if (!distances && !poses_O.empty()) {
    Eigen::Vector2d lo(poses_O[0].x(), poses_O[0].y()), hi = lo;
    for (const auto& p : poses_O) {
      lo = lo.cwiseMin(p.head<2>());
      hi = hi.cwiseMax(p.head<2>());
    }
    const double reach = std::hypot(std::abs(f.center_x_m) + 0.5 * f.length_m, 0.5 * f.width_m) +
                         std::max(0.0, safety_m) + 0.75 * options_.resolution_m;
    reach2 = reach * reach;
    cells = occupiedCells(0.5 * (lo + hi), 0.5 * (hi - lo).norm() + reach);
  }
  for (std::size_t i = 0; i < poses_O.size(); ++i) {
    const Eigen::Vector3d& p = poses_O[i];
    if (!distances) {
      bool near = false;
      for (const auto& c : cells) {
        if ((c - p.head<2>()).squaredNorm() <= reach2) {
          near = true;
          break;
        }
      }
      if (!near) continue;
    }
    fcl::Transform3d X = fcl::Transform3d::Identity();
    X.linear() = Eigen::AngleAxisd(p.z(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    X.translation() = Eigen::Vector3d(p.x(), p.y(), 0.5 * f.height_m) +
                      X.linear() * Eigen::Vector3d(f.center_x_m, 0.0, 0.0);
    const fcl::CollisionObjectd robot(box, X);
    fcl::CollisionRequestd creq;
    if (!distances && safety_m > 0.0) {
      // The grown box first: where it touches nothing, the footprint touches nothing either.
      const fcl::CollisionObjectd margin(grown, X);
      fcl::CollisionResultd gres;
      fcl::collide(&margin, &map_obj, creq, gres);
      if (!gres.isCollision()) continue;
      if (out.first_too_close < 0) out.first_too_close = static_cast<int>(i);
    }
    fcl::CollisionResultd cres;
    fcl::collide(&robot, &map_obj, creq, cres);
    if (cres.isCollision()) {
      out.collision = true;
      out.first_collision = static_cast<int>(i);
      out.min_distance_m = 0.0;
      if (out.first_too_close < 0) out.first_too_close = static_cast<int>(i);
      return out;
    }
    if (!distances) continue;
    fcl::DistanceRequestd dreq;
    fcl::DistanceResultd dres;
    fcl::distance(&robot, &map_obj, dreq, dres);
    out.min_distance_m = std::min(out.min_distance_m, dres.min_distance);
    if (dres.min_distance < safety_m && out.first_too_close < 0) {
      out.first_too_close = static_cast<int>(i);
    }
  }
  return out;
}

float ObstacleMap::rootLogOdds() const {
  const octomap::OcTreeNode* root = impl_->tree.getRoot();
  return root ? root->getLogOdds() : 0.0f;
}

OccupancySlice ObstacleMap::slice() const {
  return sliceOfTree(impl_->tree, options_.slice_z_min_m, options_.slice_z_max_m);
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
  if (rc != 0) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw InputError(path + ": cannot write PCD file");
  }
  std::ifstream in(tmp, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  std::error_code ec;
  std::filesystem::remove(tmp, ec);
  writeFileAtomic(path, withCommentAfterFirstLine(text, "# frame_id: " + options_.frame_id + "\n"));
}

void ObstacleMap::writeBt(const std::string& path) const {
  std::ostringstream os;
  bool ok = false;
  {
    const QuietStderr quiet;
    ok = impl_->tree.writeBinaryConst(os);
  }
  if (!ok) throw InputError(path + ": cannot write OctoMap file");
  writeFileAtomic(path,
                  withCommentAfterFirstLine(os.str(), "# frame_id: " + options_.frame_id + "\n"));
}

void writeMapServer(const OccupancySlice& s, const std::string& stem, const std::string& frame_id) {
  const std::string pgm = stem + ".pgm", yaml = stem + ".yaml";
  std::string data = "P5\n" + std::to_string(s.width) + " " + std::to_string(s.height) + "\n255\n";
  data.reserve(data.size() + s.cells.size());
  for (const int8_t c : s.cells) {
    // map_server, trinary mode: 0 (black) occupied, 254 free, 205 unknown.
    data.push_back(static_cast<char>(c == 100 ? 0 : (c == 0 ? 254 : 205)));
  }
  writeFileAtomic(pgm, data);
  std::ostringstream y;
  y.precision(10);
  y << "# ROS map_server map; frame_id: " << frame_id << "\n"
    << "image: " << std::filesystem::path(pgm).filename().string() << "\n"
    << "mode: trinary\n"
    << "resolution: " << s.resolution_m << "\n"
    << "origin: [" << s.origin_x_m << ", " << s.origin_y_m << ", 0.0]\n"
    << "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  writeFileAtomic(yaml, y.str());
}

void ObstacleMap::writeSlice(const std::string& stem) const {
  writeMapServer(slice(), stem, options_.frame_id);
}

}  // namespace mmh::mapping
