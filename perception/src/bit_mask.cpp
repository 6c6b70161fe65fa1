#include "mmh/perception/bit_mask.hpp"

#include <algorithm>
#include <array>
#include <cstring>

#include "mmh/common/simd.hpp"
#if MMH_X86_DISPATCH
// GCC 12's AVX-512 headers start vectors as _mm512_undefined_*, which -Wmaybe-uninitialized
// reports once they are inlined (a known false positive).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#elif defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace mmh::perception {

void BitMask::create(int rows, int cols) {
  CV_Assert(rows >= 0 && cols >= 0);
  rows_ = rows;
  cols_ = cols;
  words_per_row_ = (cols + 63) / 64;
  pad_ = (cols % 64) != 0 ? ~uint64_t{0} << (cols % 64) : 0;
  words_.resize(static_cast<std::size_t>(rows) * static_cast<std::size_t>(words_per_row_));
}

namespace {

/// The bits of 64 bytes (or fewer, n < 64): bit i set when (p[i] & bits) != 0, bits = 0xFF for
/// any nonzero byte.
uint64_t packWord(const uint8_t* p, int n, uint8_t bits) {
#if defined(__SSE2__)
  if (n == 64) {
    const __m128i sel = _mm_set1_epi8(static_cast<char>(bits));
    const __m128i zero = _mm_setzero_si128();
    uint64_t w = 0;
    for (int q = 0; q < 4; ++q) {
      const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16 * q));
      const __m128i is_zero = _mm_cmpeq_epi8(_mm_and_si128(v, sel), zero);
      const auto m = static_cast<uint32_t>(~_mm_movemask_epi8(is_zero)) & 0xFFFFu;
      w |= uint64_t{m} << (16 * q);
    }
    return w;
  }
#endif
  uint64_t w = 0;
  for (int i = 0; i < n; ++i) w |= uint64_t{(p[i] & bits) != 0} << i;
  return w;
}

#if MMH_X86_DISPATCH
/// The same with AVX-512BW, one instruction per 64 bytes.
__attribute__((target("avx512f,avx512bw"))) void packRowAvx512(const uint8_t* p, uint8_t bits,
                                                               uint64_t* w, int width) {
  const __m512i sel = _mm512_set1_epi8(static_cast<char>(bits));
  int j = 0;
  for (; 64 * j + 64 <= width; ++j) {
    w[j] = _mm512_test_epi8_mask(_mm512_loadu_si512(p + 64 * j), sel);
  }
  if (64 * j < width) w[j] = packWord(p + 64 * j, width - 64 * j, bits);
}

bool hasAvx512bw() {
  static const bool yes = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw");
  return yes;
}
#endif

void pack(const cv::Mat& bytes, uint8_t bits, BitMask& out) {
  CV_Assert(bytes.type() == CV_8UC1);
  out.create(bytes.rows, bytes.cols);
  for (int v = 0; v < bytes.rows; ++v) packRow(bytes.ptr<uint8_t>(v), bits, out.row(v), bytes.cols);
}

/// Per byte value b, the 8 bytes 0 / 255 of its bits (bit i: byte i).
const std::array<uint64_t, 256>& expandTable() {
  static const std::array<uint64_t, 256> table = [] {
    std::array<uint64_t, 256> t{};
    for (int b = 0; b < 256; ++b) {
      uint64_t e = 0;
      for (int i = 0; i < 8; ++i) {
        if (b & (1 << i)) e |= uint64_t{0xFF} << (8 * i);
      }
      t[static_cast<std::size_t>(b)] = e;
    }
    return t;
  }();
  return table;
}

/// Per row, the first and last word holding a set bit (lo > hi when none).
struct WordSpan {
  int lo = 1, hi = 0;
};

void rowSpans(const BitMask& m, std::vector<WordSpan>& spans) {
  spans.resize(static_cast<std::size_t>(m.rows()));
  const int n = m.wordsPerRow();
  for (int v = 0; v < m.rows(); ++v) {
    const uint64_t* w = m.row(v);
    WordSpan s;
    int j = 0;
    while (j < n && w[j] == 0) ++j;
    if (j < n) {
      int k = n - 1;
      while (w[k] == 0) --k;
      s = {j, k};
    }
    spans[static_cast<std::size_t>(v)] = s;
  }
}

