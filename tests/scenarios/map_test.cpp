// The obstacle map after a run past obstacles, judged by the simulator's ground truth: the solids'
// footprints (in W), placed into the map's frame O as the robot's odometry placed them where it
// saw them (the odometry drifts: the plant's wheels are not the nominal ones).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

#include "mmh/mapping/obstacle_map.hpp"
#include "mmh/scenario/run.hpp"
#include "mmh/scenario/scenario.hpp"

namespace mmh::sim {
namespace {

/// Distance from p to the footprint of s (0 inside), floor plane, W.
double toFootprint(const Solid& s, const Eigen::Vector2d& p_W) {
  const Eigen::Vector2d q = s.X_WS.inverse().apply(p_W);
  if (s.shape == Solid::Shape::kCylinder) return std::max(0.0, q.norm() - s.radius_m);
  const double dx = std::abs(q.x()) - 0.5 * s.size_m.x(), dy = std::abs(q.y()) - 0.5 * s.size_m.y();
  return std::hypot(std::max(dx, 0.0), std::max(dy, 0.0));
}

/// Points every 1 cm along the footprint's outline whose outward normal faces the path (y = 0):
/// the side the camera saw.
std::vector<Eigen::Vector2d> seenOutline(const Solid& s) {
  std::vector<Eigen::Vector2d> out;
  const auto keep = [&](const Eigen::Vector2d& p, const Eigen::Vector2d& n) {
    if (n.dot(Eigen::Vector2d(p.x(), 0.0) - p) > 0.3 * std::abs(p.y())) out.push_back(p);
  };
  if (s.shape == Solid::Shape::kCylinder) {
    for (int k = 0; k < 628; ++k) {
      const double a = k / 100.0;
      const Eigen::Vector2d n(std::cos(a), std::sin(a));
      keep(Eigen::Vector2d(s.X_WS.x, s.X_WS.y) + s.radius_m * n, n);
    }
    return out;
  }
  const double hx = 0.5 * s.size_m.x(), hy = 0.5 * s.size_m.y();
  const Eigen::Vector2d c[4] = {{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}};
  for (int e = 0; e < 4; ++e) {
    const Eigen::Vector2d a = c[e], b = c[(e + 1) % 4];
    const Eigen::Vector2d n_local = Eigen::Vector2d((b - a).y(), -(b - a).x()).normalized();
    const Eigen::Vector2d n = Eigen::Rotation2Dd(s.X_WS.yaw) * n_local;
    const int steps = static_cast<int>((b - a).norm() / 0.01);
    for (int k = 0; k <= steps; ++k) keep(s.X_WS.apply(a + (b - a) * k / steps), n);
  }
  return out;
}

/// Where odometry's frame O lay in W while the robot was `before_m` short of x (along the runs'
/// x axis, in W or in O): the true pose times the odometry pose's inverse at that sample. A map
/// in O is right where it agrees with the world through this local frame.
class LocalOdometryFrame {
 public:
  explicit LocalOdometryFrame(const RunResult& r) {
    const Pose2 X_OW0 = r.X_WO.inverse();
    for (const RunSample& s : r.samples) {
      const Pose2 X_OB = X_OW0 * s.X_WB_est;
      x_W_.push_back(s.X_WB_true.x);
      x_O_.push_back(X_OB.x);
      X_WO_.push_back(s.X_WB_true * X_OB.inverse());
    }
  }
  Pose2 atW(double x, double before_m) const { return nearest(x_W_, x - before_m); }
  Pose2 atO(double x, double before_m) const { return nearest(x_O_, x - before_m); }

