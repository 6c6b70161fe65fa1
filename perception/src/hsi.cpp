#include "mmh/perception/hsi.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>

#include "mmh/common/geometry.hpp"

namespace mmh::perception {

Hsi rgbToHsi(double r, double g, double b) {
  Hsi out;
  const double sum = r + g + b;
  out.i = sum / (3.0 * 255.0);
  if (sum <= 0.0) return out;
  out.s = 1.0 - 3.0 * std::min({r, g, b}) / sum;
  const double num = 0.5 * ((r - g) + (r - b));
  const double den = std::sqrt((r - g) * (r - g) + (r - b) * (g - b));
  if (den <= 1e-12) return out;  // grey: hue undefined
  const double theta = rad2deg(std::acos(std::clamp(num / den, -1.0, 1.0)));
  out.h_deg = (b <= g) ? theta : 360.0 - theta;
  if (out.h_deg >= 360.0) out.h_deg -= 360.0;
  return out;
}

void bgrToHsi(const cv::Mat& bgr, cv::Mat& hsi32f) {
  CV_Assert(bgr.type() == CV_8UC3);
  hsi32f.create(bgr.size(), CV_32FC3);
  for (int v = 0; v < bgr.rows; ++v) {
    const auto* src = bgr.ptr<cv::Vec3b>(v);
    auto* dst = hsi32f.ptr<cv::Vec3f>(v);
    for (int u = 0; u < bgr.cols; ++u) {
      const Hsi p = rgbToHsi(src[u][2], src[u][1], src[u][0]);
      dst[u] =
          cv::Vec3f(static_cast<float>(p.h_deg), static_cast<float>(p.s), static_cast<float>(p.i));
    }
  }
}

std::string HsiBand::validate() const {
  if (hue_min_deg < 0.0 || hue_min_deg >= 360.0) return "hue_min_deg must be in [0, 360)";
  if (hue_max_deg < 0.0 || hue_max_deg >= 360.0) return "hue_max_deg must be in [0, 360)";
  if (sat_min < 0.0 || sat_min >= 1.0) return "sat_min must be in [0, 1)";
  if (int_min < 0.0 || int_max > 1.0 || int_min >= int_max) {
    return "intensity band must satisfy 0 <= int_min < int_max <= 1";
  }
  return {};
}

namespace {
double ccwWidth(double from_deg, double to_deg) {
  double w = std::fmod(to_deg - from_deg, 360.0);
  return w < 0.0 ? w + 360.0 : w;
}
}  // namespace

bool HsiBand::contains(const Hsi& p) const {
  if (p.s <= sat_min || p.i < int_min || p.i > int_max) return false;
  return ccwWidth(hue_min_deg, p.h_deg) <= ccwWidth(hue_min_deg, hue_max_deg);
}

void weightedAverageFilter(const cv::Mat& src, cv::Mat& dst) {
  // For ksize 3 OpenCV uses the fixed binomial kernel [1 2 1] / 4 in each direction, which is
  // exactly the weighted average mask; it runs in fixed point with SIMD.
  cv::GaussianBlur(src, dst, cv::Size(3, 3), 0.0, 0.0, cv::BORDER_REPLICATE);
}

void thresholdHsi(const cv::Mat& bgr, const HsiBand& band, cv::Mat& mask) {
  CV_Assert(bgr.type() == CV_8UC3);
  mask.create(bgr.size(), CV_8UC1);
  // Chromaticity vector c = (a, b') with a = 2R - G - B, b' = sqrt(3) (G - B); its angle is the HSI
  // hue. Scaled to integers (x 2^10) so the loop vectorises.
  constexpr double kScale = 1024.0;
  const double sqrt3 = std::sqrt(3.0);
  const double w = ccwWidth(band.hue_min_deg, band.hue_max_deg);
  // For an interval wider than 180 deg, test the complement and invert.
  const bool invert = w > 180.0;
  const double lo = deg2rad(invert ? band.hue_max_deg : band.hue_min_deg);
  const double hi = deg2rad(invert ? band.hue_min_deg : band.hue_max_deg);
  // cross(dir_lo, c) >= 0  <=>  cos(lo) b' - sin(lo) a >= 0 ; cross(c, dir_hi) >= 0 likewise.
  const auto lo_b = static_cast<int32_t>(std::lround(std::cos(lo) * sqrt3 * kScale));
  const auto lo_a = static_cast<int32_t>(std::lround(std::sin(lo) * kScale));
  const auto hi_a = static_cast<int32_t>(std::lround(std::sin(hi) * kScale));
  const auto hi_b = static_cast<int32_t>(std::lround(std::cos(hi) * sqrt3 * kScale));
  const auto sat_k = static_cast<int32_t>(std::lround((1.0 - band.sat_min) * kScale));
  const auto sum_lo = static_cast<int32_t>(std::ceil(band.int_min * 765.0));
  const auto sum_hi = static_cast<int32_t>(std::floor(band.int_max * 765.0));
  const uint8_t in_val = invert ? 0 : 255;
  const uint8_t out_val = invert ? 255 : 0;
  const int cols = bgr.cols;
  for (int v = 0; v < bgr.rows; ++v) {
    const uint8_t* px = bgr.ptr<uint8_t>(v);
    uint8_t* out = mask.ptr<uint8_t>(v);
    for (int u = 0; u < cols; ++u) {
      const int32_t B = px[3 * u], G = px[3 * u + 1], R = px[3 * u + 2];
      const int32_t sum = R + G + B;
      const int32_t mn = std::min(R, std::min(G, B));
      // Most of a frame is grey floor: the saturation test alone rejects it.
      if (3 * mn * 1024 >= sat_k * sum || sum < sum_lo || sum > sum_hi) {
        out[u] = 0;
        continue;
      }
      const int32_t a = 2 * R - G - B;
      const int32_t b = G - B;
      const bool hue_in = (lo_b * b - lo_a * a >= 0) && (hi_a * a - hi_b * b >= 0);
      out[u] = hue_in ? in_val : out_val;
    }
  }
}

HsiBand loadHsiBand(const ConfigNode& node) {
  HsiBand b;
  b.hue_min_deg = node.number("hue_min_deg", 0.0, 359.999);
  b.hue_max_deg = node.number("hue_max_deg", 0.0, 359.999);
  b.sat_min = node.number("sat_min", 0.0, 0.999);
  b.int_min = node.number("int_min", 0.0, 1.0);
  b.int_max = node.number("int_max", 0.0, 1.0);
  if (const std::string err = b.validate(); !err.empty()) node.fail("int_min", err);
  return b;
}

}  // namespace mmh::perception
