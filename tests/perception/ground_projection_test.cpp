#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
// OpenCV's Eigen bridge needs Eigen first.
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "mmh/common/geometry.hpp"
#include "mmh/perception/ground_projection.hpp"

namespace mmh::perception {
namespace {

CameraIntrinsics wide640() {
  CameraIntrinsics k;
  k.width = 640;
  k.height = 480;
  k.fx = k.fy = 320.0 / std::tan(deg2rad(24.0));
  k.cx = 320;
  k.cy = 240;
  return k;
}

/// The paper's navigation pose: 1.785 m up, pitched 62 deg down.
Eigen::Isometry3d navPose(double roll_deg = 0, double yaw_deg = 0) {
  return makePose({0.4, 0.0, 1.785}, deg2rad(roll_deg), deg2rad(62.0), deg2rad(yaw_deg)) *
         opticalInBody();
}

/// Pixel -> floor by our model, floor -> pixel by OpenCV's projectPoints: the floor points must
/// reproject onto the pixels, i.e. the two models agree. Checked as a floor distance (mm).
double worstRoundTripMm(const CameraIntrinsics& k, const Eigen::Isometry3d& X_BC) {
  const GroundProjector proj(k, X_BC);
  const Eigen::Isometry3d X_CB = X_BC.inverse();
  cv::Mat R, rvec, tvec;
  cv::eigen2cv(Eigen::Matrix3d(X_CB.linear()), R);
  cv::Rodrigues(R, rvec);
  cv::eigen2cv(Eigen::Vector3d(X_CB.translation()), tvec);
  const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  std::vector<double> dist(k.distortion.begin(), k.distortion.end());
  double worst = 0.0;
  int n = 0;
  for (int v = 0; v <= k.height; v += 20) {
    for (int u = 0; u <= k.width; u += 20) {
      const auto q = proj.pixelToGround({static_cast<double>(u), static_cast<double>(v)});
      if (!q) continue;
      std::vector<cv::Point3d> obj{{q->x(), q->y(), 0.0}};
      std::vector<cv::Point2d> img;
      cv::projectPoints(obj, rvec, tvec, K, dist, img);
      // Distance on the floor between q and the floor point of OpenCV's pixel.
      const auto q2 = proj.pixelToGround(img[0]);
      EXPECT_TRUE(q2.has_value());
      const double pixel_err = std::hypot(img[0].x - u, img[0].y - v);
      EXPECT_LT(pixel_err, 1e-3) << "u " << u << " v " << v;
      // The floor distance that one pixel error would make here bounds the floor error.
      const auto q_du = proj.pixelToGround({u + 1.0, static_cast<double>(v)});
      const auto q_dv = proj.pixelToGround({static_cast<double>(u), v + 1.0});
      const double m_per_px = std::max((*q_du - *q).norm(), (*q_dv - *q).norm());
      worst = std::max(worst, 1e3 * pixel_err * m_per_px);
      ++n;
    }
  }
  EXPECT_GT(n, 500);
  return worst;
}

TEST(GroundProjection, ExactModelAgreesWithProjectPoints) {
  EXPECT_LT(worstRoundTripMm(wide640(), navPose()), 1.0);
}

TEST(GroundProjection, ExactModelWithRollYawZoomAndDistortion) {
  CameraIntrinsics k = wide640();
  k.fx *= 1.5;
  k.fy *= 1.5;
  k.distortion = {-0.12, 0.03, 0.001, -0.0015, 0.0};
  EXPECT_LT(worstRoundTripMm(k, navPose(4.0, -10.0)), 1.0);
  // Looking straight down (the docking view).
  EXPECT_LT(worstRoundTripMm(k, makePose({0, -0.5, 1.4}, 0, deg2rad(90), 0) * opticalInBody()),
            1.0);
}

TEST(GroundProjection, HandComputedCentrePixel) {
  // The principal ray meets the floor E / tan(62 deg) ahead of the camera.
  const GroundProjector proj(wide640(), navPose());
  const auto q = proj.pixelToGround({320, 240});
  ASSERT_TRUE(q);
  EXPECT_NEAR(q->x(), 0.4 + 1.785 / std::tan(deg2rad(62)), 1e-9);
  EXPECT_NEAR(q->y(), 0.0, 1e-9);
  EXPECT_FALSE(proj.pixelToGround({320, -2000}).has_value());  // above the horizon
}

TEST(GroundProjection, PaperModelIsExactOnTheCentreLinesAndWrongAtTheCorners) {
  const GroundProjector exact(wide640(), navPose());
  const GroundProjector paper(wide640(), navPose(), ProjectionModel::kPaper);
  // Centre row and centre column: eqs. (1)-(4) are exact.
  for (int u = 0; u <= 640; u += 40) {
    EXPECT_LT(
        (*exact.pixelToGround({double(u), 240}) - *paper.pixelToGround({double(u), 240})).norm(),
        1e-9);
  }
  for (int v = 0; v <= 480; v += 40) {
    EXPECT_LT(
        (*exact.pixelToGround({320, double(v)}) - *paper.pixelToGround({320, double(v)})).norm(),
        1e-9);
  }
  // Corners: the lateral error of eq. (4) grows to about 0.19 m at the far corners and the sign
  // of the error flips between near and far rows.
  double worst = 0.0;
  for (const cv::Point2d c :
       {cv::Point2d(0, 0), cv::Point2d(640, 0), cv::Point2d(0, 480), cv::Point2d(640, 480)}) {
    const Eigen::Vector2d e = *exact.pixelToGround(c), p = *paper.pixelToGround(c);
    EXPECT_NEAR(e.x(), p.x(), 1e-9);  // eqs. (1)-(2) do not depend on u
    worst = std::max(worst, std::abs(e.y() - p.y()));
  }
  EXPECT_GT(worst, 0.15);
  EXPECT_LT(worst, 0.25);
  RecordProperty("paper_corner_error_m", std::to_string(worst));
}

TEST(GroundProjection, PolygonCentroid) {
  const std::vector<Eigen::Vector2d> tri{{0, 0}, {3, 0}, {0, 3}};
  EXPECT_TRUE(polygonCentroid(tri).isApprox(Eigen::Vector2d(1, 1)));
  const std::vector<Eigen::Vector2d> rect{{1, 1}, {1, 2}, {5, 2}, {5, 1}};  // clockwise
  EXPECT_TRUE(polygonCentroid(rect).isApprox(Eigen::Vector2d(3, 1.5)));
}

TEST(GroundProjection, PolygonLengthWidthOfRectanglesAndADisc) {
  // A 0.30 x 0.05 m strip, rotated by 35 deg and moved far from the origin, both orientations.
  const double c = std::cos(0.61), s = std::sin(0.61);
  std::vector<Eigen::Vector2d> strip;
  for (const auto& p : {Eigen::Vector2d(-0.15, -0.025), Eigen::Vector2d(0.15, -0.025),
                        Eigen::Vector2d(0.15, 0.025), Eigen::Vector2d(-0.15, 0.025)}) {
    strip.emplace_back(12.0 + c * p.x() - s * p.y(), -7.0 + s * p.x() + c * p.y());
  }
  Eigen::Vector2d lw = polygonLengthWidth(strip);
  EXPECT_NEAR(lw.x(), 0.30, 1e-9);
  EXPECT_NEAR(lw.y(), 0.05, 1e-9);
  std::reverse(strip.begin(), strip.end());
  lw = polygonLengthWidth(strip);
  EXPECT_NEAR(lw.x(), 0.30, 1e-9);
  EXPECT_NEAR(lw.y(), 0.05, 1e-9);
  // A disc of radius r: second moment r^2 / 4 per area, so sqrt(12 r^2 / 4) = sqrt(3) r each way.
  std::vector<Eigen::Vector2d> disc;
  for (int k = 0; k < 2000; ++k) {
    disc.emplace_back(0.1 * std::cos(k * 2 * kPi / 2000), 0.1 * std::sin(k * 2 * kPi / 2000));
  }
  lw = polygonLengthWidth(disc);
  EXPECT_NEAR(lw.x(), std::sqrt(3.0) * 0.1, 1e-5);
  EXPECT_NEAR(lw.y(), std::sqrt(3.0) * 0.1, 1e-5);
  EXPECT_EQ(polygonLengthWidth({{0, 0}, {1, 1}}), Eigen::Vector2d(0, 0));
}

}  // namespace
}  // namespace mmh::perception
