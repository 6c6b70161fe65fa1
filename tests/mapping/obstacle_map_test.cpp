#include "mmh/mapping/obstacle_map.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <filesystem>
#include <fstream>

#include "mmh/common/error.hpp"

namespace mmh::mapping {
namespace {

/// A 0.3 m square of obstacle floor points at x in [2.0, 2.3], y in [-0.15, 0.15], 1 cm apart,
/// seen from a camera 1.785 m up at the origin.
ObstacleMap squareMap(std::vector<Eigen::Vector2d>* pts = nullptr) {
  std::vector<Eigen::Vector2d> p;
  for (double x = 2.0; x <= 2.3 + 1e-9; x += 0.01) {
    for (double y = -0.15; y <= 0.15 + 1e-9; y += 0.01) p.emplace_back(x, y);
  }
  ObstacleMap map;
  map.insertGroundPoints(p, {0, 0, 1.785});
  if (pts) *pts = p;
  return map;
}

TEST(ObstacleMap, EndCellsOccupiedRaysFree) {
  std::vector<Eigen::Vector2d> pts;
  const ObstacleMap map = squareMap(&pts);
  EXPECT_EQ(map.cloudSize(), pts.size());
  EXPECT_TRUE(map.occupied({2.12, 0.02, 0.05}));
  EXPECT_FALSE(map.occupied({1.0, 0.0, 0.05}));   // never observed
  EXPECT_FALSE(map.occupied({1.85, 0.0, 0.26}));  // on the rays: free
  // The slice: occupied under the square, free under the rays, unknown elsewhere.
  const OccupancySlice s = map.slice();
  ASSERT_GT(s.width, 0);
  const auto cell = [&](double x, double y) {
    const int col = static_cast<int>(std::floor((x - s.origin_x_m) / s.resolution_m));
    const int row = static_cast<int>(std::floor((y - s.origin_y_m) / s.resolution_m));
    return s.at(col, s.height - 1 - row);
  };
  EXPECT_EQ(cell(2.12, 0.02), 100);
  EXPECT_EQ(cell(1.87, 0.01), 0);
}

TEST(ObstacleMap, DumpsReadBackByPclOctomapAndAsMapServerFiles) {
  const ObstacleMap map = squareMap();
  const auto dir = std::filesystem::temp_directory_path() / "mmh_map_test";
  std::filesystem::create_directories(dir);
  map.writePcd((dir / "cloud.pcd").string());
  map.writeBt((dir / "map.bt").string());
  map.writeSlice((dir / "slice").string());

  pcl::PointCloud<pcl::PointXYZ> cloud;
  ASSERT_EQ(pcl::io::loadPCDFile((dir / "cloud.pcd").string(), cloud), 0);
  EXPECT_EQ(cloud.size(), map.cloudSize());
  EXPECT_NEAR(cloud[0].x, 2.0, 1e-6);
  EXPECT_NEAR(cloud[0].z, 0.05, 1e-6);

  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary((dir / "map.bt").string()));
  EXPECT_DOUBLE_EQ(tree.getResolution(), 0.05);
  const auto* n = tree.search(2.12, 0.02, 0.05);
  ASSERT_NE(n, nullptr);
  EXPECT_TRUE(tree.isNodeOccupied(n));

  std::ifstream pgm(dir / "slice.pgm", std::ios::binary);
  std::string magic;
  int w = 0, h = 0, maxval = 0;
  pgm >> magic >> w >> h >> maxval;
  pgm.get();
  EXPECT_EQ(magic, "P5");
  const OccupancySlice s = map.slice();
  EXPECT_EQ(w, s.width);
  EXPECT_EQ(h, s.height);
  std::vector<char> px(static_cast<std::size_t>(w) * h);
  pgm.read(px.data(), static_cast<std::streamsize>(px.size()));
  ASSERT_TRUE(pgm);
  int black = 0;
  for (std::size_t i = 0; i < px.size(); ++i) {
    black += px[i] == 0;
    EXPECT_EQ(px[i] == 0, s.cells[i] == 100);
  }
  // The 0.3 m square covers 6 x 6 to 7 x 7 cells of 5 cm.
  EXPECT_GE(black, 36);
  EXPECT_LE(black, 49);
  std::ifstream yaml(dir / "slice.yaml");
  const std::string text((std::istreambuf_iterator<char>(yaml)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("image: slice.pgm"), std::string::npos);
  EXPECT_NE(text.find("resolution: 0.05"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(ObstacleMap, UnwritableFolderIsAnInputError) {
  const ObstacleMap map = squareMap();
  EXPECT_THROW(map.writePcd("/nonexistent/dir/cloud.pcd"), InputError);
  EXPECT_THROW(map.writeBt("/nonexistent/dir/map.bt"), InputError);
}

}  // namespace
}  // namespace mmh::mapping
