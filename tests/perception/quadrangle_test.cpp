#include "mmh/perception/quadrangle.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "mmh/common/camera_model.hpp"
#include "mmh/common/geometry.hpp"
#include "mmh/sim/renderer.hpp"

namespace mmh::perception {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(QuadrangleFeatures, RectangleAndTrapezoidAgainstHandValues) {
  // A 200 x 100 px rectangle centred at (320, 240), axis-aligned.
  const auto r = quadrangleFeatures({cv::Point2d(220, 190), {420, 190}, {420, 290}, {220, 290}});
  EXPECT_NEAR(r.xg_px, 320.0, 1e-9);
  EXPECT_NEAR(r.yg_px, 240.0, 1e-9);
  EXPECT_NEAR(r.size_px, std::sqrt(200.0 * 100.0), 1e-9);
  EXPECT_NEAR(r.ratio_along, 1.0, 1e-12);
  EXPECT_NEAR(r.ratio_across, 1.0, 1e-12);
  EXPECT_NEAR(r.angle_rad, 0.0, 1e-12);
  // An isosceles trapezoid, top side 100 px (v = 200), bottom 200 px (v = 300): area 15000,
  // centroid h (2 top + bottom) / (3 (top + bottom)) = 44.4 px above the bottom. Its principal axis
  // is horizontal; the top side lies on the -normal (image up) side: ratio 100 / 200; the legs are
  // equal.
  const auto t = quadrangleFeatures({cv::Point2d(270, 200), {370, 200}, {420, 300}, {220, 300}});
  EXPECT_NEAR(t.size_px, std::sqrt(15000.0), 1e-9);
  EXPECT_NEAR(t.xg_px, 320.0, 1e-9);
  EXPECT_NEAR(t.yg_px, 300.0 - 100.0 * (2 * 100.0 + 200.0) / (3 * 300.0), 1e-9);
  EXPECT_NEAR(t.ratio_along, 0.5, 1e-12);
  EXPECT_NEAR(t.ratio_across, 1.0, 1e-12);
  EXPECT_NEAR(t.angle_rad, 0.0, 1e-9);
  // The same rectangle turned by 20 deg about its centre: same size and ratios, angle 20 deg;
  // whatever corner the list starts from.
  std::array<cv::Point2d, 4> c;
  const double a = 20.0 * kPi / 180.0;
  const cv::Point2d half[4] = {{-100, -50}, {100, -50}, {100, 50}, {-100, 50}};
  for (int k = 0; k < 4; ++k) {
    const cv::Point2d h = half[(k + 2) % 4];
    c[k] = {320 + std::cos(a) * h.x - std::sin(a) * h.y,
            240 + std::sin(a) * h.x + std::cos(a) * h.y};
  }
  const auto q = quadrangleFeatures(c);
  EXPECT_NEAR(q.angle_rad, a, 1e-9);
  EXPECT_NEAR(q.size_px, r.size_px, 1e-9);
  EXPECT_NEAR(q.ratio_along, 1.0, 1e-12);
}

TEST(QuadrangleFeatures, ErrorsWrapTheAngleByHalfATurn) {
  QuadrangleFeatures f, ref;
  f.angle_rad = 1.5;
  ref.angle_rad = -1.5;
  EXPECT_NEAR(featureErrors(f, ref)[5], 3.0 - kPi, 1e-12);
}

TEST(QuadrangleDetector, CornersOfADrawnQuadrangleWithinAPixelItsCentreRatiosAndAngleClose) {
  QuadrangleOptions o;
  o.band = {200.0, 250.0, 0.4, 0.1, 1.0};  // the blue of the face
  QuadrangleDetector det(o);
  const std::array<cv::Point2d, 4> truth = {
      cv::Point2d(231.3, 151.7), {402.6, 163.2}, {391.8, 322.4}, {218.9, 301.1}};
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(120, 125, 128));
  std::vector<cv::Point> pts;
  constexpr int kShift = 4;  // corners drawn to 1/16 px
  for (const auto& p : truth) {
    pts.emplace_back(static_cast<int>(std::lround(p.x * 16)),
                     static_cast<int>(std::lround(p.y * 16)));
  }
  // OpenCV puts pixel centres at integer coordinates, as the features do.
  cv::fillConvexPoly(img, pts, cv::Scalar(200, 80, 30), cv::LINE_AA, kShift);
  const auto q = det.detect(img);
  ASSERT_TRUE(q);
  EXPECT_FALSE(q->touches_border);
  // OpenCV's anti-aliased fill covers about half a pixel beyond the polygon on every side: the
  // corners come out that much further out, the centre, ratios and angle unmoved by it (the
  // renderer's faces below are the sharper check).
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(q->corners[k].x, truth[k].x, 0.9) << k;
    EXPECT_NEAR(q->corners[k].y, truth[k].y, 0.9) << k;
  }
  const auto f = quadrangleFeatures(q->corners), t = quadrangleFeatures(truth);
  EXPECT_NEAR(f.xg_px, t.xg_px, 0.2);
  EXPECT_NEAR(f.yg_px, t.yg_px, 0.2);
  EXPECT_NEAR(f.size_px, t.size_px, 2.0);
  EXPECT_NEAR(f.ratio_along, t.ratio_along, 0.01);
  EXPECT_NEAR(f.ratio_across, t.ratio_across, 0.01);
  EXPECT_NEAR(f.angle_rad, t.angle_rad, 0.003);
}

