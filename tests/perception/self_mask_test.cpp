// The robot's fingers in its own view: the self mask learnt from frames along a drive against the
// renderer's ground truth (kSelf), the obstacle segmentation that must not take them for an
// obstacle, and a ring cut by them measured from its visible outline.
#include "mmh/perception/self_mask.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "mmh/common/geometry.hpp"
#include "mmh/perception/landmarks.hpp"
#include "mmh/perception/obstacles.hpp"
#include "mmh/sim/renderer.hpp"
#include "scene_helpers.hpp"

namespace mmh::perception {
namespace {

/// The fingers as config/robot.yaml and robot.urdf have them: the tool point 0.15 m in front of
/// the lens on its axis (X_CG = Rz(90 deg) T(0, 0, 0.15)), closing along x_G = y_C; each finger
/// 12 x 16 x 70 mm, its inner face half the opening from G, its tip 10 mm beyond G.
std::vector<BodyBox> fingers(double opening_m,
                             const Eigen::Isometry3d& error = Eigen::Isometry3d::Identity()) {
  const Eigen::Isometry3d X_CG =
      error * makePose({0.0, 0.0, 0.15}, 0.0, 0.0, 0.5 * 3.14159265358979323846);
  std::vector<BodyBox> out;
  for (const double side : {1.0, -1.0}) {
    BodyBox b;
    b.size_m = {0.012, 0.016, 0.07};
    b.X_CB = X_CG * makePose({side * (0.5 * opening_m + 0.006), 0.0, 0.01 - 0.07}, 0, 0, 0);
    out.push_back(b);
  }
  return out;
}

std::vector<sim::Workpiece> drawn(const std::vector<BodyBox>& boxes) {
  std::vector<sim::Workpiece> out;
  for (const BodyBox& b : boxes) {
    sim::Workpiece w;
    w.X_WP = b.X_CB;
    w.size_m = b.size_m;
    w.color = w.top_color = {70, 72, 78};
    out.push_back(w);
  }
  return out;
}

/// The camera's mount 3 mm and 0.3 deg off the nominal one (no hand-eye calibration).
Eigen::Isometry3d mountError() {
  return makePose({0.003, -0.002, 0.001}, deg2rad(0.3), deg2rad(-0.2), deg2rad(0.3));
}

struct Drive {
  test::NavigationRig rig;
  sim::World world;
  std::unique_ptr<sim::Renderer> renderer;
  std::vector<sim::Workpiece> true_fingers = drawn(fingers(0.08, mountError()));
  Drive() {
    world.floor.texture_amplitude = 12.0;
    for (int i = 0; i < 12; ++i) world.marks.push_back(test::strip(0.9 + 0.45 * i, 0.0, 0.0));
    world.solids.push_back(test::box(1.7, 0.45, 20, {0.3, 0.3, 0.6}, {40, 70, 160}));
    sim::RenderEffects fx;
    fx.supersampling = 2;
    renderer = std::make_unique<sim::Renderer>(world, fx);
  }
  /// The view from the base at x along the path (B = W at x = 0), and its ground truth.
  Eigen::Isometry3d X_WC(double x) const { return makePose({x, 0, 0}, 0, 0, 0) * rig.X_BC; }
  void render(double x, uint64_t index, cv::Mat* bgr, cv::Mat* surfaces) {
    sim::RenderRequest r;
    r.X_WC = X_WC(x);
    r.k = rig.k;
    r.noise_sigma = 2.0;
    r.seed = 5;
    r.frame_index = index;
    r.p_W_pivot = {x, 0.0};
    r.attached_C = true_fingers;
    renderer->render(r, *bgr);
    renderer->surfaces(*surfaces);
  }
};

TEST(SelfMask, LearntAlongADriveItCoversTheFingersAndLittleElse) {
  Drive d;
  SelfMask mask(d.rig.pc.self_mask);
  mask.setGeometry(fingers(0.08), d.rig.k);
  ASSERT_FALSE(mask.mask().empty());
  LandmarkDetector marks(d.rig.pc.landmarks);
  ObstacleDetector obstacles(d.rig.pc.obstacles);
  cv::Mat bgr, truth;
  const GroundProjector projector(d.rig.k, d.rig.X_BC);
  for (int i = 0; i < d.rig.pc.self_mask.learn_frames; ++i) {
    d.render(0.04 * i, static_cast<uint64_t>(i), &bgr, &truth);
    obstacles.setSelfMask(mask.mask(), mask.revision());
    marks.detect(bgr, projector, &obstacles.floorModel());
    obstacles.detect(marks.filtered(), marks.markMask(2), projector);
    mask.learn(marks.filtered(), obstacles.floorModel(), marks.classes());
  }
  ASSERT_TRUE(mask.learnt());
  const cv::Mat self = truth == sim::Renderer::kSelf;
  const int n_self = cv::countNonZero(self);
  ASSERT_GT(n_self, 3000);
  // Every finger pixel is masked; what else is masked lies within the margin around them.
  cv::Mat missed, near, extra;
  cv::bitwise_and(self, ~mask.mask(), missed);
  EXPECT_LE(cv::countNonZero(missed), n_self / 500) << "of " << n_self;
  const int grow = d.rig.pc.self_mask.margin_px + 2;
  cv::dilate(self, near,
             cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * grow + 1, 2 * grow + 1)));
  cv::bitwise_and(mask.mask(), ~near, extra);
  EXPECT_LE(cv::countNonZero(extra), n_self / 100);
  // The search region it started from is several times larger: the mount error moved them.
  cv::Mat missed_nominal;
  cv::bitwise_and(self, ~mask.nominal(), missed_nominal);
  EXPECT_GT(cv::countNonZero(missed_nominal), n_self / 20);
}

