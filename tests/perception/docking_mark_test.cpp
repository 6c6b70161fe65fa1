#include "mmh/perception/docking_mark.hpp"

#include <gtest/gtest.h>

#include "mmh/sim/renderer.hpp"
#include "scene_helpers.hpp"

namespace mmh::perception {
namespace {

/// The look-down view of the docking stage: 1.40 m above the mark's designated place, optical
/// axis down, image x along x_B, zoomed in 4x; the robot at the world's origin (B = W).
struct LookDownRig {
  CameraIntrinsics k;
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
  DockingMarkOptions options;
  LookDownRig() {
    k = loadCameraFile(std::string(MMH_CONFIG_DIR) + "/camera.yaml").atZoom(4.0);
    X_BC.translation() = Eigen::Vector3d(0.15, -0.50, 1.40);
    X_BC.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
    options.band =
        loadPerceptionFile(std::string(MMH_CONFIG_DIR) + "/perception.yaml").landmarks.band;
  }
};

sim::FloorMark dockingMark(const Pose2& X_WD) {
  sim::FloorMark m;
  m.shape = sim::FloorMark::Shape::kStrip;
  m.docking = true;
  m.X_WK = X_WD;
  m.length_m = 0.16;
  m.width_m = 0.10;
  return m;
}

cv::Mat render(const sim::World& w, const LookDownRig& rig, double noise, uint64_t seed) {
  sim::RenderEffects fx;
  // Edges anti-aliased with 4 x 4 subsamples: a sensor integrates light over the pixel; 2 x 2
  // quantises an edge to half a pixel, which alone turns the axis by up to ~0.1 deg.
  fx.supersampling = 4;
  fx.vignetting = 0.15;
  sim::Renderer r(w, fx);
  sim::RenderRequest req;
  req.X_WC = rig.X_BC;
  req.k = rig.k;
  req.noise_sigma = noise;
  req.seed = seed;
  cv::Mat bgr;
  r.render(req, bgr);
  return bgr;
}

TEST(DockingMark, PoseOnRenderedLookDownImagesWithinAMillimetreAndATenthOfADegree) {
  // The mark placed off its designated spot and turned, as a base that has stopped a few cm and
  // degrees off leaves it; measured through the exact ground projection of the true camera pose.
  const LookDownRig rig;
  const GroundProjector projector(rig.k, rig.X_BC);
  DockingMarkDetector det(rig.options);
  const double cases[][3] = {{0.0, 0.0, 0.0},    {0.012, -0.004, 0.3},  {-0.02, 0.01, -1.0},
                             {0.03, 0.015, 2.5}, {-0.035, -0.02, -4.0}, {0.005, 0.002, 0.07},
                             {0.0, 0.0, -0.12},  {0.02, -0.01, 8.0}};
  int i = 0;
  for (const auto& c : cases) {
    sim::World w;
    const Pose2 X_WD{0.15 + c[0], -0.50 + c[1], deg2rad(c[2])};
    w.marks.push_back(dockingMark(X_WD));
    const cv::Mat bgr = render(w, rig, 2.0, 7 + i++);
    const DockingMarkMeasurement m = det.measure(bgr, projector);
    ASSERT_TRUE(m.found) << "case " << i;
    EXPECT_NEAR(m.p_BD.x(), X_WD.x, 1e-3) << "case " << i;
    EXPECT_NEAR(m.p_BD.y(), X_WD.y, 1e-3) << "case " << i;
    EXPECT_NEAR(rad2deg(m.yaw_B_rad), c[2], 0.1) << "case " << i;
    EXPECT_NEAR(m.length_m, 0.16, 0.01);
    EXPECT_NEAR(m.width_m, 0.10, 0.01);
  }
}

TEST(DockingMark, SmallTurnsAreMeasuredAtTheirSize) {
  // Fine alignment turns the base by tenths of a degree and measures again: the measured change
  // must be the turn itself (a binary outline moves in whole-pixel steps and gets this wrong).
  const LookDownRig rig;
  const GroundProjector projector(rig.k, rig.X_BC);
  DockingMarkDetector det(rig.options);
  double previous = 0.0;
  for (int j = 0; j <= 6; ++j) {
    const double yaw_deg = -0.15 + 0.05 * j;
    sim::World w;
    w.marks.push_back(dockingMark({0.16, -0.505, deg2rad(yaw_deg)}));
    const DockingMarkMeasurement m = det.measure(render(w, rig, 2.0, 40 + j), projector);
    ASSERT_TRUE(m.found);
    EXPECT_NEAR(rad2deg(m.yaw_B_rad), yaw_deg, 0.03) << yaw_deg;
    if (j > 0) {
      EXPECT_NEAR(rad2deg(m.yaw_B_rad) - previous, 0.05, 0.04) << yaw_deg;
    }
    previous = rad2deg(m.yaw_B_rad);
  }
}

TEST(DockingMark, MarkCutByTheBorderIsNotMeasuredButReported) {
  const LookDownRig rig;
  const GroundProjector projector(rig.k, rig.X_BC);
  DockingMarkDetector det(rig.options);
  sim::World w;
  w.marks.push_back(dockingMark({0.15 + 0.12, -0.50, 0.0}));  // half out of the view
  const DockingMarkMeasurement m = det.measure(render(w, rig, 2.0, 3), projector);
  EXPECT_FALSE(m.found);
  EXPECT_TRUE(m.touches_border);
}

TEST(DockingMark, AStripMarkIsNotTheDockingMark) {
  const LookDownRig rig;
  const GroundProjector projector(rig.k, rig.X_BC);
  DockingMarkDetector det(rig.options);
  sim::World w;
  sim::FloorMark s = test::strip(0.15, -0.50, 0.0);
  s.length_m = 0.20;  // fits in the view: the size rejects it (5 cm wide, not 10)
  w.marks.push_back(s);
  const DockingMarkMeasurement m = det.measure(render(w, rig, 2.0, 5), projector);
  EXPECT_FALSE(m.found);
}

}  // namespace
}  // namespace mmh::perception