TEST(QuadrangleDetector, APlateHiddenInsideItsOutlineKeepsItsDrawnCornersWhenToldSo) {
  // A green plate, a blue box in front of it whose edge cuts into the plate's bottom side (as a
  // held workpiece does over the place fixture): the outline has a notch, the corners do not.
  const std::array<cv::Point2d, 4> truth = {
      cv::Point2d(165.4, 57.2), {478.3, 48.6}, {489.7, 442.1}, {175.2, 448.8}};
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(120, 115, 110));
  std::vector<cv::Point> pts;
  for (const auto& p : truth) {
    pts.emplace_back(static_cast<int>(std::lround(p.x * 16)),
                     static_cast<int>(std::lround(p.y * 16)));
  }
  cv::fillConvexPoly(img, pts, cv::Scalar(70, 160, 50), cv::LINE_AA, 4);
  cv::rectangle(img, cv::Point(226, 110), cv::Point(445, 460), cv::Scalar(240, 90, 50), cv::FILLED);
  QuadrangleOptions o;
  o.band = {90.0, 150.0, 0.35, 0.08, 1.0};  // config/manipulation.yaml's fixture colour
  // As a face, the notch leaves no four-sided outline.
  QuadrangleDetector plain(o);
  const auto as_face = plain.detect(img);
  EXPECT_FALSE(as_face && std::abs(as_face->corners[2].y - truth[2].y) < 2.0);
  o.occluded_inside = true;
  QuadrangleDetector det(o);
  const auto q = det.detect(img);
  ASSERT_TRUE(q);
  // The anti-aliased fill's half pixel, as above.
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(q->corners[k].x, truth[k].x, 0.9) << k;
    EXPECT_NEAR(q->corners[k].y, truth[k].y, 0.9) << k;
  }
  // The share of the plate seen: 1 - (box within the plate) / plate, the areas from OpenCV's
  // convex intersection of the drawn polygons.
  std::vector<cv::Point2f> plate, box = {{226, 110}, {445, 110}, {445, 460}, {226, 460}}, both;
  for (const auto& p : truth) plate.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
  const double covered = cv::intersectConvexConvex(plate, box, both);
  EXPECT_NEAR(q->fill, 1.0 - covered / cv::contourArea(plate), 0.02);
  EXPECT_LT(q->fill, 0.7);
}

