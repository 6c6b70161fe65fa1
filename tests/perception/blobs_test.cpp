#include "mmh/perception/blobs.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "mmh/common/geometry.hpp"

namespace mmh::perception {
namespace {

std::vector<Blob> blobsOf(const cv::Mat& mask) {
  cv::Mat labels;
  return extractBlobs(mask, BlobOptions{}, labels);
}

cv::Mat rotatedRect(double w, double h, double angle_deg) {
  cv::Mat m(400, 400, CV_8UC1, cv::Scalar(0));
  cv::RotatedRect r(cv::Point2f(200, 200), cv::Size2f(static_cast<float>(w), static_cast<float>(h)),
                    static_cast<float>(angle_deg));
  cv::Point2f pts[4];
  r.points(pts);
  std::vector<cv::Point> poly(pts, pts + 4);
  cv::fillConvexPoly(m, poly, 255);
  return m;
}

TEST(Blobs, RotatedRectangleAreaAxisAspect) {
  const cv::Mat m = rotatedRect(160, 32, 30);
  const auto blobs = blobsOf(m);
  ASSERT_EQ(blobs.size(), 1u);
  const Blob& b = blobs[0];
  EXPECT_EQ(b.area_px, cv::countNonZero(m));
  // Drawn pixels cover the rectangle plus about half a pixel all round.
  EXPECT_NEAR(b.area_px, 160 * 32 + 0.5 * 2 * (160 + 32), 0.01 * 160 * 32);
  EXPECT_NEAR(b.cog_px.x, 200, 0.5);
  EXPECT_NEAR(b.cog_px.y, 200, 0.5);
  // Image v points down, so an angle of +30 deg in OpenCV's drawing is +30 deg from +u towards +v.
  EXPECT_NEAR(rad2deg(b.axis_angle_rad), 30.0, 0.5);
  EXPECT_NEAR(b.aspect_ratio, 5.0, 0.2);
  EXPECT_NEAR(b.major_length_px, 160, 3);
  EXPECT_EQ(b.holes, 0);
  // Roundness of a 5:1 rectangle: 4 pi 5 / 12^2 = 0.436.
  EXPECT_NEAR(b.roundness, 4 * kPi * 5 / 144.0, 0.05);
}

TEST(Blobs, DiscSquareAndRingRoundnessAndHoles) {
  cv::Mat disc(300, 300, CV_8UC1, cv::Scalar(0));
  cv::circle(disc, {150, 150}, 60, 255, cv::FILLED);
  auto b = blobsOf(disc);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_NEAR(b[0].area_px, kPi * 60 * 60, 0.02 * kPi * 3600);
  EXPECT_NEAR(b[0].roundness, 1.0, 0.04);
  EXPECT_EQ(b[0].holes, 0);

  cv::Mat square(300, 300, CV_8UC1, cv::Scalar(0));
  cv::rectangle(square, cv::Rect(100, 100, 80, 80), 255, cv::FILLED);
  b = blobsOf(square);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].area_px, 6400);
  EXPECT_NEAR(b[0].roundness, kPi / 4, 0.03);
  EXPECT_NEAR(b[0].aspect_ratio, 1.0, 1e-6);

  cv::Mat ring(300, 300, CV_8UC1, cv::Scalar(0));
  cv::circle(ring, {150, 150}, 60, 255, cv::FILLED);
  cv::circle(ring, {150, 150}, 30, 0, cv::FILLED);
  b = blobsOf(ring);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].holes, 1);
  EXPECT_NEAR(b[0].area_px, kPi * (3600 - 900), 0.03 * kPi * 2700);
  EXPECT_GT(b[0].roundness, 0.9);
}

TEST(Blobs, CountsSeveralHolesAndIgnoresSpecks) {
  cv::Mat m(200, 300, CV_8UC1, cv::Scalar(0));
  cv::rectangle(m, cv::Rect(20, 20, 260, 160), 255, cv::FILLED);
  cv::circle(m, {80, 100}, 20, 0, cv::FILLED);
  cv::circle(m, {150, 100}, 20, 0, cv::FILLED);
  cv::circle(m, {220, 100}, 20, 0, cv::FILLED);
  m.at<uint8_t>(40, 40) = 0;  // a one-pixel gap is noise, not a hole
  const auto b = blobsOf(m);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].holes, 3);
}

TEST(Blobs, HolesSmallerThanTheirShareOfTheOutlineAreScuffsNotHoles) {
  // A ring (outer 40, inner 20 px: the hole 1257 px of the 5027 px disc, 25%) bitten by three
  // scuff holes of r 4 px (~50 px each, 1%): with min_hole_share 0.08 only the ring's hole counts,
  // and it is the largest.
  cv::Mat m(120, 120, CV_8UC1, cv::Scalar(0));
  cv::circle(m, {60, 60}, 40, 255, cv::FILLED);
  cv::circle(m, {60, 60}, 20, 0, cv::FILLED);
  for (const cv::Point c : {cv::Point(60, 30), cv::Point(90, 60), cv::Point(60, 90)}) {
    cv::circle(m, c, 4, 0, cv::FILLED);
  }
  cv::Mat labels;
  BlobOptions o;
  EXPECT_EQ(extractBlobs(m, o, labels).at(0).holes, 4);
  o.min_hole_share = 0.08;
  const auto b = extractBlobs(m, o, labels);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].holes, 1);
  EXPECT_NEAR(b[0].largest_hole_px, kPi * 20 * 20, 0.05 * kPi * 20 * 20);
}

