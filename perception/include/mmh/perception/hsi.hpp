#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "mmh/common/config.hpp"

namespace mmh::perception {

/// The paper's HSI (Gonzalez-Woods): H in [0, 360) deg, S and I in [0, 1]. Not OpenCV's HSV.
struct Hsi {
  double h_deg = 0.0;  ///< undefined (0) when R = G = B
  double s = 0.0;
  double i = 0.0;
};

/// Reference conversion with the textbook acos formula; R, G, B in [0, 255].
Hsi rgbToHsi(double r, double g, double b);

/// Converts a BGR image to three float planes H (deg), S, I (for display and background models).
void bgrToHsi(const cv::Mat& bgr, cv::Mat& hsi32f);

/// A colour class as a box in HSI: hue interval [hue_min_deg, hue_max_deg] read counter-clockwise,
/// so 340..20 wraps through 0; saturation above `sat_min`; intensity within [int_min, int_max].
struct HsiBand {
  double hue_min_deg = 5.0;  ///< defaults: the orange of the marks (config/perception.yaml)
  double hue_max_deg = 45.0;
  double sat_min = 0.40;
  double int_min = 0.10;
  double int_max = 1.0;

  /// Empty when valid, else what is wrong.
  std::string validate() const;
  bool contains(const Hsi& p) const;
};

/// Reads a band: `hue_min_deg`, `hue_max_deg`, `sat_min`, `int_min`, `int_max` (InputError when
/// invalid, naming the key).
HsiBand loadHsiBand(const ConfigNode& node);

/// The paper's weighted average filter: the 3x3 kernel [1 2 1; 2 4 2; 1 2 1] / 16.
void weightedAverageFilter(const cv::Mat& src, cv::Mat& dst);

/// mask = (hue band) AND (saturation band) AND (intensity band), 255 where inside. Exact HSI tests
/// without trigonometry: the hue interval becomes two cross-product signs on the chromaticity
/// vector (2R - G - B, sqrt(3) (G - B)), saturation becomes 3 min < (1 - s_min) (R + G + B).
void thresholdHsi(const cv::Mat& bgr, const HsiBand& band, cv::Mat& mask);

}  // namespace mmh::perception