TEST(QuadrangleDetector, AFaceSeenWholeIsFilledAndSomethingOnItLowersTheFill) {
  // The place fixture's check before a place: an empty plate, then a box lying on it.
  const std::array<cv::Point, 4> plate = {cv::Point(200, 120), cv::Point(440, 130),
                                          cv::Point(430, 350), cv::Point(195, 340)};
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(120, 115, 110));
  cv::fillConvexPoly(img, plate.data(), 4, cv::Scalar(70, 160, 50));
  QuadrangleOptions o;
  o.band = {90.0, 150.0, 0.35, 0.08, 1.0};
  o.occluded_inside = true;
  QuadrangleDetector det(o);
  const auto empty = det.detect(img);
  ASSERT_TRUE(empty);
  EXPECT_GT(empty->fill, 0.98);
  cv::rectangle(img, cv::Point(280, 190), cv::Point(359, 269), cv::Scalar(50, 60, 170),
                cv::FILLED);  // 80 x 80 px
  det.reset();
  const auto occupied = det.detect(img);
  ASSERT_TRUE(occupied);
  // The plate's area: the pixels drawn for it (its boundary pixels are drawn whole).
  cv::Mat drawn(img.size(), CV_8U, cv::Scalar(0));
  cv::fillConvexPoly(drawn, plate.data(), 4, cv::Scalar(255));
  const double plate_area = cv::countNonZero(drawn);
  EXPECT_NEAR(occupied->fill, 1.0 - 6400.0 / plate_area, 0.01);
}

TEST(QuadrangleDetector, CornersOfARenderedTiltedWorkpieceFaceWithinAThirdOfAPixel) {
  // The simulator's renderer (edges with 4 x 4 subsamples, noise) draws a 6 x 4 x 4 cm box tilted
  // 6 deg on a grey top, seen from 0.25 m; the truth is its top face's corners projected by the
  // same pinhole.
  sim::World w;
  w.floor.color = {90, 90, 100};
  w.floor.texture_amplitude = 0.0;
  sim::Workpiece wp;
  wp.X_WP = makePose({0.01, -0.005, 0.0}, deg2rad(6.0), 0.0, deg2rad(8.0));
  w.workpieces.push_back(wp);
  const CameraIntrinsics k =
      loadCameraFile(std::string(MMH_CONFIG_DIR) + "/camera.yaml").atZoom(1.0);
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() << 0, 1, 0, 1, 0, 0, 0, 0, -1;  // looking down
  X_WC.translation() = Eigen::Vector3d(0.0, 0.0, 0.29);
  sim::RenderEffects fx;
  fx.supersampling = 4;
  sim::Renderer r(w, fx);
  sim::RenderRequest req;
  req.X_WC = X_WC;
  req.k = k;
  req.noise_sigma = 2.0;
  cv::Mat img;
  r.render(req, img);
  QuadrangleOptions o;
  o.band = {200.0, 250.0, 0.35, 0.08, 1.0};
  QuadrangleDetector det(o);
  const auto q = det.detect(img);
  ASSERT_TRUE(q);
  const Eigen::Isometry3d X_CW = X_WC.inverse();
  std::vector<cv::Point2d> truth;
  for (const auto& c : {Eigen::Vector2d(-1, -1), {1, -1}, {1, 1}, {-1, 1}}) {
    const Eigen::Vector3d p_W =
        wp.X_WTop() * Eigen::Vector3d(0.5 * c.x() * wp.size_m.x(), 0.5 * c.y() * wp.size_m.y(), 0);
    const Eigen::Vector3d p = X_CW * p_W;
    truth.emplace_back(k.fx * p.x() / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy);
  }
  for (const auto& c : q->corners) {
    double best = 1e9;
    for (const auto& t : truth) best = std::min(best, std::hypot(c.x - t.x, c.y - t.y));
    EXPECT_LT(best, 0.35) << c;
  }
}