/// A (2r + 1) square's minimum or maximum, 0 < r < 64, src != dst, in one pass: per row the AND
/// / OR of its 2r + 1 rows (clipped at the image's top and bottom), then of each bit's r neighbours
/// either side in the row, across word boundaries. Outside the image counts as set for the
/// erosion and clear for the dilation, so it never decides. Only the words where the result can
/// be set are computed: the rows' common span (erosion) or their spans' union grown by a word
/// (dilation); the rest of the row is zero. `spans`: src's rows' spans on entry, dst's on return.
template <bool kErode>
void squarePass(const BitMask& src, int r, BitMask& dst, std::vector<WordSpan>& spans) {
  CV_Assert(r > 0 && r < 64);
  const int H = src.rows(), n = src.wordsPerRow();
  dst.create(H, src.cols());
  if (n == 0) return;
  thread_local std::vector<WordSpan> out_spans;
  thread_local std::vector<uint64_t> t_buffer;
  out_spans.assign(static_cast<std::size_t>(H), WordSpan{});
  // t[-1] and t[n]: the outside, so that the row's ends need no test.
  t_buffer.resize(static_cast<std::size_t>(n + 2));
  uint64_t* t = t_buffer.data() + 1;
  constexpr uint64_t kOutside = kErode ? ~uint64_t{0} : 0;
  const uint64_t pad = src.padBits();
  for (int v = 0; v < H; ++v) {
    const int up = std::max(0, v - r), down = std::min(H - 1, v + r);
    int lo = kErode ? 0 : n, hi = kErode ? n - 1 : -1;
    for (int y = up; y <= down; ++y) {
      const WordSpan s = spans[static_cast<std::size_t>(y)];
      if (kErode) {
        lo = std::max(lo, s.lo);
        hi = std::min(hi, s.hi);
      } else if (s.lo <= s.hi) {
        lo = std::min(lo, s.lo);
        hi = std::max(hi, s.hi);
      }
    }
    if (!kErode && lo <= hi) {
      lo = std::max(0, lo - 1);
      hi = std::min(n - 1, hi + 1);
    }
    uint64_t* out = dst.row(v);
    std::fill(out, out + n, uint64_t{0});
    if (lo > hi) continue;
    // The rows combined over [lo - 1, hi + 1] (beside [lo, hi] the result is zero: erosion, one
    // row is zero there; dilation, all are), the outside past the row's ends.
    const int j0 = std::max(0, lo - 1), j1 = std::min(n - 1, hi + 1);
    // Word by word down the rows, in a register (a row by row loop stores and reloads t, and its
    // vector and scalar parts overlap: store forwarding fails).
    const uint64_t* first = src.row(up);
    const std::size_t stride = static_cast<std::size_t>(n);
    for (int j = j0; j <= j1; ++j) {
      uint64_t acc = first[j];
      const uint64_t* p = first + j;
      for (int y = up + 1; y <= down; ++y) {
        p += stride;
        acc = kErode ? (acc & *p) : (acc | *p);
      }
      t[j] = acc;
    }
    t[-1] = kOutside;
    t[n] = kOutside;
    if (kErode && j1 == n - 1) t[n - 1] |= pad;
    for (int j = lo; j <= hi; ++j) {
      uint64_t acc = t[j];
      for (int sft = 1; sft <= r; ++sft) {
        const uint64_t left = (t[j] << sft) | (t[j - 1] >> (64 - sft));   // column x - sft, at x
        const uint64_t right = (t[j] >> sft) | (t[j + 1] << (64 - sft));  // column x + sft, at x
        acc = kErode ? (acc & left & right) : (acc | left | right);
      }
      out[j] = acc;
    }
    out[n - 1] &= ~pad;
    // The output row's own span, for the next pass.
    while (lo <= hi && out[lo] == 0) ++lo;
    while (hi >= lo && out[hi] == 0) --hi;
    if (lo <= hi) out_spans[static_cast<std::size_t>(v)] = {lo, hi};
  }
  spans.swap(out_spans);
}

/// A k x k square (k odd). `spans`: src's rows' spans on entry, dst's on return.
template <bool kErode>
void square(const BitMask& src, int k, BitMask& dst, std::vector<WordSpan>& spans) {
  CV_Assert(k >= 1 && k % 2 == 1 && &src != &dst);
  if (k == 1) {
    dst = src;
    return;
  }
  // Wider than a word: squares of radius 63 in turn (the image is a box, so clipping at its
  // border commutes).
  const BitMask* in = &src;
  thread_local BitMask ping;
  for (int r = k / 2; r > 0;) {
    const int step = std::min(r, 63);
    r -= step;
    BitMask& out = r == 0 ? dst : (in == &ping ? dst : ping);
    squarePass<kErode>(*in, step, out, spans);
    in = &out;
  }
}

}  // namespace

void packRow(const uint8_t* p, uint8_t bits, uint64_t* w, int width) {
#if MMH_X86_DISPATCH
  if (hasAvx512bw()) {
    packRowAvx512(p, bits, w, width);
    return;
  }
#endif
  const int n = (width + 63) / 64;
  for (int j = 0; j < n; ++j) w[j] = packWord(p + 64 * j, std::min(64, width - 64 * j), bits);
}

void packNonzero(const cv::Mat& mask, BitMask& bits) { pack(mask, 0xFF, bits); }