TEST(SelfMask, BackAtAZoomItLearntBeforeItTakesUpThatMaskAtOnce) {
  test::NavigationRig rig;
  SelfMask mask(rig.pc.self_mask);
  mask.setGeometry(fingers(0.08), rig.k);
  // The fingers where they are: a fixed patch at the bottom centre, no floor in every frame.
  cv::Mat not_floor = cv::Mat::zeros(rig.k.height, rig.k.width, CV_8UC1);
  not_floor(cv::Rect(280, 440, 80, 40)).setTo(255);
  for (int i = 0; i < rig.pc.self_mask.learn_frames; ++i) mask.learn(not_floor);
  ASSERT_TRUE(mask.learnt());
  const cv::Mat learnt = mask.mask().clone();
  // Zoomed in, the fingers are out of view: no mask. Back at the wide end: the mask learnt there.
  CameraIntrinsics tele = rig.k;
  tele.fx *= 2.0;
  tele.fy *= 2.0;
  mask.setGeometry(fingers(0.08), tele);
  EXPECT_TRUE(mask.mask().empty());
  mask.setGeometry(fingers(0.08), rig.k);
  EXPECT_TRUE(mask.learnt());
  EXPECT_EQ(cv::countNonZero(mask.mask() != learnt), 0);
  // Another opening is learnt anew: the search region until frames come.
  mask.setGeometry(fingers(0.0), rig.k);
  EXPECT_FALSE(mask.learnt());
  EXPECT_GT(cv::countNonZero(mask.mask()), cv::countNonZero(learnt));
}

TEST(SelfMask, TheFingersAreNoObstacleAndHideTheFloorBehindThem) {
  Drive d;
  SelfMask mask(d.rig.pc.self_mask);
  mask.setGeometry(fingers(0.08), d.rig.k);
  const GroundProjector projector(d.rig.k, d.rig.X_BC);
  cv::Mat bgr, truth;
  d.render(0.0, 1, &bgr, &truth);
  const auto run = [&](bool with_mask, int* feet_on_fingers, bool* finger_is_floor) {
    LandmarkDetector marks(d.rig.pc.landmarks);
    ObstacleDetector obstacles(d.rig.pc.obstacles);
    if (with_mask) {
      obstacles.setSelfMask(mask.mask(), mask.revision());
      marks.setSelfMask(mask.touching());
    }
    marks.detect(bgr, projector);
    const auto& columns = obstacles.detect(marks.filtered(), marks.markMask(2), projector);
    const uint8_t finger_px[3] = {78, 72, 70};  // BGR, lit as the renderer shades it at most
    *finger_is_floor = obstacles.floorModel().isFloorBgr(finger_px);
    *feet_on_fingers = 0;
    for (const ColumnFoot& c : columns) {
      if (c.hasFoot() && truth.at<uint8_t>(c.foot_v, c.u) == sim::Renderer::kSelf) {
        ++*feet_on_fingers;
      }
      // A column's near floor is seen above the bottom finger, never through it.
      if (with_mask && c.has_floor) {
        EXPECT_NE(truth.at<uint8_t>(c.near_v, c.u), sim::Renderer::kSelf);
      }
    }
    return columns;
  };
  int without = 0, with = 0;
  bool floor_without = false, floor_with = true;
  run(false, &without, &floor_without);
  const auto columns = run(true, &with, &floor_with);
  // Unmasked, the bottom finger stands in the area the floor is learnt from: its colour becomes
  // floor's (and a dark obstacle of its colour would go unseen).
  EXPECT_TRUE(floor_without);
  EXPECT_FALSE(floor_with);
  EXPECT_EQ(with, 0);
  // The box beside the path still has its feet.
  int box_feet = 0;
  for (const ColumnFoot& c : columns) {
    box_feet += c.hasFoot() && truth.at<uint8_t>(c.foot_v, c.u) == sim::Renderer::kSolid;
  }
  EXPECT_GT(box_feet, 20);
}