// The place fixture as the place servo sees it: the simulator's renderer draws a green 10 x 8 cm
// plate on a grey top and, 12 cm above it, a held 6 x 4 x 4 cm workpiece whose side hangs over
// the plate's near edge. The plate's corners (its top face projected by the same pinhole) come
// out to a fraction of a pixel from the outline's unhidden sides refined on the colour image, at
// every sub-pixel shift of the camera: the servo's looks do not jump with the pixel grid.
TEST(QuadrangleDetector, CornersOfARenderedPlatePartlyHiddenByAHeldWorkpieceWithinAThirdOfAPixel) {
  const CameraIntrinsics k =
      loadCameraFile(std::string(MMH_CONFIG_DIR) + "/camera.yaml").atZoom(1.0);
  for (int shift = 0; shift < 5; ++shift) {
    sim::World w;
    w.floor.color = {110, 110, 115};
    w.floor.texture_amplitude = 0.0;
    sim::Workpiece plate;
    plate.X_WP = makePose({0.003, -0.002, 0.0}, 0.0, 0.0, deg2rad(3.0));
    plate.size_m = {0.15, 0.12, 0.004};
    plate.top_color = {50, 160, 70};  // its sides grey: the truth is the top face
    plate.color = {90, 90, 95};
    sim::Workpiece held;
    held.X_WP = makePose({0.0, 0.034, 0.06}, 0.0, 0.0, 0.0);
    w.workpieces = {plate, held};
    Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
    X_WC.linear() << 0, 1, 0, 1, 0, 0, 0, 0, -1;  // looking down
    X_WC.translation() = Eigen::Vector3d(0.0002 * shift, 0.00013 * shift, 0.40);
    sim::RenderEffects fx;
    fx.supersampling = 4;
    sim::Renderer r(w, fx);
    sim::RenderRequest req;
    req.X_WC = X_WC;
    req.k = k;
    req.noise_sigma = 2.0;
    cv::Mat img;
    r.render(req, img);
    QuadrangleOptions o;
    o.band = {90.0, 150.0, 0.35, 0.08, 1.0};  // config/manipulation.yaml's fixture colour
    o.occluded_inside = true;
    QuadrangleDetector det(o);
    const auto q = det.detect(img);
    ASSERT_TRUE(q) << shift;
    EXPECT_LT(q->fill, 0.95) << "the held workpiece hides part of the plate";
    const Eigen::Isometry3d X_CW = X_WC.inverse();
    for (const auto& c : {Eigen::Vector2d(-1, -1), {1, -1}, {1, 1}, {-1, 1}}) {
      const Eigen::Vector3d p =
          X_CW * (plate.X_WTop() * Eigen::Vector3d(0.5 * c.x() * plate.size_m.x(),
                                                   0.5 * c.y() * plate.size_m.y(), 0));
      const cv::Point2d t(k.fx * p.x() / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy);
      double best = 1e9;
      for (const auto& d : q->corners) best = std::min(best, std::hypot(d.x - t.x, d.y - t.y));
      EXPECT_LT(best, 0.35) << shift << " " << t;
    }
  }
}

TEST(QuadrangleDetector, TheWindowOfTheLastFaceFindsTheSameCornersAndAMovedFaceIsFoundAgain) {
  QuadrangleOptions o;
  o.band = {200.0, 250.0, 0.4, 0.1, 1.0};
  QuadrangleDetector det(o);
  const auto draw = [](int du) {
    cv::Mat img(480, 640, CV_8UC3, cv::Scalar(120, 125, 128));
    const std::vector<cv::Point> pts = {{(231 + du) * 16, 151 * 16},
                                        {(402 + du) * 16, 163 * 16},
                                        {(391 + du) * 16, 322 * 16},
                                        {(218 + du) * 16, 301 * 16}};
    cv::fillConvexPoly(img, pts, cv::Scalar(200, 80, 30), cv::LINE_AA, 4);
    return img;
  };
  const cv::Mat a = draw(0);
  const auto full = det.detect(a);      // the whole frame
  const auto windowed = det.detect(a);  // the last face's window
  ASSERT_TRUE(full && windowed);
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(windowed->corners[k].x, full->corners[k].x, 1e-9);
    EXPECT_NEAR(windowed->corners[k].y, full->corners[k].y, 1e-9);
  }
  // Moved by 150 px: out of the window, found in the whole frame.
  const auto moved = det.detect(draw(150));
  ASSERT_TRUE(moved);
  EXPECT_NEAR(moved->corners[0].x, full->corners[0].x + 150.0, 0.3);
}

TEST(QuadrangleDetector, NoFaceNoQuadrangle) {
  QuadrangleOptions o;
  o.band = {200.0, 250.0, 0.4, 0.1, 1.0};
  QuadrangleDetector det(o);
  const cv::Mat grey(480, 640, CV_8UC3, cv::Scalar(120, 125, 128));
  EXPECT_FALSE(det.detect(grey));
}

}  // namespace
}  // namespace mmh::perception
