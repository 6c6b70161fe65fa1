#include "mmh/mapping/obstacle_map.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "mmh/common/error.hpp"
#include "mmh/common/geometry.hpp"
#include "mmh/mapping/map_file.hpp"

namespace mmh::mapping {
namespace {

namespace fs = std::filesystem;

fs::path tempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// A fan of 200 rays from (x, y), spanning +-25 deg about `heading`, from 0.3 m to 2 m ahead; the
/// rays whose end falls in the box [bx0, bx1] x [by0, by1] stop at its near side and hit.
std::vector<FloorRay> fan(double x, double y, double heading, double bx0, double bx1, double by0,
                          double by1) {
  std::vector<FloorRay> rays;
  for (int k = 0; k < 200; ++k) {
    const double a = heading + (-25.0 + 50.0 * k / 199.0) * 3.14159265358979 / 180.0;
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    FloorRay r;
    r.from_O = Eigen::Vector2d(x, y) + 0.3 * d;
    r.to_O = Eigen::Vector2d(x, y) + 2.0 * d;
    // March to the first point inside the box.
    for (double t = 0.3; t <= 2.0; t += 0.002) {
      const Eigen::Vector2d p = Eigen::Vector2d(x, y) + t * d;
      if (p.x() >= bx0 && p.x() <= bx1 && p.y() >= by0 && p.y() <= by1) {
        r.to_O = p;
        r.hit = true;
        break;
      }
    }
    rays.push_back(r);
  }
  return rays;
}

TEST(ObstacleMap, FeetOccupiedFloorFreeBeyondUnknown) {
  ObstacleMap map;
  map.insertFloorRays(fan(0, 0, 0, 1.5, 1.8, -0.2, 0.2));
  EXPECT_TRUE(map.occupied(1.51, 0.0));  // the box's near side
  EXPECT_FALSE(map.occupied(1.0, 0.0));  // floor seen before it
  EXPECT_TRUE(map.known(1.0, 0.0));
  EXPECT_FALSE(map.known(1.7, 0.0));  // behind the foot: unknown
  EXPECT_TRUE(map.known(1.9, 0.5));   // beside the box the floor is seen to 2 m
  EXPECT_FALSE(map.known(0.1, 0.0));  // before the near edge of the view
  EXPECT_GT(map.cloudSize(), 0u);
  // Inner nodes are up to date: the root holds the maximum, an occupied child.
  EXPECT_GT(map.rootLogOdds(), 0.0f);
  const OccupancySlice s = map.slice();
  EXPECT_EQ(s.atPoint(1.51, 0.0), 100);
  EXPECT_EQ(s.atPoint(1.0, 0.0), 0);
  EXPECT_EQ(s.atPoint(1.7, 0.0), -1);
}

TEST(ObstacleMap, ObstacleThatLeavesIsClearedByFreeFloor) {
  ObstacleMap map;
  map.insertFloorRays(fan(0, 0, 0, 1.5, 1.8, -0.2, 0.2));
  for (int i = 0; i < 6; ++i) map.insertFloorRays(fan(0, 0, 0, 9, 9, 9, 9));  // the box is gone
  EXPECT_FALSE(map.occupied(1.51, 0.0));
  EXPECT_TRUE(map.known(1.51, 0.0));
  EXPECT_LT(map.rootLogOdds(), 0.0f);
}

// Brute force: every cell of the grid against every ray with a segment-box clip, log-odds summed
// in float with OctoMap's clamping, cell by cell.
struct BruteForce {
  double res;
  std::map<std::pair<int, int>, float> L;
  float hit, miss, lo, hi;
  explicit BruteForce(const ObstacleMapOptions& o)
      : res(o.resolution_m),
        hit(static_cast<float>(std::log(o.prob_hit / (1 - o.prob_hit)))),
        miss(static_cast<float>(std::log(o.prob_miss / (1 - o.prob_miss)))),
        lo(static_cast<float>(std::log(o.clamp_min / (1 - o.clamp_min)))),
        hi(static_cast<float>(std::log(o.clamp_max / (1 - o.clamp_max)))) {}
  static bool crosses(const FloorRay& r, double x0, double y0, double x1, double y1) {
    double t0 = 0, t1 = 1;
    const Eigen::Vector2d d = r.to_O - r.from_O;
    const double p[4] = {-d.x(), d.x(), -d.y(), d.y()};
    const double q[4] = {r.from_O.x() - x0, x1 - r.from_O.x(), r.from_O.y() - y0,
                         y1 - r.from_O.y()};
    for (int k = 0; k < 4; ++k) {
      if (p[k] == 0) {
        if (q[k] < 0) return false;
        continue;
      }
      const double t = q[k] / p[k];
      if (p[k] < 0) {
        t0 = std::max(t0, t);
      } else {
        t1 = std::min(t1, t);
      }
      if (t0 > t1) return false;
    }
    return true;
  }
  void insert(const std::vector<FloorRay>& rays) {
    int i0 = INT32_MAX, i1 = INT32_MIN, j0 = INT32_MAX, j1 = INT32_MIN;
    for (const auto& r : rays) {
      for (const auto& p : {r.from_O, r.to_O}) {
        i0 = std::min(i0, static_cast<int>(std::floor(p.x() / res)));
        i1 = std::max(i1, static_cast<int>(std::floor(p.x() / res)));
        j0 = std::min(j0, static_cast<int>(std::floor(p.y() / res)));
        j1 = std::max(j1, static_cast<int>(std::floor(p.y() / res)));
      }
    }
    for (int i = i0; i <= i1; ++i) {
      for (int j = j0; j <= j1; ++j) {
        bool occ = false, seen = false;
        for (const auto& r : rays) {
          if (r.hit && static_cast<int>(std::floor(r.to_O.x() / res)) == i &&
              static_cast<int>(std::floor(r.to_O.y() / res)) == j) {
            occ = true;
          }
          seen = seen || crosses(r, i * res, j * res, (i + 1) * res, (j + 1) * res);
        }
        if (!occ && !seen) continue;
        auto it = L.find({i, j});
        float v = it == L.end() ? 0.0f : it->second;
        v = std::clamp(v + (occ ? hit : miss), lo, hi);
        L[{i, j}] = v;
      }
    }
  }
};

TEST(ObstacleMap, SliceEqualsBruteForceRasterisationOfTheSameRays) {
  ObstacleMapOptions o;
  ObstacleMap map(o);
  BruteForce bf(o);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> jitter(-0.01, 0.01);
  for (int f = 0; f < 12; ++f) {
    // The robot drives past a box and a pillar, turning slightly.
    const double x = 0.15 * f + jitter(rng), y = 0.02 * f + jitter(rng), h = 0.03 * f;
    auto rays = fan(x, y, h, 1.4, 1.7, 0.3, 0.6);
    const auto more = fan(x, y, h, 2.0, 2.2, -0.5, -0.2);
    for (std::size_t k = 0; k < rays.size(); ++k) {
      if (!rays[k].hit && more[k].hit) rays[k] = more[k];
    }
    map.insertFloorRays(rays);
    bf.insert(rays);
  }
  const OccupancySlice s = map.slice();
  long compared = 0, differ = 0;
  for (const auto& [ij, v] : bf.L) {
    const double cx = (ij.first + 0.5) * o.resolution_m, cy = (ij.second + 0.5) * o.resolution_m;
    const int8_t want = v >= 0.0f ? 100 : 0;
    ++compared;
    differ += s.atPoint(cx, cy) != want;
  }
  const CellCounts c = countCells(s);
  EXPECT_EQ(c.occupied + c.free, static_cast<long>(bf.L.size()));
  EXPECT_GT(c.occupied, 10);
  EXPECT_GT(compared, 500);
  EXPECT_EQ(differ, 0) << differ << " of " << compared << " cells differ";
}

TEST(ObstacleMap, FeetCloudStaysBounded) {
  ObstacleMap map;
  for (int f = 0; f < 200; ++f) map.insertFloorRays(fan(0, 0, 0, 1.5, 1.8, -0.2, 0.2));
  // 200 frames x ~100 hits on the same 0.4 m face: one point per 2 cm voxel, not 20000.
  EXPECT_LT(map.cloudSize(), 2100u);
}

TEST(ObstacleMap, DumpsOpenWithTheEcosystemsReadersAndNameTheFrame) {
  ObstacleMap map;
  map.insertFloorRays(fan(0, 0, 0, 1.5, 1.8, -0.2, 0.2));
  const fs::path dir = tempDir("mmh_map_dump_test");
  map.writeBt((dir / "map.bt").string());
  map.writePcd((dir / "map.pcd").string());
  map.writeSlice((dir / "map").string());
  const OccupancySlice s = map.slice();
  const CellCounts want = countCells(s);

  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary((dir / "map.bt").string()));
  EXPECT_DOUBLE_EQ(tree.getResolution(), 0.05);
  long occ = 0, fr = 0;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    (tree.isNodeOccupied(*it) ? occ : fr) += 1;
  }
  EXPECT_EQ(occ, want.occupied);
  EXPECT_EQ(fr, want.free);

