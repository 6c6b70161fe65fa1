#pragma once

#include <algorithm>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "mmh/perception/bit_mask.hpp"
#include "mmh/perception/hsi.hpp"

namespace mmh::perception {

/// The bits of a pixel's class byte (classifyPixels).
enum PixelClassBit : uint8_t {
  kFloorPixel = 1,  ///< floor under the floor model (its 5-bit RGB table)
  kMarkPixel = 2,   ///< inside the marks' HSI band (the exact test)
};

/// The marks' HSI band as integer tests on R, G, B (what thresholdHsi does per pixel): the hue
/// interval as two cross-product signs on the chromaticity vector (2R - G - B, G - B), saturation
/// as 3 min < (1 - s_min) (R + G + B), intensity as a band of R + G + B.
class MarkBandTest {
 public:
  explicit MarkBandTest(const HsiBand& band);
  bool contains(int32_t b, int32_t g, int32_t r) const {
    const int32_t sum = r + g + b;
    const int32_t mn = std::min(r, std::min(g, b));
    if (3 * mn * 1024 >= sat_k_ * sum || sum < sum_lo_ || sum > sum_hi_) return false;
    const int32_t a = 2 * r - g - b, bb = g - b;
    const bool hue_in = (lo_b_ * bb - lo_a_ * a >= 0) && (hi_a_ * a - hi_b_ * bb >= 0);
    return hue_in != invert_;
  }
  /// For the RGB box [r0, r0 + n) x [g0, g0 + n) x [b0, b0 + n): 1 when every colour in it passes,
  /// 0 when none does, -1 when it cannot tell (the band's boundary may cross the box). Exact bounds
  /// of each linear test over the box's corners; the saturation test's function is convex, so its
  /// maximum is at a corner and a lower bound comes from the box's least sum and largest minimum.
  int boxVerdict(int r0, int g0, int b0, int n) const;

 private:
  int32_t lo_a_ = 0, lo_b_ = 0, hi_a_ = 0, hi_b_ = 0, sat_k_ = 0, sum_lo_ = 0, sum_hi_ = 0;
  bool invert_ = false;  ///< the band is wider than 180 deg: its complement is tested
};

/// One table over the floor model's 5-bit RGB cells (FloorModel::cellOf) that classifies floor and
/// mark colour at once: the floor bit as the floor model's table says, and for the mark band
/// whether the whole cell is inside, outside, or crossed by the band's boundary (then the pixel
/// gets the exact test, so the mark mask is the same as thresholdHsi's, pixel for pixel).
class PixelClassTable {
 public:
  static constexpr uint8_t kMarkUnsure = 4;  ///< table only: the cell needs the exact test

  explicit PixelClassTable(const HsiBand& band);
  /// Folds a floor table (FloorModel::table(), kTableCells bytes, nonzero = floor) into the table;
  /// nullptr: no pixel is floor. `revision` names the table folded in (FloorModel::revision()).
  void setFloor(const uint8_t* floor_table, uint64_t revision);
  uint64_t floorRevision() const { return floor_revision_; }
  const uint8_t* data() const { return table_.data(); }
  const MarkBandTest& band() const { return test_; }

 private:
  MarkBandTest test_;
  std::vector<uint8_t> mark_;   ///< per cell: kMarkPixel, 0 or kMarkUnsure
  std::vector<uint8_t> table_;  ///< mark_ | floor bit
  uint64_t floor_revision_ = 0;
};

/// The fused first pass over a BGR frame: the paper's weighted average filter (3x3 [1 2 1]^T
/// [1 2 1] / 16, borders replicated, rounded as cv::GaussianBlur rounds: the same bytes) into
/// `filtered`, and per pixel of the filtered frame its class byte (PixelClassBit) into `classes`.
/// A submatrix (a window of a frame) is filtered with its real neighbours outside it, as
/// cv::GaussianBlur filters one.
/// `filter` false: no filter (`filtered` is a copy of `bgr`; the raw pixels are classified).
/// `mark_bits`: also the kMarkPixel bits of `classes`, packed row by row while each row is hot.
void classifyPixels(const cv::Mat& bgr, const PixelClassTable& table, cv::Mat& filtered,
                    cv::Mat& classes, bool filter = true, BitMask* mark_bits = nullptr);

/// 255 where (classes & bit) != 0, else 0.
void classMask(const cv::Mat& classes, uint8_t bit, cv::Mat& mask);

/// The smallest box holding every nonzero pixel of a CV_8UC1 image (empty when there is none).
cv::Rect nonzeroBox(const cv::Mat& mask);

/// Binary morphology with a k x k square (k odd), the same bytes as cv::erode / cv::dilate /
/// cv::morphologyEx with cv::MORPH_RECT and their default border (pixels outside the image never
/// count) on a 0 / 255 mask (any nonzero is set; the output is 0 / 255). Done on the mask's bits
/// (BitMask).
void erodeSquare(const cv::Mat& src, int k, cv::Mat& dst);
void dilateSquare(const cv::Mat& src, int k, cv::Mat& dst);
/// Opening then closing (erode, dilate, dilate, erode): what the landmark pipeline does.
void openCloseSquare(const cv::Mat& mask, int k, cv::Mat& dst);

class FloorModel;

/// The mark-colour mask as every detector of the marks and the workpiece makes it (§III.A): the
/// fused pass (filter, the band, and the floor when a floor model is given), then opening and
/// closing with a square of morph_kernel_px (odd). Holds its scratch images.
class BandSegmenter {
 public:
  /// `weighted_average` false: the raw frame is classified.
  BandSegmenter(const HsiBand& band, int morph_kernel_px, bool weighted_average = true);
  /// The mask of `bgr` (a window of a frame reads its real neighbours); `floor`: the floor model
  /// whose table the pass folds in (classes()' floor bits), nullptr for none.
  const cv::Mat& segment(const cv::Mat& bgr, const FloorModel* floor = nullptr);
  const cv::Mat& mask() const { return mask_.image(); }
  /// The same as bits, one per pixel.
  const BitMask& bits() const { return bits_; }
  /// The band's pixels before the opening and closing (mask() when there is none).
  const cv::Mat& rawMask() const;
  const BitMask& rawBits() const { return raw_bits_; }
  const cv::Mat& filtered() const { return filtered_; }
  const cv::Mat& classes() const { return classes_; }
  /// The floor table revision (FloorModel::revision()) of classes()' floor bits.
  uint64_t floorRevision() const { return table_.floorRevision(); }

 private:
  PixelClassTable table_;
  int kernel_px_;
  bool filter_;
  cv::Mat filtered_, classes_;
  MaskUnpacker mask_;
  mutable cv::Mat raw_;  ///< raw_bits_ unpacked on demand
  mutable bool raw_unpacked_ = false;
  BitMask raw_bits_, bits_, scratch_bits_;
};

}  // namespace mmh::perception
