#include "mmh/perception/pixel_classes.hpp"

#include <cmath>
#include <cstring>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "mmh/common/geometry.hpp"
#include "mmh/common/simd.hpp"
#include "mmh/perception/bit_mask.hpp"
#include "mmh/perception/floor_model.hpp"

namespace mmh::perception {

namespace {

double ccwWidth(double from_deg, double to_deg) {
  double w = std::fmod(to_deg - from_deg, 360.0);
  return w < 0.0 ? w + 360.0 : w;
}

constexpr int kCellBits = FloorModel::kTableBits;
constexpr int kCellShift = 8 - kCellBits;
constexpr int kCellSide = 1 << kCellShift;  // colours per channel in one cell
constexpr int kCells = FloorModel::kTableCells;
constexpr int kParallelPixels = 100000;  // a 320x320 window or more

}  // namespace

MarkBandTest::MarkBandTest(const HsiBand& band) {
  // Chromaticity vector c = (a, b') with a = 2R - G - B, b' = sqrt(3) (G - B); its angle is the HSI
  // hue. Scaled to integers (x 2^10).
  constexpr double kScale = 1024.0;
  const double sqrt3 = std::sqrt(3.0);
  const double w = ccwWidth(band.hue_min_deg, band.hue_max_deg);
  // For an interval wider than 180 deg, test the complement and invert.
  invert_ = w > 180.0;
  const double lo = deg2rad(invert_ ? band.hue_max_deg : band.hue_min_deg);
  const double hi = deg2rad(invert_ ? band.hue_min_deg : band.hue_max_deg);
  // cross(dir_lo, c) >= 0  <=>  cos(lo) b' - sin(lo) a >= 0 ; cross(c, dir_hi) >= 0 likewise.
  lo_b_ = static_cast<int32_t>(std::lround(std::cos(lo) * sqrt3 * kScale));
  lo_a_ = static_cast<int32_t>(std::lround(std::sin(lo) * kScale));
  hi_a_ = static_cast<int32_t>(std::lround(std::sin(hi) * kScale));
  hi_b_ = static_cast<int32_t>(std::lround(std::cos(hi) * sqrt3 * kScale));
  sat_k_ = static_cast<int32_t>(std::lround((1.0 - band.sat_min) * kScale));
  sum_lo_ = static_cast<int32_t>(std::ceil(band.int_min * 765.0));
  sum_hi_ = static_cast<int32_t>(std::floor(band.int_max * 765.0));
}

int MarkBandTest::boxVerdict(int r0, int g0, int b0, int n) const {
  const int m = n - 1;
  const int smin = r0 + g0 + b0, smax = smin + 3 * m;
  if (smax < sum_lo_ || smin > sum_hi_) return 0;
  const bool sum_all = smin >= sum_lo_ && smax <= sum_hi_;
  int64_t f_max = INT64_MIN, h1_min = INT64_MAX, h1_max = INT64_MIN, h2_min = INT64_MAX,
          h2_max = INT64_MIN;
  for (int corner = 0; corner < 8; ++corner) {
    const int64_t r = r0 + ((corner & 1) ? m : 0), g = g0 + ((corner & 2) ? m : 0),
                  b = b0 + ((corner & 4) ? m : 0);
    // Passes saturation when f = sat_k (R + G + B) - 3072 min(R, G, B) > 0.
    f_max = std::max(f_max, sat_k_ * (r + g + b) - 3072 * std::min(r, std::min(g, b)));
    const int64_t a = 2 * r - g - b, bb = g - b;
    const int64_t h1 = lo_b_ * bb - lo_a_ * a, h2 = hi_a_ * a - hi_b_ * bb;
    h1_min = std::min(h1_min, h1);
    h1_max = std::max(h1_max, h1);
    h2_min = std::min(h2_min, h2);
    h2_max = std::max(h2_max, h2);
  }
  if (f_max <= 0) return 0;
  const bool sat_all =
      int64_t{sat_k_} * smin - 3072 * (int64_t{std::min(r0, std::min(g0, b0))} + m) > 0;
  // The tested hue region (the band, or its complement when inverted): all, none or unsure.
  int hue = -1;
  if (h1_min >= 0 && h2_min >= 0) hue = 1;
  if (h1_max < 0 || h2_max < 0) hue = 0;
  if (hue >= 0 && invert_) hue = 1 - hue;
  if (hue == 0) return 0;
  return (sum_all && sat_all && hue == 1) ? 1 : -1;
}

PixelClassTable::PixelClassTable(const HsiBand& band) : test_(band), mark_(kCells), table_(kCells) {
  constexpr int kMaskBits = (1 << kCellBits) - 1;
  for (int c = 0; c < kCells; ++c) {
    const int r0 = ((c >> (2 * kCellBits)) & kMaskBits) << kCellShift;
    const int g0 = ((c >> kCellBits) & kMaskBits) << kCellShift;
    const int b0 = (c & kMaskBits) << kCellShift;
    const int v = test_.boxVerdict(r0, g0, b0, kCellSide);
    mark_[static_cast<std::size_t>(c)] = v == 1 ? kMarkPixel : (v == 0 ? 0 : kMarkUnsure);
  }
  setFloor(nullptr, 0);
}

void PixelClassTable::setFloor(const uint8_t* floor_table, uint64_t revision) {
  for (int c = 0; c < kCells; ++c) {
    const auto i = static_cast<std::size_t>(c);
    const bool floor = floor_table != nullptr && floor_table[i] != 0;
    table_[i] = static_cast<uint8_t>(mark_[i] | (floor ? kFloorPixel : 0));
  }
  floor_revision_ = revision;
}

namespace {

/// One row of the 3x3 binomial filter on interleaved BGR: n = 3 x width bytes, rows above and
/// below given (the same pointer at the border: replicated).
MMH_SIMD_CLONES void filterRow(const uint8_t* __restrict p0, const uint8_t* __restrict p1,
                               const uint8_t* __restrict p2, uint16_t* __restrict t,
                               uint8_t* __restrict out, int n) {
  for (int i = 0; i < n; ++i) {
    t[i] = static_cast<uint16_t>(p0[i] + 2 * p1[i] + p2[i]);
  }
  for (int i = 0; i < 3; ++i) out[i] = static_cast<uint8_t>((3 * t[i] + t[i + 3] + 8) >> 4);
  for (int i = 3; i < n - 3; ++i) {
    out[i] = static_cast<uint8_t>((t[i - 3] + 2 * t[i] + t[i + 3] + 8) >> 4);
  }
  for (int i = n - 3; i < n; ++i) {
    out[i] = static_cast<uint8_t>((t[i - 3] + 3 * t[i] + 8) >> 4);
  }
}

/// The table cell of every pixel of a filtered BGR row.
MMH_SIMD_CLONES void cellRow(const uint8_t* __restrict f, uint16_t* __restrict cell, int width) {
  for (int x = 0; x < width; ++x) {
    cell[x] = static_cast<uint16_t>(((f[3 * x + 2] >> kCellShift) << (2 * kCellBits)) |
                                    ((f[3 * x + 1] >> kCellShift) << kCellBits) |
                                    (f[3 * x] >> kCellShift));
  }
}

/// The exact band test for the pixels of the row whose cell is unsure.
void fixUnsure(const uint8_t* f, const MarkBandTest& test, uint8_t* out, int width) {
  for (int x = 0; x < width; ++x) {
    const uint8_t c = out[x];
    if (c & PixelClassTable::kMarkUnsure) {
      const uint8_t* p = f + 3 * x;
      out[x] = static_cast<uint8_t>((c & kFloorPixel) |
                                    (test.contains(p[0], p[1], p[2]) ? kMarkPixel : 0));
    }
  }
}

/// out[x] = table[cell[x]]; whether any came out unsure. Scalar loads, four pixels to a store: on
/// this project's AMD VM faster than AVX-512 gathers (see the README's perception section).
bool lookupRow(const uint16_t* __restrict cell, const uint8_t* __restrict table,
               uint8_t* __restrict out, int width) {
  uint32_t any = 0;
  int x = 0;
  for (; x + 4 <= width; x += 4) {
    const uint32_t w = uint32_t{table[cell[x]]} | (uint32_t{table[cell[x + 1]]} << 8) |
                       (uint32_t{table[cell[x + 2]]} << 16) | (uint32_t{table[cell[x + 3]]} << 24);
    std::memcpy(out + x, &w, 4);
    any |= w;
  }
  for (; x < width; ++x) {
    out[x] = table[cell[x]];
    any |= out[x];
  }
  constexpr uint32_t kUnsure = PixelClassTable::kMarkUnsure;
  return (any & (kUnsure | kUnsure << 8 | kUnsure << 16 | kUnsure << 24)) != 0;
}

void classRow(const uint8_t* f, const uint16_t* cell, const uint8_t* table,
              const MarkBandTest& test, uint8_t* out, int width) {
  const bool unsure = lookupRow(cell, table, out, width);
  if (unsure) fixUnsure(f, test, out, width);
}

MMH_SIMD_CLONES void maskRow(const uint8_t* __restrict cls, uint8_t bit, uint8_t* __restrict out,
                             int width) {
  for (int x = 0; x < width; ++x) out[x] = (cls[x] & bit) ? 255 : 0;
}

}  // namespace

void classifyPixels(const cv::Mat& bgr, const PixelClassTable& table, cv::Mat& filtered,
                    cv::Mat& classes, bool filter, BitMask* mark_bits) {
  CV_Assert(bgr.type() == CV_8UC3);
  const int W = bgr.cols, H = bgr.rows;
  filtered.create(bgr.size(), CV_8UC3);
  classes.create(bgr.size(), CV_8UC1);
  if (mark_bits != nullptr) mark_bits->create(H, W);
  if (H == 0 || W == 0) return;
  // A submatrix is filtered with its real neighbours where the whole image has them (as
  // cv::GaussianBlur does without BORDER_ISOLATED), replicated at the whole image's border.
  cv::Size whole;
  cv::Point at;
  bgr.locateROI(whole, at);
  const int left = std::min(1, at.x), right = std::min(1, whole.width - at.x - W);
  const int top = std::min(1, at.y), bottom = std::min(1, whole.height - at.y - H);
  cv::Mat src = bgr;
  src.adjustROI(top, bottom, left, right);
  const int SW = src.cols;
  const bool row_filter = filter && SW >= 2;
  if (!filter) {
    bgr.copyTo(filtered);
  } else if (SW < 2) {
    weightedAverageFilter(bgr, filtered);  // too narrow for the row filter's borders
  }
  const bool direct = left == 0 && right == 0;
  const auto rows = [&](const cv::Range& range) {
    thread_local std::vector<uint16_t> t, cell;
    thread_local std::vector<uint8_t> row;
    t.resize(static_cast<std::size_t>(3 * SW));
    row.resize(static_cast<std::size_t>(3 * SW));
    cell.resize(static_cast<std::size_t>(W));
    for (int v = range.start; v < range.end; ++v) {
      const int sv = v + top;
      if (row_filter) {
        uint8_t* out = direct ? filtered.ptr<uint8_t>(v) : row.data();
        filterRow(src.ptr<uint8_t>(std::max(0, sv - 1)), src.ptr<uint8_t>(sv),
                  src.ptr<uint8_t>(std::min(src.rows - 1, sv + 1)), t.data(), out, 3 * SW);
        if (!direct) std::copy(out + 3 * left, out + 3 * (left + W), filtered.ptr<uint8_t>(v));
      }
      const uint8_t* f = filtered.ptr<uint8_t>(v);
      cellRow(f, cell.data(), W);
      classRow(f, cell.data(), table.data(), table.band(), classes.ptr<uint8_t>(v), W);
      if (mark_bits != nullptr) packRow(classes.ptr<uint8_t>(v), kMarkPixel, mark_bits->row(v), W);
    }
  };
  // A full frame gains from a second core (rows are independent: the same bytes either way);
  // a small window does not pay for waking it.
  if (cv::getNumThreads() > 1 && W * H >= kParallelPixels) {
    cv::parallel_for_(cv::Range(0, H), rows, 2.0);
  } else {
    rows(cv::Range(0, H));
  }
}

BandSegmenter::BandSegmenter(const HsiBand& band, int morph_kernel_px, bool weighted_average)
    : table_(band), kernel_px_(morph_kernel_px), filter_(weighted_average) {
  CV_Assert(morph_kernel_px >= 1 && morph_kernel_px % 2 == 1);
}

const cv::Mat& BandSegmenter::segment(const cv::Mat& bgr, const FloorModel* floor) {
  const uint64_t revision = floor != nullptr ? floor->revision() : 0;
  if (revision != table_.floorRevision()) {
    table_.setFloor(floor != nullptr && !floor->empty() ? floor->table() : nullptr, revision);
  }
  classifyPixels(bgr, table_, filtered_, classes_, filter_, &raw_bits_);
  if (kernel_px_ > 1) {
    openCloseBits(raw_bits_, kernel_px_, bits_, scratch_bits_);
  } else {
    bits_ = raw_bits_;
  }
  raw_unpacked_ = false;
  return mask_.unpack(bits_);
}

const cv::Mat& BandSegmenter::rawMask() const {
  if (!raw_unpacked_) {
    unpackBits(raw_bits_, raw_);
    raw_unpacked_ = true;
  }
  return raw_;
}

void classMask(const cv::Mat& classes, uint8_t bit, cv::Mat& mask) {
  CV_Assert(classes.type() == CV_8UC1);
  mask.create(classes.size(), CV_8UC1);
  for (int v = 0; v < classes.rows; ++v) {
    maskRow(classes.ptr<uint8_t>(v), bit, mask.ptr<uint8_t>(v), classes.cols);
  }
}

namespace {

MMH_SIMD_CLONES bool anyNonzero(const uint8_t* p, int w) {
  uint8_t any = 0;
  for (int x = 0; x < w; ++x) any = static_cast<uint8_t>(any | p[x]);
  return any != 0;
}

MMH_SIMD_CLONES void orInto(const uint8_t* __restrict p, uint8_t* __restrict acc, int w) {
  for (int x = 0; x < w; ++x) acc[x] = static_cast<uint8_t>(acc[x] | p[x]);
}

/// The byte image's morphology through its bits: pack, op, unpack.
template <typename Op>
void throughBits(const cv::Mat& src, cv::Mat& dst, Op op) {
  CV_Assert(src.type() == CV_8UC1);
  thread_local BitMask in, out;
  packNonzero(src, in);
  op(in, out);
  unpackBits(out, dst);
}

}  // namespace

cv::Rect nonzeroBox(const cv::Mat& mask) {
  CV_Assert(mask.type() == CV_8UC1);
  const int W = mask.cols;
  thread_local std::vector<uint8_t> columns;
  columns.assign(static_cast<std::size_t>(W), 0);
  int v0 = -1, v1 = -1;
  for (int v = 0; v < mask.rows; ++v) {
    if (!anyNonzero(mask.ptr(v), W)) continue;
    if (v0 < 0) v0 = v;
    v1 = v;
    orInto(mask.ptr(v), columns.data(), W);
  }
  if (v0 < 0) return {};
  int u0 = 0, u1 = W - 1;
  while (columns[static_cast<std::size_t>(u0)] == 0) ++u0;
  while (columns[static_cast<std::size_t>(u1)] == 0) --u1;
  return {u0, v0, u1 - u0 + 1, v1 - v0 + 1};
}

void erodeSquare(const cv::Mat& src, int k, cv::Mat& dst) {
  throughBits(src, dst, [k](const BitMask& in, BitMask& out) { erodeBits(in, k, out); });
}

void dilateSquare(const cv::Mat& src, int k, cv::Mat& dst) {
  throughBits(src, dst, [k](const BitMask& in, BitMask& out) { dilateBits(in, k, out); });
}

void openCloseSquare(const cv::Mat& mask, int k, cv::Mat& dst) {
  throughBits(mask, dst, [k](const BitMask& in, BitMask& out) {
    thread_local BitMask scratch;
    openCloseBits(in, k, out, scratch);
  });
}

}  // namespace mmh::perception