  pcl::PointCloud<pcl::PointXYZ> cloud;
  ASSERT_EQ(pcl::io::loadPCDFile((dir / "map.pcd").string(), cloud), 0);
  EXPECT_EQ(cloud.size(), map.cloudSize());

  const YAML::Node y = YAML::LoadFile((dir / "map.yaml").string());
  for (const char* k :
       {"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh"}) {
    EXPECT_TRUE(y[k]) << k;
  }
  EXPECT_EQ(y["image"].as<std::string>(), "map.pgm");
  EXPECT_DOUBLE_EQ(y["resolution"].as<double>(), 0.05);

  for (const char* f : {"map.bt", "map.pcd", "map.yaml"}) {
    const MapFile m = readMapFile((dir / f).string());
    EXPECT_EQ(m.frame_id, "odom") << f;
  }
  const MapFile bt = readMapFile((dir / "map.bt").string());
  const MapFile ms = readMapFile((dir / "map.pgm").string());
  for (const MapFile* m : {&bt, &ms}) {
    const CellCounts c = countCells(m->grid);
    EXPECT_EQ(c.occupied, want.occupied) << m->format;
    EXPECT_EQ(c.free, want.free) << m->format;
    EXPECT_EQ(m->grid.width, s.width) << m->format;
    EXPECT_NEAR(m->grid.origin_x_m, s.origin_x_m, 1e-9) << m->format;
  }
  EXPECT_EQ(readMapFile((dir / "map.pcd").string()).points, cloud.size());
  fs::remove_all(dir);
}