TEST(SelfMask, ARingCutByAFingerIsMeasuredFromItsVisibleOutline) {
  // The station's largest ring where the robot stops before it: the bottom finger hides part of
  // its near side. Its centre and outer radius from a circle fitted on the floor.
  test::NavigationRig rig;
  sim::World w;
  w.floor.texture_amplitude = 10.0;
  const double x_ring = 0.3979 + 0.55, r_out = 0.22;
  w.marks.push_back(test::ring(x_ring, 0.0, r_out));
  sim::Renderer renderer(w);
  sim::RenderRequest r;
  r.X_WC = rig.X_BC;
  r.k = rig.k;
  r.noise_sigma = 2.0;
  r.p_W_pivot = {0.0, 0.0};
  r.attached_C = drawn(fingers(0.08, mountError()));
  cv::Mat bgr, truth;
  renderer.render(r, bgr);
  renderer.surfaces(truth);
  SelfMask mask(rig.pc.self_mask);
  mask.setGeometry(fingers(0.08), rig.k);
  cv::Mat not_floor = (truth != sim::Renderer::kFloor) & (truth != sim::Renderer::kMark);
  mask.learn(not_floor);
  // The finger cuts the ring's image.
  cv::Mat ring = truth == sim::Renderer::kMark, cut;
  cv::dilate(ring, ring, cv::Mat());
  cv::bitwise_and(ring, truth == sim::Renderer::kSelf, cut);
  ASSERT_GT(cv::countNonZero(cut), 50);
  const GroundProjector projector(rig.k, rig.X_BC);
  LandmarkDetector uncut(rig.pc.landmarks);
  LandmarkDetector detector(rig.pc.landmarks);
  detector.setSelfMask(mask.touching());
  const auto found = detector.detect(bgr, projector);
  for (const auto& rej : detector.rejected()) ADD_FAILURE() << "rejected: " << rej.reason;
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].type, LandmarkType::kRing);
  EXPECT_NEAR(found[0].p_BK.x(), x_ring, 0.01);
  EXPECT_NEAR(found[0].p_BK.y(), 0.0, 0.01);
  EXPECT_NEAR(found[0].outer_radius_m, r_out, 0.01);
  EXPECT_NEAR(found[0].inner_radius_m, 0.5 * r_out, 0.02);
  // A strip cut at its near end by the finger: its axis and place across from its long edges,
  // its centre half a strip's length from the far end it shows. Seen from where the curve
  // scenarios start, the first strip 1 m ahead is cut so until it leaves the view.
  for (const double x : {0.92, 0.98}) {
    for (const double yaw : {0.0, 10.0, -25.0}) {
      w.marks = {test::strip(x, 0.03, yaw)};
      sim::Renderer strips(w);
      strips.render(r, bgr);
      strips.surfaces(truth);
      cv::Mat strip = truth == sim::Renderer::kMark;
      cv::dilate(strip, strip, cv::Mat());
      cv::bitwise_and(strip, truth == sim::Renderer::kSelf, cut);
      ASSERT_GT(cv::countNonZero(cut), 10) << x << " " << yaw;
      const auto seen = detector.detect(bgr, projector);
      ASSERT_EQ(seen.size(), 1u) << x << " " << yaw;
      EXPECT_EQ(seen[0].type, LandmarkType::kStrip);
      EXPECT_NEAR(seen[0].p_BK.x(), x, 0.003) << yaw;
      EXPECT_NEAR(seen[0].p_BK.y(), 0.03, 0.003) << x << " " << yaw;
      EXPECT_NEAR(rad2deg(seen[0].orientation_B_rad), yaw, 0.5) << x;
      if (yaw < -20.0) continue;                // turned so, only its corner touches the finger
      EXPECT_LT(seen[0].length_m, 0.9 * 0.30);  // what it shows of the strip
      // Without the mask the cut outline is measured as a whole strip, short and off centre.
      const auto whole = uncut.detect(bgr, projector);
      if (!whole.empty()) {
        EXPECT_GT(std::abs(whole[0].p_BK.x() - x), 0.02);
      }
    }
  }
  // A fifth of it in view (its long edges seen along less than a third of a strip): no mark.
  w.marks = {test::strip(0.80, 0.0, 0.0)};
  sim::Renderer hidden(w);
  hidden.render(r, bgr);
  EXPECT_TRUE(detector.detect(bgr, projector).empty());
  ASSERT_EQ(detector.rejected().size(), 1u);  // (the ring's were none: no failure added)
  EXPECT_EQ(detector.rejected()[0].reason, "self");
}

}  // namespace
}  // namespace mmh::perception