 private:
  Pose2 nearest(const std::vector<double>& xs, double x) const {
    std::size_t best = 0;
    for (std::size_t i = 1; i < xs.size(); ++i) {
      if (std::abs(xs[i] - x) < std::abs(xs[best] - x)) best = i;
    }
    return X_WO_[best];
  }
  std::vector<double> x_W_, x_O_;
  std::vector<Pose2> X_WO_;
};

/// The camera sees the floor from about this far behind it.
constexpr double kSeenFromM = 1.2;

class ObstacleMapInRun : public ::testing::TestWithParam<std::string> {};

TEST_P(ObstacleMapInRun, FootOutlinesOccupiedAndSeenFloorFree) {
  const Scenario sc =
      loadScenario(std::string(MMH_CONFIG_DIR) + "/scenarios/" + GetParam() + ".yaml");
  mapping::OccupancySlice s;
  RunOptions o;
  o.on_finish = [&](const mission::RobotLoop& loop) { s = loop.map().slice(); };
  const RunResult r = runScenario(sc, o);
  ASSERT_TRUE(r.success) << r.outcome;
  EXPECT_EQ(r.collisions, 0);
  ASSERT_GT(s.width, 0);
  const LocalOdometryFrame local(r);
  const double res = s.resolution_m;
  // An occupied cell within one cell of p (W).
  const auto occupiedNear = [&](const Eigen::Vector2d& p_W) {
    const Eigen::Vector2d p = local.atW(p_W.x(), kSeenFromM).inverse().apply(p_W);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        if (s.atPoint(p.x() + dx * res, p.y() + dy * res) == 100) return true;
      }
    }
    return false;
  };
  for (const Solid& so : sc.world.solids) {
    if (so.is_station) continue;
    const auto outline = seenOutline(so);
    ASSERT_FALSE(outline.empty()) << so.name;
    int hit = 0;
    for (const auto& p : outline) hit += occupiedNear(p);
    const double share = static_cast<double>(hit) / static_cast<double>(outline.size());
    std::printf("%s: %.1f%% of the seen outline occupied (%zu points)\n", so.name.c_str(),
                100 * share, outline.size());
    // 0.85: under obstacles_light's 110% light, the white bin's shaded sides take the floor's
    // grey on about a tenth of its outline (an appearance-based limit, not a mapping one).
    EXPECT_GE(share, 0.85) << so.name;
  }
  // Every cell: occupied ones lie at a solid (contact shadows and the 5 cm cells allow 15 cm);
  // the lane the robot drove (|y| <= 0.3 m, 1 to 7 m) was seen and is free.
  long occ = 0, occ_far = 0, occ_far_open = 0, lane = 0, lane_free = 0;
  for (int row = 0; row < s.height; ++row) {
    for (int col = 0; col < s.width; ++col) {
      const Eigen::Vector2d c_O(s.origin_x_m + (col + 0.5) * res,
                                s.origin_y_m + (s.height - 1 - row + 0.5) * res);
      const Eigen::Vector2d c_W = local.atO(c_O.x(), kSeenFromM).apply(c_O);
      double d = 1e9;
      const Solid* nearest = nullptr;
      for (const Solid& so : sc.world.solids) {
        const double ds = toFootprint(so, c_W);
        if (ds < d) {
          d = ds;
          nearest = &so;
        }
      }
      const int8_t v = s.at(col, row);
      if (v == 100) {
        ++occ;
        occ_far += d > 0.15;
        // Behind a solid as the lane sees it (farther from the path than the solid, within
        // 45 cm of it): a face of floor grey puts the first obstacle run on the top's edge.
        const bool behind = nearest && d <= 0.45 && std::abs(c_W.y()) > std::abs(nearest->X_WS.y);
        occ_far_open += d > 0.15 && !behind;
      }
      if (std::abs(c_W.y()) <= 0.3 && c_W.x() >= 1.0 && c_W.x() <= 7.0) {
        ++lane;
        lane_free += v == 0;
      }
    }
  }
  std::printf(
      "occupied cells %ld, %ld farther than 15 cm from a solid (%ld not behind one); lane %ld "
      "cells, %ld free\n",
      occ, occ_far, occ_far_open, lane, lane_free);
  // Phantoms that would close open floor are the ones that matter: at most 2%. Those behind a
  // solid come from faces the floor model takes for floor (obstacles_light's white bin in dim
  // light: its side is floor grey, its top's edge becomes the foot, up to 30 cm behind it).
  EXPECT_LE(static_cast<double>(occ_far_open), 0.02 * static_cast<double>(occ));
  EXPECT_LE(static_cast<double>(occ_far), 0.08 * static_cast<double>(occ));
  EXPECT_GE(static_cast<double>(lane_free), 0.99 * static_cast<double>(lane));
}

// obstacles_light: the same run while the hall's light fails and comes back.
INSTANTIATE_TEST_SUITE_P(Scenarios, ObstacleMapInRun,
                         ::testing::Values("obstacles_beside", "obstacles_light"));

}  // namespace
}  // namespace mmh::sim