TEST(ObstacleMap, SliceKeepsPrunedNodesThatReachIntoTheBand) {
  // A stock OcTree with one free 8x8x8-leaf block whose pruned node is centred at z = 0.2 m: with
  // a band of [0, 0.1] its centre lies above the band, yet it covers the band.
  const fs::path dir = tempDir("mmh_map_prune_test");
  octomap::OcTree tree(0.05);
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 8; ++j) {
      for (int k = 0; k < 8; ++k)
        tree.updateNode(0.025 + 0.05 * i, 0.025 + 0.05 * j, 0.025 + 0.05 * k, false);
    }
  }
  tree.prune();
  ASSERT_LT(tree.getNumLeafNodes(), 512u);
  ASSERT_TRUE(tree.writeBinary((dir / "pruned.bt").string()));
  MapReadOptions band;
  band.z_min_m = 0.0;
  band.z_max_m = 0.1;
  const MapFile m = readMapFile((dir / "pruned.bt").string(), band);
  const CellCounts c = countCells(m.grid);
  EXPECT_EQ(c.free, 64);
  EXPECT_EQ(c.unknown, 0);
  fs::remove_all(dir);
}

void expectRefused(const std::string& path, const std::string& words) {
  try {
    readMapFile(path);
    ADD_FAILURE() << path << " accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(MapFile, TruncatedCorruptAndWrongFormatFilesAreRefused) {
  ObstacleMap map;
  map.insertFloorRays(fan(0, 0, 0, 1.5, 1.8, -0.2, 0.2));
  const fs::path dir = tempDir("mmh_map_bad_test");
  map.writeBt((dir / "map.bt").string());
  map.writePcd((dir / "map.pcd").string());
  map.writeSlice((dir / "map").string());
  const std::string bt = slurp(dir / "map.bt"), pcd = slurp(dir / "map.pcd"),
                    pgm = slurp(dir / "map.pgm");
  // Every truncation of the .bt is refused, none crashes.
  for (std::size_t n = 0; n < bt.size(); n += std::max<std::size_t>(1, bt.size() / 97)) {
    const std::string p = (dir / ("cut" + std::to_string(n) + ".bt")).string();
    std::ofstream(p, std::ios::binary) << bt.substr(0, n);
    EXPECT_THROW(readMapFile(p), InputError) << n;
  }
  {
    std::string bad = bt;
    bad[bad.size() - 3] = '\xff';  // an inner node where the tree has none left
    const std::string p = (dir / "flip.bt").string();
    std::ofstream(p, std::ios::binary) << bad;
    expectRefused(p, "OctoMap data");
  }
  const std::string cut_pcd = (dir / "cut.pcd").string();
  std::ofstream(cut_pcd, std::ios::binary) << pcd.substr(0, pcd.size() - 7);
  expectRefused(cut_pcd, "PCD");
  const std::string junk = (dir / "junk.pcd").string();
  std::ofstream(junk, std::ios::binary) << "hello";
  expectRefused(junk, "not a PCD");
  // One point 2e47 m away (found by fuzz_map): its cell index does not fit an int, and the origin
  // rounded away from it by more than the cloud's span.
  const std::string far_pcd = (dir / "far.pcd").string();
  std::ofstream(far_pcd) << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                            "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n"
                            "2.2836e+37 1.0 0\n2.2836e+37 1.0 0\n";
  expectRefused(far_pcd, "1e9 cells away");
  // A tree whose two leaves lie 3.2 km apart at 5 cm (found by fuzz_map: a 65536 x 65536 slice
  // asked for 4 GB) is refused by its slice's size; OctoMap's own writer made the file.
  {
    octomap::OcTree far_tree(0.05);
    far_tree.updateNode(octomap::point3d(-1600.0f, 0.0f, 0.025f), true);
    far_tree.updateNode(octomap::point3d(1600.0f, 0.0f, 0.025f), true);
    far_tree.updateNode(octomap::point3d(0.0f, 1600.0f, 0.025f), true);
    const std::string far_bt = (dir / "far.bt").string();
    ASSERT_TRUE(far_tree.writeBinary(far_bt));
    expectRefused(far_bt, "too large to slice");
  }
  // A query far off a grid's edge, or not finite, is outside it rather than an int overflow.
  OccupancySlice slice = map.slice();
  EXPECT_EQ(slice.atPoint(1e300, 0.0), -1);
  EXPECT_EQ(slice.atPoint(0.0, -1e300), -1);
  EXPECT_EQ(slice.atPoint(std::nan(""), 0.0), -1);
  std::ofstream((dir / "map.pgm").string(), std::ios::binary) << pgm.substr(0, pgm.size() / 2);
  EXPECT_THROW(readMapFile((dir / "map.yaml").string()), InputError);
  expectRefused((dir / "map.pgm").string(), "truncated PGM");
  const std::string txt = (dir / "map.txt").string();
  std::ofstream(txt) << "x";
  expectRefused(txt, "unknown map format");
  expectRefused((dir / "missing.bt").string(), "no such map file");
  const std::string notbt = (dir / "png.bt").string();
  std::ofstream(notbt) << "\x89PNG....";
  expectRefused(notbt, "not an OctoMap");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mmh::mapping

namespace mmh::mapping {
namespace {

/// A map whose floor was seen free over x in [0, 3], |y| <= 1, with feet at `feet`.
ObstacleMap seenMap(const std::vector<Eigen::Vector2d>& feet) {
  ObstacleMap m;
  std::vector<FloorRay> rays;
  for (double y = -1.0; y <= 1.0; y += 0.02) rays.push_back({{0.0, y}, {3.0, y}, false});
  for (const auto& f : feet) rays.push_back({{f.x() - 0.3, f.y()}, f, true});
  m.insertFloorRays(rays);
  m.insertFloorRays(rays);
  return m;
}

TEST(FootprintCheck, FclDistanceToAnOccupiedCellMatchesHandGeometry) {
  // One foot in the cell [2.00, 2.05] x [0.00, 0.05]; the 0.8 x 0.6 box centred on B.
  const ObstacleMap m = seenMap({{2.02, 0.02}});
  Footprint f;
  const FootprintCheck a = m.checkFootprint({{0.0, 0.0, 0.0}}, f, 0.05);
  EXPECT_FALSE(a.collision);
  EXPECT_NEAR(a.min_distance_m, 2.0 - 0.4, 2e-3);  // front edge at 0.4 m
  // Turned 90 deg: the box's side (0.3 m) faces the cell, which lies 2 m along its length.
  const FootprintCheck b = m.checkFootprint({{2.025, -1.0, kPi / 2}}, f, 0.05);
  EXPECT_NEAR(b.min_distance_m, 1.0 - 0.4, 2e-3);
  // Overlapping: in collision, and the first such pose reported.
  const FootprintCheck c =
      m.checkFootprint({{0.0, 0.0, 0.0}, {1.7, 0.0, 0.0}, {1.8, 0.0, 0.0}}, f, 0.05);
  EXPECT_TRUE(c.collision);
  EXPECT_EQ(c.first_collision, 1);
  // Within the safety distance but not touching.
  const FootprintCheck d = m.checkFootprint({{1.57, 0.0, 0.0}}, f, 0.05);
  EXPECT_FALSE(d.collision);
  EXPECT_EQ(d.first_too_close, 0);
  EXPECT_NEAR(d.min_distance_m, 2.0 - 1.97, 2e-3);
  // Without distances (the grown box, the poses far from every cell skipped): the same verdicts.
  EXPECT_EQ(m.checkFootprint({{1.57, 0.0, 0.0}}, f, 0.05, false).first_too_close, 0);
  EXPECT_EQ(m.checkFootprint({{1.50, 0.0, 0.0}}, f, 0.05, false).first_too_close, -1);  // 10 cm
  EXPECT_EQ(m.checkFootprint({{0.0, 0.0, 0.0}, {1.7, 0.0, 0.0}, {1.8, 0.0, 0.0}}, f, 0.05, false)
                .first_collision,
            1);
  EXPECT_FALSE(m.checkFootprint({{0.0, 0.0, 0.0}}, f, 0.05, false).collision);
}

TEST(FootprintCheck, UnknownFloorIsFreeAndAnEmptyMapHasNothingToHit) {
  const ObstacleMap empty;
  EXPECT_FALSE(empty.checkFootprint({{0.0, 0.0, 0.0}}, Footprint{}, 0.05).collision);
  // A foot seen at (2, 0); far beside it, over floor never seen: free.
  const ObstacleMap m = seenMap({{2.02, 0.02}});
  const FootprintCheck c = m.checkFootprint({{1.0, 5.0, 0.0}}, Footprint{}, 0.05);
  EXPECT_FALSE(c.collision);
  EXPECT_GT(c.min_distance_m, 4.0);
}

TEST(FootprintCheck, OccupiedCellsNearAPointAreTheFeetAroundIt) {
  const ObstacleMap m = seenMap({{2.02, 0.02}, {2.52, 0.52}, {0.52, -0.48}});
  const auto near = m.occupiedCells({2.0, 0.0}, 0.8);
  ASSERT_EQ(near.size(), 2u);
  for (const auto& c : near) EXPECT_LE((c - Eigen::Vector2d(2.0, 0.0)).norm(), 0.8);
}

// What stands still against where a person walked: a foot seen in six frames in a row has been
// occupied five updates after the one it became occupied in; one seen only in the last frame, none.
TEST(FootprintCheck, OccupiedCellsCanBeAskedForThoseThatHaveStoodStill) {
  ObstacleMap m;
  std::vector<FloorRay> floor;
  for (double y = -1.0; y <= 1.0; y += 0.02) floor.push_back({{0.0, y}, {3.0, y}, false});
  std::vector<FloorRay> with_a = floor;
  with_a.push_back({{1.72, 0.02}, {2.02, 0.02}, true});
  for (int i = 0; i < 5; ++i) m.insertFloorRays(with_a);
  std::vector<FloorRay> with_both = with_a;
  with_both.push_back({{2.22, 1.32}, {2.52, 1.32}, true});  // beyond the floor seen free
  m.insertFloorRays(with_both);
  EXPECT_EQ(m.occupiedCells({2.0, 0.0}, 1.5).size(), 2u);
  const auto still = m.occupiedCells({2.0, 0.0}, 1.5, 0.0, 5);
  ASSERT_EQ(still.size(), 1u);
  EXPECT_NEAR(still[0].x(), 2.025, 1e-6);  // the cell [2.00, 2.05]
  EXPECT_NEAR(still[0].y(), 0.025, 1e-6);
  EXPECT_TRUE(m.occupiedCells({2.0, 0.0}, 1.5, 0.0, 6).empty());
}

}  // namespace
}  // namespace mmh::mapping