void packClassBit(const cv::Mat& classes, uint8_t bit, BitMask& bits) {
  CV_Assert(bit != 0 && (bit & (bit - 1)) == 0);
  pack(classes, bit, bits);
}

namespace {

/// The 0 / 255 bytes of one word's m <= 64 bits.
void expandWord(uint64_t w, uint8_t* o, int m) {
#if defined(__SSE2__)
  if (m == 64) {
    // Each byte of the word broadcast over 8 bytes, each of them tested for its own bit.
    const __m128i sel = _mm_set1_epi64x(static_cast<long long>(0x8040201008040201ULL));
    for (int q = 0; q < 4; ++q) {
      const uint64_t lo = ((w >> (16 * q)) & 0xFF) * 0x0101010101010101ULL;
      const uint64_t hi = ((w >> (16 * q + 8)) & 0xFF) * 0x0101010101010101ULL;
      const __m128i b = _mm_and_si128(
          _mm_set_epi64x(static_cast<long long>(hi), static_cast<long long>(lo)), sel);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(o + 16 * q), _mm_cmpeq_epi8(b, sel));
    }
    return;
  }
#endif
  const auto& expand = expandTable();
  for (int i = 0; i < m; i += 8) {
    const uint64_t e = expand[static_cast<std::size_t>((w >> i) & 0xFF)];
    std::memcpy(o + i, &e, static_cast<std::size_t>(std::min(8, m - i)));
  }
}

}  // namespace

void unpackBits(const BitMask& bits, cv::Mat& mask) {
  const int W = bits.cols(), n = bits.wordsPerRow();
  mask.create(bits.rows(), W, CV_8UC1);
  for (int v = 0; v < bits.rows(); ++v) {
    const uint64_t* w = bits.row(v);
    uint8_t* out = mask.ptr<uint8_t>(v);
    uint64_t any = 0;
    for (int j = 0; j < n; ++j) any |= w[j];
    if (any == 0) {
      std::memset(out, 0, static_cast<std::size_t>(W));
      continue;
    }
    for (int j = 0; j < n; ++j) {
      const int m = std::min(64, W - 64 * j);
      if (w[j] == 0) {
        std::memset(out + 64 * j, 0, static_cast<std::size_t>(m));
      } else {
        expandWord(w[j], out + 64 * j, m);
      }
    }
  }
}

const cv::Mat& MaskUnpacker::unpack(const BitMask& bits) {
  const int W = bits.cols(), n = bits.wordsPerRow();
  const std::size_t words = static_cast<std::size_t>(bits.rows()) * static_cast<std::size_t>(n);
  if (image_.rows != bits.rows() || image_.cols != W || image_.type() != CV_8UC1 ||
      written_.size() != words) {
    image_.create(bits.rows(), W, CV_8UC1);
    image_.setTo(0);
    written_.assign(words, 0);
  }
  for (int v = 0; v < bits.rows(); ++v) {
    const uint64_t* w = bits.row(v);
    uint8_t* out = image_.ptr<uint8_t>(v);
    uint8_t* written = written_.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(n);
    for (int j = 0; j < n; ++j) {
      if (w[j] == 0 && written[j] == 0) continue;
      const int m = std::min(64, W - 64 * j);
      if (w[j] == 0) {
        std::memset(out + 64 * j, 0, static_cast<std::size_t>(m));
      } else {
        expandWord(w[j], out + 64 * j, m);
      }
      written[j] = w[j] != 0;
    }
  }
  return image_;
}

void orBits(const BitMask& a, const BitMask& b, BitMask& out) {
  CV_Assert(a.rows() == b.rows() && a.cols() == b.cols());
  if (&out != &a && &out != &b) out.create(a.rows(), a.cols());
  const int n = a.wordsPerRow();
  for (int v = 0; v < a.rows(); ++v) {
    const uint64_t *pa = a.row(v), *pb = b.row(v);
    uint64_t* o = out.row(v);
    for (int j = 0; j < n; ++j) o[j] = pa[j] | pb[j];
  }
}

void erodeBits(const BitMask& src, int k, BitMask& dst) {
  thread_local std::vector<WordSpan> spans;
  rowSpans(src, spans);
  square<true>(src, k, dst, spans);
}

void dilateBits(const BitMask& src, int k, BitMask& dst) {
  thread_local std::vector<WordSpan> spans;
  rowSpans(src, spans);
  square<false>(src, k, dst, spans);
}

void openCloseBits(const BitMask& src, int k, BitMask& dst, BitMask& scratch) {
  // The rows' spans found once and carried through the four operations.
  thread_local std::vector<WordSpan> spans;
  rowSpans(src, spans);
  square<true>(src, k, dst, spans);
  square<false>(dst, k, scratch, spans);
  square<false>(scratch, k, dst, spans);
  square<true>(dst, k, scratch, spans);
  std::swap(dst, scratch);
}

}  // namespace mmh::perception
