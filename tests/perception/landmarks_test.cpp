#include "mmh/perception/landmarks.hpp"

#include <gtest/gtest.h>

#include "mmh/common/geometry.hpp"
#include "mmh/sim/renderer.hpp"

namespace mmh::perception {
namespace {

using sim::FloorMark;

struct Rig {
  CameraIntrinsics k;
  Eigen::Isometry3d X_BC;
  LandmarkOptions options;
  Rig() {
    k = loadCameraFile(std::string(MMH_CONFIG_DIR) + "/camera.yaml").atZoom(1.0);
    X_BC = makePose({0.3979, 0.0, 1.785}, 0, deg2rad(62), 0) * opticalInBody();
    options = loadPerceptionFile(std::string(MMH_CONFIG_DIR) + "/perception.yaml").landmarks;
  }
  /// Renders the world (B = W) and runs the detector.
  /// Different `frame` values give different sensor noise.
  std::vector<Landmark> see(const sim::World& world, uint64_t frame = 0) {
    sim::Renderer r(world);
    cv::Mat img;
    r.render(X_BC, k, 2.0, 1, frame, img);
    LandmarkDetector det(options);
    return det.detect(img, GroundProjector(k, X_BC));
  }
};

FloorMark strip(double x, double y, double yaw_deg) {
  FloorMark m;
  m.shape = FloorMark::Shape::kStrip;
  m.X_WK = {x, y, deg2rad(yaw_deg)};
  m.length_m = 0.30;
  m.width_m = 0.05;
  return m;
}

/// All four corners of the mark at least 3 px inside the image.
bool inView(const Rig& rig, const FloorMark& m) {
  const GroundProjector proj(rig.k, rig.X_BC);
  for (const double sx : {-0.5, 0.5}) {
    for (const double sy : {-0.5, 0.5}) {
      const Eigen::Vector2d c = m.X_WK.apply({sx * m.length_m, sy * m.width_m});
      const auto px = proj.pointToPixel({c.x(), c.y(), 0.0});
      if (!px || px->x < 3 || px->y < 3 || px->x > rig.k.width - 4 || px->y > rig.k.height - 4) {
        return false;
      }
    }
  }
  return true;
}

TEST(Landmarks, StripCentreWithin2cmAndOrientationWithin1Degree) {
  Rig rig;
  // Strips 0.5 to 1.8 m ahead of the camera, at several angles and lateral offsets.
  int n = 0;
  double worst_pos = 0, worst_ang = 0;
  for (double ahead = 0.5; ahead <= 1.8 + 1e-9; ahead += 0.1) {
    for (double yaw : {-60.0, -20.0, 0.0, 15.0, 45.0, 90.0}) {
      for (double lateral : {-0.25, 0.0, 0.3}) {
        const FloorMark m = strip(rig.X_BC.translation().x() + ahead, lateral, yaw);
        if (!inView(rig, m)) continue;
        sim::World w;
        w.marks.push_back(m);
        const auto lms = rig.see(w, static_cast<uint64_t>(n));
        ASSERT_EQ(lms.size(), 1u) << "ahead " << ahead << " yaw " << yaw << " lat " << lateral;
        const Landmark& lm = lms[0];
        EXPECT_EQ(lm.type, LandmarkType::kStrip);
        const double pos = (lm.p_BK - Eigen::Vector2d(m.X_WK.x, m.X_WK.y)).norm();
        double ang = std::abs(wrapAngle(lm.orientation_B_rad - m.X_WK.yaw));
        ang = std::min(ang, kPi - ang);
        EXPECT_LT(pos, 0.02) << "ahead " << ahead << " yaw " << yaw << " lat " << lateral;
        EXPECT_LT(rad2deg(ang), 1.0) << "ahead " << ahead << " yaw " << yaw << " lat " << lateral;
        worst_pos = std::max(worst_pos, pos);
        worst_ang = std::max(worst_ang, rad2deg(ang));
        ++n;
      }
    }
  }
  EXPECT_GT(n, 150);
  RecordProperty("worst_position_m", std::to_string(worst_pos));
  RecordProperty("worst_orientation_deg", std::to_string(worst_ang));
}

TEST(Landmarks, RingByRoundnessAndOneHoleStripByAspectRatio) {
  Rig rig;
  sim::World w;
  FloorMark ring;
  ring.shape = FloorMark::Shape::kRing;
  ring.X_WK = {1.6, -0.2, 0.0};
  ring.outer_radius_m = 0.12;
  ring.inner_radius_m = 0.06;
  w.marks.push_back(ring);
  w.marks.push_back(strip(1.2, 0.25, 10.0));
  // A square patch of the same orange is neither a ring nor a strip.
  FloorMark square = strip(2.0, 0.3, 0.0);
  square.length_m = square.width_m = 0.15;
  w.marks.push_back(square);
  const auto lms = rig.see(w);
  ASSERT_EQ(lms.size(), 2u);
  int rings = 0, strips = 0;
  for (const auto& lm : lms) {
    if (lm.type == LandmarkType::kRing) {
      ++rings;
      EXPECT_EQ(lm.blob.holes, 1);
      EXPECT_GT(lm.blob.roundness, 0.7);
      EXPECT_LT((lm.p_BK - Eigen::Vector2d(1.6, -0.2)).norm(), 0.02);
    } else {
      ++strips;
      EXPECT_EQ(lm.blob.holes, 0);
      EXPECT_GT(lm.blob.aspect_ratio, 2.5);
    }
  }
  EXPECT_EQ(rings, 1);
  EXPECT_EQ(strips, 1);
}

TEST(Landmarks, HsiBandHoldsFromDimToBrightLight) {
  // Hue and saturation do not change with the light's strength: the same marks are found in a hall
  // at 50% and at 130% of the configured light.
  Rig rig;
  for (const double light : {0.5, 0.75, 1.0, 1.3}) {
    sim::World w;
    w.illumination = light;
    w.marks.push_back(strip(1.4, 0.1, 20.0));
    FloorMark ring;
    ring.shape = FloorMark::Shape::kRing;
    ring.X_WK = {2.0, -0.3, 0.0};
    w.marks.push_back(ring);
    const auto lms = rig.see(w);
    ASSERT_EQ(lms.size(), 2u) << "illumination " << light;
    for (const auto& lm : lms) {
      const Eigen::Vector2d truth =
          lm.type == LandmarkType::kRing ? Eigen::Vector2d(2.0, -0.3) : Eigen::Vector2d(1.4, 0.1);
      EXPECT_LT((lm.p_BK - truth).norm(), 0.02) << "illumination " << light;
    }
  }
}

TEST(Landmarks, GreyFloorAloneGivesNothing) {
  Rig rig;
  EXPECT_TRUE(rig.see(sim::World{}).empty());
}

}  // namespace
}  // namespace mmh::perception
