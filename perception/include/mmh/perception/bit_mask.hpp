#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace mmh::perception {

/// A binary image, one bit per pixel: each row in whole 64-bit words, bit i of a row's word j is
/// column 64 j + i. The bits past the last column are always zero. A mark mask is mostly empty
/// and its morphology is a few shifts and ANDs per 64 pixels this way, where a byte image needs a
/// min or max per pixel.
class BitMask {
 public:
  void create(int rows, int cols);
  int rows() const { return rows_; }
  int cols() const { return cols_; }
  int wordsPerRow() const { return words_per_row_; }
  uint64_t* row(int v) { return words_.data() + static_cast<std::size_t>(v) * words_per_row_; }
  const uint64_t* row(int v) const {
    return words_.data() + static_cast<std::size_t>(v) * words_per_row_;
  }
  /// The bits of the last word of a row that are past the last column (zero when the width is
  /// a multiple of 64).
  uint64_t padBits() const { return pad_; }

 private:
  int rows_ = 0, cols_ = 0, words_per_row_ = 0;
  uint64_t pad_ = 0;
  std::vector<uint64_t> words_;
};

/// One row's words: bit x of w set when (p[x] & bits) != 0, for x < width (bits = 0xFF: any
/// nonzero byte); the words past the width clear.
void packRow(const uint8_t* p, uint8_t bits, uint64_t* w, int width);
/// bits = (mask != 0) for a CV_8UC1 mask.
void packNonzero(const cv::Mat& mask, BitMask& bits);
/// bits = ((classes & bit) != 0) for a CV_8UC1 image of class bytes; `bit` a single bit.
void packClassBit(const cv::Mat& classes, uint8_t bit, BitMask& bits);
/// mask = 255 where the bit is set, else 0 (CV_8UC1, the bits' size).
void unpackBits(const BitMask& bits, cv::Mat& mask);
/// out = a | b (the same size; out may be a or b).
void orBits(const BitMask& a, const BitMask& b, BitMask& out);

/// unpackBits into one image frame after frame, writing only the 64-pixel words that are set now
/// or were set in the last unpack (a mark mask is mostly empty: its zero words stay written).
/// Its image must not be written by anyone else.
class MaskUnpacker {
 public:
  const cv::Mat& unpack(const BitMask& bits);
  const cv::Mat& image() const { return image_; }

 private:
  cv::Mat image_;
  std::vector<uint8_t> written_;  ///< per word of the last unpack: set bits written (not zero)
};

/// Erosion and dilation by a k x k square (k odd), as cv::erode / cv::dilate with cv::MORPH_RECT
/// and their default border: pixels outside the image never count. src and dst differ.
void erodeBits(const BitMask& src, int k, BitMask& dst);
void dilateBits(const BitMask& src, int k, BitMask& dst);
/// Opening then closing (erode, dilate, dilate, erode) by a k x k square; `scratch` is working
/// space, reused between calls.
void openCloseBits(const BitMask& src, int k, BitMask& dst, BitMask& scratch);

}  // namespace mmh::perception
