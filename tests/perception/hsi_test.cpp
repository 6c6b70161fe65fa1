#include "mmh/perception/hsi.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

namespace mmh::perception {
namespace {

TEST(Hsi, HandComputedPixels) {
  // Primaries: H 0/120/240 deg, S 1, I 1/3.
  EXPECT_NEAR(rgbToHsi(255, 0, 0).h_deg, 0.0, 1e-9);
  EXPECT_NEAR(rgbToHsi(0, 255, 0).h_deg, 120.0, 1e-9);
  EXPECT_NEAR(rgbToHsi(0, 0, 255).h_deg, 240.0, 1e-9);
  EXPECT_NEAR(rgbToHsi(255, 0, 0).s, 1.0, 1e-12);
  EXPECT_NEAR(rgbToHsi(255, 0, 0).i, 1.0 / 3.0, 1e-12);
  // Orange (255, 128, 0): theta = acos(191 / sqrt(127^2 + 255 * 128)) = 30.1297 deg.
  const Hsi o = rgbToHsi(255, 128, 0);
  EXPECT_NEAR(o.h_deg, 30.1297, 1e-3);
  EXPECT_NEAR(o.s, 1.0, 1e-12);
  EXPECT_NEAR(o.i, 383.0 / 765.0, 1e-12);
  // (100, 150, 200): theta = acos(-75 / sqrt(7500)) = 150 deg, B > G so H = 210 deg.
  const Hsi b = rgbToHsi(100, 150, 200);
  EXPECT_NEAR(b.h_deg, 210.0, 1e-9);
  EXPECT_NEAR(b.s, 1.0 - 300.0 / 450.0, 1e-12);
  EXPECT_NEAR(b.i, 450.0 / 765.0, 1e-12);
  // Grey: no saturation, hue undefined (0).
  EXPECT_NEAR(rgbToHsi(90, 90, 90).s, 0.0, 1e-12);
}

/// The trigonometry-free threshold agrees with the acos-based HSI for every pixel not within a
/// hair of a band edge, including a hue band that wraps through 0 and one wider than 180 deg.
void expectThresholdMatchesReference(const HsiBand& band) {
  cv::Mat img(64, 512, CV_8UC3);
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> u(0, 255);
  for (int v = 0; v < img.rows; ++v) {
    for (int x = 0; x < img.cols; ++x)
      img.at<cv::Vec3b>(v, x) =
          cv::Vec3b(cv::saturate_cast<uchar>(u(rng)), cv::saturate_cast<uchar>(u(rng)),
                    cv::saturate_cast<uchar>(u(rng)));
  }
  cv::Mat mask;
  thresholdHsi(img, band, mask);
  int checked = 0, positives = 0;
  for (int v = 0; v < img.rows; ++v) {
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(v, x);
      const Hsi h = rgbToHsi(p[2], p[1], p[0]);
      const auto near = [](double a, double b) {
        double d = std::fmod(std::abs(a - b), 360.0);
        return std::min(d, 360.0 - d) < 0.2;
      };
      if (near(h.h_deg, band.hue_min_deg) || near(h.h_deg, band.hue_max_deg) ||
          std::abs(h.s - band.sat_min) < 2e-3 || std::abs(h.i - band.int_min) < 2e-3 ||
          std::abs(h.i - band.int_max) < 2e-3) {
        continue;
      }
      ++checked;
      const bool expected = band.contains(h);
      positives += expected;
      ASSERT_EQ(mask.at<uint8_t>(v, x) != 0, expected)
          << "RGB " << int(p[2]) << "," << int(p[1]) << "," << int(p[0]) << " H " << h.h_deg
          << " S " << h.s << " I " << h.i;
    }
  }
  EXPECT_GT(checked, 30000);
  EXPECT_GT(positives, 100);
}

TEST(Hsi, ThresholdMatchesReferenceOrange) {
  expectThresholdMatchesReference({5, 45, 0.4, 0.1, 1.0});
}
TEST(Hsi, ThresholdMatchesReferenceWrappingRed) {
  expectThresholdMatchesReference({340, 20, 0.3, 0.0, 0.9});
}
TEST(Hsi, ThresholdMatchesReferenceWideBand) {
  expectThresholdMatchesReference({100, 330, 0.2, 0.05, 1.0});
}

TEST(Hsi, BgrToHsiPlanes) {
  cv::Mat img(1, 2, CV_8UC3);
  img.at<cv::Vec3b>(0, 0) = cv::Vec3b(0, 128, 255);  // BGR of orange
  img.at<cv::Vec3b>(0, 1) = cv::Vec3b(200, 150, 100);
  cv::Mat hsi;
  bgrToHsi(img, hsi);
  EXPECT_NEAR(hsi.at<cv::Vec3f>(0, 0)[0], 30.1297, 1e-3);
  EXPECT_NEAR(hsi.at<cv::Vec3f>(0, 1)[0], 210.0, 1e-3);
}

TEST(WeightedAverageFilter, ImpulseResponseIsTheKernel) {
  // An impulse of 160 spreads as [1 2 1; 2 4 2; 1 2 1] / 16: 40 at the centre, 20 beside, 10
  // diagonal.
  cv::Mat img(5, 5, CV_8UC1, cv::Scalar(0));
  img.at<uint8_t>(2, 2) = 160;
  cv::Mat out;
  weightedAverageFilter(img, out);
  EXPECT_EQ(out.at<uint8_t>(2, 2), 40);
  EXPECT_EQ(out.at<uint8_t>(1, 2), 20);
  EXPECT_EQ(out.at<uint8_t>(2, 3), 20);
  EXPECT_EQ(out.at<uint8_t>(1, 1), 10);
  EXPECT_EQ(out.at<uint8_t>(3, 3), 10);
  EXPECT_EQ(out.at<uint8_t>(0, 0), 0);
}

}  // namespace
}  // namespace mmh::perception