TEST(Blobs, TheRoundnessOfADiscBittenAtItsEdgeIsTakenOnItsHull) {
  // A disc of r 40 px with eight notches of r 6 px bitten into its edge: on the outline the
  // notches lengthen the perimeter, on the convex hull they do not (hand: 4 pi A / P^2 with the
  // hull's perimeter ~ 2 pi 40 and the area less the notches' insides, > 0.85).
  cv::Mat m(120, 120, CV_8UC1, cv::Scalar(0));
  cv::circle(m, {60, 60}, 40, 255, cv::FILLED);
  for (int i = 0; i < 8; ++i) {
    const double a = i * kPi / 4;
    cv::circle(m,
               {static_cast<int>(60 + 40 * std::cos(a)), static_cast<int>(60 + 40 * std::sin(a))},
               6, 0, cv::FILLED);
  }
  const auto b = blobsOf(m);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_GT(b[0].roundness, 0.85);
  EXPECT_LT(b[0].roundness, 1.0);
}

TEST(Blobs, EightConnectivityJoinsDiagonalNeighbours) {
  cv::Mat m(100, 100, CV_8UC1, cv::Scalar(0));
  cv::rectangle(m, cv::Rect(10, 10, 10, 10), 255, cv::FILLED);
  cv::rectangle(m, cv::Rect(20, 20, 10, 10), 255, cv::FILLED);  // touches only at a corner
  cv::rectangle(m, cv::Rect(60, 60, 10, 10), 255, cv::FILLED);
  const auto b = blobsOf(m);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0].area_px + b[1].area_px, 300);
}

TEST(Blobs, SmallRegionsAreDropped) {
  cv::Mat m(100, 100, CV_8UC1, cv::Scalar(0));
  cv::rectangle(m, cv::Rect(10, 10, 5, 5), 255, cv::FILLED);
  EXPECT_TRUE(blobsOf(m).empty());
}

TEST(Blobs, AreasCentresAndHolesAreOpenCvsOnRandomMasks) {
  // Noise, discs, rings with islands in their holes, regions reaching into others' boxes: each
  // blob (an island in a hole is not one) its area, box and centre against
  // cv::connectedComponentsWithStats (8-connected), its holes against the 4-connected background
  // components of its own pixels that do not reach the outside.
  for (const uint64_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    cv::Mat noise(120, 203, CV_32F);
    cv::theRNG().state = seed;
    cv::randu(noise, 0.0, 1.0);
    cv::Mat m = noise < 0.3;
    cv::circle(m, {50, 60}, 30, 255, cv::FILLED);
    cv::circle(m, {50, 60}, 14, 0, cv::FILLED);
    cv::circle(m, {50, 60}, 5, 255, cv::FILLED);  // an island in the ring's hole
    cv::rectangle(m, {120, 10}, {190, 100}, 255, cv::FILLED);
    for (int i = 0; i < 12; ++i) {
      cv::circle(m, {130 + 5 * i, 20 + 7 * i}, 1 + i % 3, 0, cv::FILLED);
    }
    BlobOptions options;
    options.min_area_px = 1;
    options.min_hole_area_px = 1;
    cv::Mat scratch, labels, stats, centres;
    const auto blobs = extractBlobs(m, options, scratch);
    const int n = cv::connectedComponentsWithStats(m, labels, stats, centres, 8, CV_32S);
    // Every region is a blob but those inside another's hole (the outer borders are traced).
    EXPECT_LE(static_cast<int>(blobs.size()), n - 1);
    EXPECT_GT(static_cast<int>(blobs.size()), (n - 1) * 9 / 10);
    int with_holes = 0;
    for (const Blob& b : blobs) {
      const cv::Point p = b.contour.at(0);
      const int l = labels.at<int>(p);
      EXPECT_EQ(b.area_px, stats.at<int>(l, cv::CC_STAT_AREA));
      EXPECT_EQ(
          b.bbox,
          cv::Rect(stats.at<int>(l, cv::CC_STAT_LEFT), stats.at<int>(l, cv::CC_STAT_TOP),
                   stats.at<int>(l, cv::CC_STAT_WIDTH), stats.at<int>(l, cv::CC_STAT_HEIGHT)));
      EXPECT_NEAR(b.cog_px.x, centres.at<double>(l, 0), 1e-9);
      EXPECT_NEAR(b.cog_px.y, centres.at<double>(l, 1), 1e-9);
      cv::Mat own = cv::Mat::zeros(b.bbox.height + 2, b.bbox.width + 2, CV_8UC1);
      cv::Mat inside = labels(b.bbox) == l;
      inside.copyTo(own(cv::Rect(1, 1, b.bbox.width, b.bbox.height)));
      cv::Mat background = own == 0, bg_labels;
      const int nb = cv::connectedComponents(background, bg_labels, 4, CV_32S);
      const int outside = bg_labels.at<int>(0, 0);
      EXPECT_EQ(b.holes, nb - 1 - (outside > 0 ? 1 : 0));
      with_holes += b.holes > 0;
    }
    EXPECT_GT(with_holes, 2);
  }
}

}  // namespace
}  // namespace mmh::perception
