// The renderer's camera effects, each against the value it should produce.
#include "mmh/sim/renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "mmh/common/geometry.hpp"

namespace mmh::sim {
namespace {

CameraIntrinsics pinhole() {
  CameraIntrinsics k;
  k.width = 320;
  k.height = 240;
  k.fx = k.fy = 400.0;
  k.cx = 160.0;
  k.cy = 120.0;
  return k;
}

/// The optical frame 1.5 m above (x, y), looking straight down, image x along +x_W.
Eigen::Isometry3d lookingDown(double x, double y, double h = 1.5) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  X.translation() = Eigen::Vector3d(x, y, h);
  return X;
}

World flatWorld() {
  World w;
  w.floor.texture_amplitude = 0.0;
  return w;
}

FloorMark strip(double x, double y, double yaw_deg, double length, double width) {
  FloorMark m;
  m.X_WK = {x, y, deg2rad(yaw_deg)};
  m.length_m = length;
  m.width_m = width;
  return m;
}

RenderRequest still(const Eigen::Isometry3d& X_WC) {
  RenderRequest r;
  r.X_WC = X_WC;
  r.k = pinhole();
  r.p_W_pivot = X_WC.translation().head<2>();
  return r;
}

/// 10%-90% rise of the red channel along image row v, in pixels.
double edgeWidth(const cv::Mat& img, int v) {
  const auto red = [&](int u) { return static_cast<double>(img.at<cv::Vec3b>(v, u)[2]); };
  const double lo = red(0), hi = red(img.cols - 5);
  int a = -1, b = -1;
  for (int u = 0; u < img.cols; ++u) {
    if (a < 0 && red(u) > lo + 0.1 * (hi - lo)) a = u;
    if (b < 0 && red(u) > lo + 0.9 * (hi - lo)) b = u;
  }
  return b - a + 1;
}

TEST(Renderer, TheFastFloorMatchesThePerPixelRayCast) {
  World w;  // textured floor, marks, dirt, a box with its shadow, a tilted floor
  w.marks = {strip(1.2, 0.1, 30, 0.3, 0.05), strip(1.6, -0.3, 95, 0.3, 0.05)};
  FloorMark ring;
  ring.shape = FloorMark::Shape::kRing;
  ring.X_WK = {1.9, 0.3, 0};
  w.marks.push_back(ring);
  w.dirt.push_back({{1.25, 0.12}, 0.03, {90, 80, 70}});
  Solid box;
  box.X_WS = {2.2, -0.5, 0.3};
  box.size_m = {0.3, 0.3, 0.4};
  w.solids.push_back(box);
  w.floor.tilt_y_rad = deg2rad(0.8);
  RenderEffects fx;
  fx.soft_shadows = true;
  Renderer fast(w, fx);
  fx.reference = true;
  Renderer reference(w, fx);
  RenderRequest r = still(makePose({0.4, 0.0, 1.785}, 0, 0, 0) *
                          makePose({0, 0, 0}, 0, deg2rad(62), 0) * opticalInBody());
  r.k = pinhole();
  cv::Mat a, b;
  fast.render(r, a);
  reference.render(r, b);
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  double max_diff = 0.0;
  cv::minMaxLoc(diff.reshape(1), nullptr, &max_diff);
  EXPECT_LE(max_diff, 1.0);  // float rounding only
  EXPECT_GT(cv::countNonZero(cv::Mat(a.reshape(1) != 124)), 0);
}

TEST(Renderer, AViewReachingNearlyToTheHorizonIsDrawnWithoutAGridOfItsFloor) {
  // The camera 1.2 m up, its top row 0.05 deg below the horizon: that row meets the floor 1.4 km
  // away. The marks' lookup grid over such a footprint (a cell every 10 cm) once asked for
  // gigabytes per frame (a stalled arm joint held the camera there); the view is now unbounded
  // and drawn as the per-pixel ray cast draws it.
  World w = flatWorld();
  w.marks = {strip(2.0, 0.0, 10, 0.3, 0.05), strip(6.0, 0.5, -20, 0.3, 0.05)};
  const CameraIntrinsics k = pinhole();
  const double half_fov = std::atan(k.cy / k.fy);
  RenderEffects fx;
  Renderer fast(w, fx);
  fx.reference = true;
  Renderer reference(w, fx);
  RenderRequest r = still(makePose({0.0, 0.0, 1.2}, 0, 0, 0) *
                          makePose({0, 0, 0}, 0, half_fov + deg2rad(0.05), 0) * opticalInBody());
  cv::Mat a, b, diff;
  fast.render(r, a);
  reference.render(r, b);
  cv::absdiff(a, b, diff);
  double max_diff = 0.0;
  cv::minMaxLoc(diff.reshape(1), nullptr, &max_diff);
  EXPECT_LE(max_diff, 1.0);
  EXPECT_GT(cv::countNonZero(cv::Mat(a.reshape(1) != 124)), 0);  // the marks are in view
}

TEST(Renderer, SolidsAndWorkpiecesMatchThePerPixelRayCast) {
  // Boxes, a cylinder seen from above its cap and from its side, and a workpiece tilted in 3D
  // (its full pose), overlapping in the image: the span tracers against the per-pixel one.
  World w = flatWorld();
  Solid box;
  box.X_WS = {1.3, 0.25, 0.4};
  box.size_m = {0.3, 0.2, 0.5};
  w.solids.push_back(box);
  Solid low = box;
  low.X_WS = {0.9, -0.3, -0.7};
  low.size_m = {0.25, 0.25, 0.1};
  w.solids.push_back(low);
  Solid drum;
  drum.shape = Solid::Shape::kCylinder;
  drum.X_WS = {1.5, -0.2, 0.0};
  drum.radius_m = 0.15;
  drum.height_m = 0.6;
  w.solids.push_back(drum);
  Workpiece wp;
  wp.X_WP = makePose({1.0, 0.05, 0.2}, deg2rad(12), deg2rad(-20), deg2rad(35));
  wp.size_m = {0.2, 0.12, 0.08};
  w.workpieces.push_back(wp);
  RenderEffects fx;
  fx.soft_shadows = true;
  Renderer fast(w, fx);
  fx.reference = true;
  Renderer reference(w, fx);
  RenderRequest r = still(makePose({0.0, 0.0, 1.2}, 0, 0, deg2rad(3)) *
                          makePose({0, 0, 0}, 0, deg2rad(40), 0) * opticalInBody());
  cv::Mat a, b, sa, sb;
  fast.render(r, a);
  fast.surfaces(sa);
  reference.render(r, b);
  reference.surfaces(sb);
  // Each kind of surface is in view, and every pixel sees the same one.
  for (uint8_t surface : {Renderer::kFloor, Renderer::kSolid}) {
    EXPECT_GT(cv::countNonZero(sa == surface), 2000) << int(surface);
  }
  EXPECT_EQ(cv::countNonZero(sa != sb), 0);
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  double max_diff = 0.0;
  cv::minMaxLoc(diff.reshape(1), nullptr, &max_diff);
  EXPECT_LE(max_diff, 1.0);  // float rounding only
}

TEST(Renderer, MotionBlurWidensAnEdgeByTheImageMotion) {
  World w = flatWorld();
  w.marks = {strip(0.3, 0.0, 0, 0.6, 0.8)};  // its left edge at x = 0: a vertical image edge
  RenderEffects fx;
  fx.max_subframes = 8;
  Renderer r(w, fx);
  RenderRequest req = still(lookingDown(0.0, 0.0));
  cv::Mat sharp, blurred;
  r.render(req, sharp);
  EXPECT_EQ(r.lastSubframes(), 1);
  // 6 px of image motion at 1.5 m and f = 400 px: 22.5 mm along x during the exposure.
  req.X_WC_start = lookingDown(-0.0225, 0.0);
  r.render(req, blurred);
  EXPECT_EQ(r.lastSubframes(), 6);
  EXPECT_LE(edgeWidth(sharp, 120), 2.0);
  // A box blur of width 6 px rises from 10% to 90% over 0.8 * 6 = 4.8 px (sub-frames: 5 steps).
  EXPECT_NEAR(edgeWidth(blurred, 120), 5.0, 1.0);
}

TEST(Renderer, SupersampledEdgePixelsTakeTheCoveredFraction) {
  World w = flatWorld();
  w.marks = {strip(0.0, 0.0, 20, 0.5, 0.1)};  // oblique edges
  RenderEffects fx;
  Renderer one(w, fx);
  fx.supersampling = 4;
  Renderer four(w, fx);
  const RenderRequest req = still(lookingDown(0.0, 0.0));
  cv::Mat a, b;
  one.render(req, a);
  four.render(req, b);
  EXPECT_EQ(one.lastSupersampledPixels(), 0);
  EXPECT_GT(four.lastSupersampledPixels(), 100);
  const auto partial = [](const cv::Mat& img) {
    int n = 0;
    for (int v = 0; v < img.rows; ++v) {
      for (int u = 0; u < img.cols; ++u) {
        const int red = img.at<cv::Vec3b>(v, u)[2];
        if (red > 140 && red < 225) ++n;  // between the floor's 128 and the mark's 235
      }
    }
    return n;
  };
  EXPECT_EQ(partial(a), 0);    // aliased: every pixel is floor or mark
  EXPECT_GT(partial(b), 100);  // antialiased edges
}

TEST(Renderer, VignettingDimsTheCornersByItsAmount) {
  RenderEffects fx;
  fx.vignetting = 0.2;
  const World w = flatWorld();  // the renderer keeps a reference to its world
  Renderer r(w, fx);
  cv::Mat img;
  r.render(still(lookingDown(0, 0)), img);
  const double centre = img.at<cv::Vec3b>(120, 160)[1], corner = img.at<cv::Vec3b>(0, 0)[1];
  EXPECT_NEAR(corner / centre, 0.8, 0.01);
}

TEST(Renderer, DirtHidesThePartOfAMarkItCovers) {
  World w = flatWorld();
  w.marks = {strip(0.0, 0.0, 0, 0.4, 0.1)};
  w.dirt.push_back({{0.0, 0.0}, 0.03, {90, 85, 80}});
  Renderer r(w);
  cv::Mat img;
  r.render(still(lookingDown(0, 0)), img);
  const cv::Vec3b under = img.at<cv::Vec3b>(120, 160);        // the dirt's centre
  const cv::Vec3b beside = img.at<cv::Vec3b>(120, 160 + 40);  // 15 cm along the strip
  EXPECT_NEAR(under[2], 90, 2);
  EXPECT_NEAR(beside[2], 235, 2);
}

TEST(Renderer, TheSensorsResponseGammaMapsEveryByteByItsCurve) {
  // The same frame (a strip on a textured floor, noise on) with the response linear and with
  // gamma 1.25: every byte b becomes round(255 (b / 255)^0.8) (by hand: 128 -> 147, 30 -> 55).
  World w = flatWorld();
  w.floor.texture_amplitude = 10.0;
  w.marks = {strip(0.0, 0.0, 20, 0.3, 0.05)};
  RenderEffects fx;
  Renderer linear(w, fx);
  fx.response_gamma = 1.25;
  Renderer curved(w, fx);
  RenderRequest r = still(lookingDown(0, 0));
  r.noise_sigma = 2.0;
  cv::Mat a, b;
  linear.render(r, a);
  curved.render(r, b);
  int checked = 0;
  for (int v = 0; v < a.rows; ++v) {
    for (int u = 0; u < a.cols; ++u) {
      for (int c = 0; c < 3; ++c) {
        const int in = a.at<cv::Vec3b>(v, u)[c];
        const int want = static_cast<int>(std::lround(255.0 * std::pow(in / 255.0, 0.8)));
        ASSERT_EQ(b.at<cv::Vec3b>(v, u)[c], want) << u << "," << v;
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 320 * 240 * 3);
  EXPECT_EQ(std::lround(255.0 * std::pow(128 / 255.0, 0.8)), 147);
}

/// Blinn-Phong by hand, in doubles: the light (grey levels) a glossy floor at (x, y, 0) mirrors
/// towards o from every light of a grid `spacing` apart at `height` (7 x 7 of them around o).
double glareByHand(const Eigen::Vector3d& o, double x, double y, double strength, double n,
                   double spacing, double height) {
  const Eigen::Vector3d p(x, y, 0.0), v = (o - p).normalized();
  double sum = 0.0;
  for (int i = -3; i <= 3; ++i) {
    for (int j = -3; j <= 3; ++j) {
      const Eigen::Vector3d light(spacing * (std::round(o.x() / spacing) + i),
                                  spacing * (std::round(o.y() / spacing) + j), height);
      const Eigen::Vector3d h = ((light - p).normalized() + v).normalized();
      sum += strength * std::pow(h.z(), n);
    }
  }
  return sum;
}

TEST(Renderer, AGlossyFloorMirrorsTheCeilingLightsAsBlinnPhongHighlights) {
  // A grey floor (100) under lights 3 m apart at 4.5 m, glare 80 at shininess 300, seen straight
  // down from 1.5 m above (-1.2, 0): the light above the origin is mirrored at x = -1.2 + 1.2 *
  // 1.5 / 6 = -0.9 (image column 160 + 400 * 0.3 / 1.5 = 240), where the half-vector is the
  // floor's normal: 100 + 80 = 180. Every pixel of the row against the formula by hand.
  World w = flatWorld();
  w.floor.color = Rgb(100, 100, 100);
  w.floor.glare = 80.0;
  w.floor.glare_shininess = 300.0;
  w.floor.light_spacing_m = 3.0;
  w.floor.light_height_m = 4.5;
  Renderer r(w);
  const Eigen::Isometry3d X_WC = lookingDown(-1.2, 0.0);
  cv::Mat img;
  r.render(still(X_WC), img);
  int brightest = 160, dimmest = 255;
  for (int u = 0; u < img.cols; ++u) {
    const double x = -1.2 + (u - 160.0) / 400.0 * 1.5;
    const double want = 100.0 + glareByHand(X_WC.translation(), x, 0.0, 80.0, 300.0, 3.0, 4.5);
    const cv::Vec3b px = img.at<cv::Vec3b>(120, u);
    ASSERT_NEAR(px[2], std::min(255.0, want), 1.0) << "column " << u;
    EXPECT_EQ(px[0], px[2]) << "white light, column " << u;
    if (u >= 160 && px[2] > img.at<cv::Vec3b>(120, brightest)[2]) brightest = u;
    dimmest = std::min(dimmest, static_cast<int>(px[2]));
  }
  EXPECT_NEAR(brightest, 240, 5);  // a plateau of 180 over a few columns
  EXPECT_NEAR(img.at<cv::Vec3b>(120, 240)[2], 180, 1);
  // The light at x = -3 is mirrored at -1.65 (column 40); between the two highlights the floor
  // falls back towards its matte grey.
  EXPECT_NEAR(img.at<cv::Vec3b>(120, 40)[2], 180, 1);
  EXPECT_LT(dimmest, 130);
}

TEST(Renderer, TheGlareOnTheFastFloorIsThatOfThePerPixelRayCast) {
  World w = flatWorld();
  w.floor.texture_amplitude = 10.0;
  w.marks = {strip(0.2, 0.1, 20, 0.3, 0.05)};
  w.floor.glare = 120.0;
  w.floor.glare_shininess = 200.0;
  w.floor.light_spacing_m = 2.0;
  RenderEffects fast;
  RenderEffects ref;
  ref.reference = true;
  Renderer a(w, fast), b(w, ref);
  RenderRequest req = still(lookingDown(0.5, 0.3));
  cv::Mat fa, fb;
  a.render(req, fa);
  b.render(req, fb);
  cv::Mat diff;
  cv::absdiff(fa, fb, diff);
  double worst = 0.0;
  cv::minMaxLoc(diff.reshape(1), nullptr, &worst);
  EXPECT_LE(worst, 1.0);
  // And it is there: some pixel of the floor is lifted well above its matte grey.
  double brightest = 0.0;
  cv::minMaxLoc(fa.reshape(1), nullptr, &brightest);
  EXPECT_GT(brightest, 200.0);
}

TEST(Renderer, ARollingShuttersBandsOfRowsEachSeeTheWorldFromTheirOwnPose) {
  // A strip along y_W (image rows run along -y_W) seen straight down from 1.5 m while the camera
  // moves along x: band b of 8 (30 rows each) is exposed with the camera 1 cm further, so the
  // strip's column there is 160 - 400 * 0.01 b / 1.5 (by hand: 2.67 px further left per band).
  World w = flatWorld();
  w.marks = {strip(0.0, 0.0, 90, 1.0, 0.05)};
  Renderer r(w);
  RenderRequest req = still(lookingDown(0.0, 0.0));
  for (int b = 0; b < 8; ++b) {
    RenderRequest::RowBand band;
    band.v_end = (b + 1) * 30;
    band.X_WC = lookingDown(0.01 * b, 0.0);
    req.bands.push_back(band);
  }
  cv::Mat img;
  r.render(req, img);
  for (int b = 0; b < 8; ++b) {
    for (const int v : {30 * b + 2, 30 * b + 15, 30 * b + 27}) {
      // The strip's centre on the row: the centroid of its pixels (red well above blue; the
      // floor's grey has 4 levels more red than blue).
      double sum = 0.0, sum_u = 0.0;
      for (int u = 0; u < img.cols; ++u) {
        const cv::Vec3b px = img.at<cv::Vec3b>(v, u);
        const double red = px[2] - px[0] > 50 ? 1.0 : 0.0;
        sum += red;
        sum_u += red * u;
      }
      ASSERT_GT(sum, 0.0) << "row " << v;
      // Within the half pixel a strip's edges snap to (no supersampling across bands).
      EXPECT_NEAR(sum_u / sum, 160.0 - 400.0 * 0.01 * b / 1.5, 0.6) << "band " << b << " row " << v;
    }
  }
  // Without bands: one pose, the strip straight down the image.
  cv::Mat global;
  r.render(still(lookingDown(0.0, 0.0)), global);
  EXPECT_EQ(cv::norm(global.rowRange(0, 30), img.rowRange(0, 30), cv::NORM_INF), 0.0);
}

TEST(WornMarks, AMarksScuffsCoverItsWearInsideItAndItsColourFadesHalfAsFar) {
  World w = flatWorld();
  w.floor.color = Rgb(128, 128, 124);
  FloorMark ring;
  ring.shape = FloorMark::Shape::kRing;
  ring.X_WK = {1.0, 0.5, 0.0};
  ring.outer_radius_m = 0.17;
  ring.inner_radius_m = 0.085;
  FloorMark dock = strip(2.0, 0.0, 0, 0.16, 0.10);
  dock.docking = true;
  w.marks = {strip(0.0, 0.0, 30, 0.30, 0.05), ring, dock};
  // New tape: nothing changes.
  const World fresh = wornMarks(w, 7);
  EXPECT_TRUE(fresh.dirt.empty());
  EXPECT_EQ(fresh.marks[0].color, w.marks[0].color);
  w.mark_wear = 0.2;
  const World worn = wornMarks(w, 7);
  // Faded a tenth of the way to the floor (by hand: 235 - 0.1 (235 - 128) = 224.3, ...); the
  // docking mark kept clean.
  EXPECT_NEAR(worn.marks[0].color.x(), 224.3, 1e-9);
  EXPECT_NEAR(worn.marks[0].color.z(), 30 + 0.1 * (124 - 30), 1e-9);
  EXPECT_EQ(worn.marks[2].color, w.marks[2].color);
  // Each scuff: the floor's colour, 4-10 mm, centred inside its mark; their areas add up to the
  // wear of the mark's area (less than one scuff over).
  double strip_sum = 0.0, ring_sum = 0.0;
  for (const Dirt& d : worn.dirt) {
    EXPECT_EQ(d.color, w.floor.color);
    EXPECT_GE(d.radius_m, 0.004);
    EXPECT_LE(d.radius_m, 0.010);
    const Pose2 X_KD = w.marks[0].X_WK.inverse() * Pose2{d.p_W.x(), d.p_W.y(), 0.0};
    const double r_ring = (d.p_W - Eigen::Vector2d(1.0, 0.5)).norm();
    if (std::abs(X_KD.x) <= 0.15 && std::abs(X_KD.y) <= 0.025) {
      strip_sum += kPi * d.radius_m * d.radius_m;
    } else {
      EXPECT_GE(r_ring, 0.085);
      EXPECT_LE(r_ring, 0.17);
      ring_sum += kPi * d.radius_m * d.radius_m;
    }
  }
  const double strip_area = 0.30 * 0.05, ring_area = kPi * (0.17 * 0.17 - 0.085 * 0.085);
  EXPECT_GE(strip_sum, 0.2 * strip_area);
  EXPECT_LT(strip_sum, 0.2 * strip_area + kPi * 1e-4);
  EXPECT_GE(ring_sum, 0.2 * ring_area);
  EXPECT_LT(ring_sum, 0.2 * ring_area + kPi * 1e-4);
  // Drawn: the renderer's surface at a scuff's centre is the floor's colour, not the mark's.
  Renderer r(worn);
  cv::Mat img;
  const Dirt& d0 = worn.dirt.front();
  r.render(still(lookingDown(d0.p_W.x(), d0.p_W.y())), img);
  EXPECT_NEAR(img.at<cv::Vec3b>(120, 160)[2], 128, 2);
  // Another seed, other scuffs.
  EXPECT_NE(wornMarks(w, 8).dirt.front().p_W, d0.p_W);
}

TEST(Renderer, ContactShadowsDarkenTheFloorAtTheFootOfASolid) {
  World w = flatWorld();
  Solid box;
  box.X_WS = {0.3, 0.0, 0.0};
  box.size_m = {0.2, 0.2, 0.05};  // low, so that it hides little of the floor beside it
  w.solids.push_back(box);
  RenderEffects fx;
  fx.soft_shadows = true;
  Renderer r(w, fx);
  cv::Mat img;
  r.render(still(lookingDown(0, 0)), img);
  // Floor 2 cm and 30 cm from the box's -x face (at x = 0.2 m): u = 160 + 400 x / 1.5.
  const double near = img.at<cv::Vec3b>(120, 160 + static_cast<int>(400 * 0.18 / 1.5))[1];
  const double far = img.at<cv::Vec3b>(120, 160 - static_cast<int>(400 * 0.10 / 1.5))[1];
  EXPECT_NEAR(far, 128, 1);
  EXPECT_NEAR(near / far, 1.0 - fx.shadow_depth * std::exp(-0.02 / fx.shadow_length_m), 0.03);
}

TEST(Renderer, ATiltedFloorShowsItsMarksWhereThePlaneIs) {
  World w = flatWorld();
  w.marks = {strip(0.0, 0.0, 0, 0.05, 0.05)};
  const Eigen::Isometry3d X_WC = lookingDown(0.0, 0.0);
  RenderRequest req = still(X_WC);
  req.p_W_pivot = {-1.0, 0.0};  // the floor rises towards +x from 1 m behind the mark
  cv::Mat flat, tilted;
  Renderer(w).render(req, flat);
  w.floor.tilt_y_rad = deg2rad(-1.0);  // rotation about y by -1 deg: z grows with x
  Renderer(w).render(req, tilted);
  const auto blobArea = [](const cv::Mat& img) {
    cv::Mat m;
    cv::inRange(img, cv::Scalar(0, 0, 200), cv::Scalar(100, 200, 255), m);
    return cv::countNonZero(m);
  };
  // The mark is 1.75 cm nearer (1 m x tan 1 deg): it looks (1.5 / 1.4825)^2 = 2.4% larger.
  EXPECT_NEAR(static_cast<double>(blobArea(tilted)) / blobArea(flat), 1.024, 0.03);
}

}  // namespace
}  // namespace mmh::sim

namespace mmh::sim {
namespace {

TEST(Renderer, ABoxAttachedToTheCameraIsWhereProjectPointsPutsItAndStandsStillInABlur) {
  // A finger 0.12 m in front of the lens, off the axis: the pixels well inside the hull of its
  // corners projected by OpenCV see it (kSelf), those well outside do not. With the camera moving
  // 6 px of floor motion during the exposure the floor blurs, the finger does not.
  World w = flatWorld();
  w.marks = {strip(0.3, 0.0, 0, 0.6, 0.8)};
  RenderEffects fx;
  fx.max_subframes = 8;
  Renderer r(w, fx);
  RenderRequest req = still(lookingDown(0.0, 0.0));
  Workpiece finger;
  finger.X_WP = makePose({0.01, 0.02, 0.09}, 0.0, 0.0, deg2rad(10));  // X_CF: z along the axis
  finger.size_m = {0.012, 0.016, 0.07};
  finger.color = finger.top_color = {70, 72, 78};
  req.attached_C = {finger};
  req.X_WC_start = lookingDown(-0.0225, 0.0);
  cv::Mat img, surfaces;
  r.render(req, img);
  r.surfaces(surfaces);
  EXPECT_EQ(r.lastSubframes(), 6);
  std::vector<cv::Point3d> corners;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d p =
        finger.X_WP * Eigen::Vector3d((c & 1 ? 0.5 : -0.5) * 0.012, (c & 2 ? 0.5 : -0.5) * 0.016,
                                      (c & 4) ? 0.07 : 0.0);
    corners.emplace_back(p.x(), p.y(), p.z());
  }
  const CameraIntrinsics k = pinhole();
  std::vector<cv::Point2d> px;
  cv::projectPoints(corners, cv::Vec3d::all(0), cv::Vec3d::all(0),
                    cv::Matx33d(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1), cv::noArray(), px);
  std::vector<cv::Point2f> pts(px.begin(), px.end()), hull;
  cv::convexHull(pts, hull);
  int inside = 0, outside = 0, wrong = 0;
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const double d = cv::pointPolygonTest(
          hull, cv::Point2f(static_cast<float>(u), static_cast<float>(v)), true);
      const bool self = surfaces.at<uint8_t>(v, u) == Renderer::kSelf;
      if (d > 1.5) {
        ++inside;
        wrong += !self;
        // Not blurred: the finger's shade, not a mix with the floor or the mark.
        const cv::Vec3b c = img.at<cv::Vec3b>(v, u);
        EXPECT_LE(std::abs(c[2] - c[0]), 12) << u << "," << v;
      } else if (d < -1.5) {
        ++outside;
        wrong += self;
      }
    }
  }
  EXPECT_GT(inside, 2000);
  EXPECT_GT(outside, 50000);
  EXPECT_EQ(wrong, 0);
}

}  // namespace
}  // namespace mmh::sim
