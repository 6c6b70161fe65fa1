#include "mmh/perception/bit_mask.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#if defined(__SSE2__)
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

void pack(const cv::Mat& bytes, uint8_t bits, BitMask& out) {
  CV_Assert(bytes.type() == CV_8UC1);
  out.create(bytes.rows, bytes.cols);
  const int W = bytes.cols, n = out.wordsPerRow();
  for (int v = 0; v < bytes.rows; ++v) {
    const uint8_t* p = bytes.ptr<uint8_t>(v);
    uint64_t* w = out.row(v);
    for (int j = 0; j < n; ++j) w[j] = packWord(p + 64 * j, std::min(64, W - 64 * j), bits);
  }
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

/// Rows whose words hold any set bit.
void rowsAny(const BitMask& m, std::vector<uint8_t>& any) {
  any.resize(static_cast<std::size_t>(m.rows()));
  const int n = m.wordsPerRow();
  for (int v = 0; v < m.rows(); ++v) {
    const uint64_t* w = m.row(v);
    uint64_t a = 0;
    for (int j = 0; j < n; ++j) a |= w[j];
    any[static_cast<std::size_t>(v)] = a != 0;
  }
}

/// One radius-1 pass of the square (a 3 x 3 minimum or maximum), src != dst: the three rows'
/// AND / OR, then each bit with its neighbours in the row, across word boundaries. Outside the
/// image counts as set for the erosion and clear for the dilation, so it never decides.
template <bool kErode>
void pass3(const BitMask& src, BitMask& dst) {
  const int H = src.rows(), n = src.wordsPerRow();
  dst.create(H, src.cols());
  if (n == 0) return;
  thread_local std::vector<uint8_t> any;
  thread_local std::vector<uint64_t> t;
  rowsAny(src, any);
  t.resize(static_cast<std::size_t>(n));
  const uint64_t pad = src.padBits();
  constexpr uint64_t kOutside = kErode ? ~uint64_t{0} : 0;
  for (int v = 0; v < H; ++v) {
    const int up = std::max(0, v - 1), down = std::min(H - 1, v + 1);
    const bool a = any[static_cast<std::size_t>(up)], b = any[static_cast<std::size_t>(v)],
               c = any[static_cast<std::size_t>(down)];
    uint64_t* out = dst.row(v);
    if (kErode ? !(a && b && c) : !(a || b || c)) {
      std::fill(out, out + n, uint64_t{0});
      continue;
    }
    const uint64_t *pa = src.row(up), *pb = src.row(v), *pc = src.row(down);
    for (int j = 0; j < n; ++j) {
      t[static_cast<std::size_t>(j)] = kErode ? (pa[j] & pb[j] & pc[j]) : (pa[j] | pb[j] | pc[j]);
    }
    if (kErode) t[static_cast<std::size_t>(n - 1)] |= pad;
    for (int j = 0; j < n; ++j) {
      const uint64_t here = t[static_cast<std::size_t>(j)];
      const uint64_t prev = j > 0 ? t[static_cast<std::size_t>(j - 1)] : kOutside;
      const uint64_t next = j + 1 < n ? t[static_cast<std::size_t>(j + 1)] : kOutside;
      const uint64_t left = (here << 1) | (prev >> 63);   // column x - 1, moved to x
      const uint64_t right = (here >> 1) | (next << 63);  // column x + 1, moved to x
      out[j] = kErode ? (here & left & right) : (here | left | right);
    }
    out[n - 1] &= ~pad;
  }
}

/// A k x k square as k / 2 radius-1 squares in turn (the image is a box, so clipping at its border
/// commutes), ping-ponging between dst and scratch so that the last pass writes dst.
template <bool kErode>
void square(const BitMask& src, int k, BitMask& dst, BitMask& scratch) {
  CV_Assert(k >= 1 && k % 2 == 1 && &src != &dst && &src != &scratch && &dst != &scratch);
  const int passes = k / 2;
  if (passes == 0) {
    dst = src;
    return;
  }
  const BitMask* in = &src;
  for (int p = 0; p < passes; ++p) {
    BitMask& out = ((passes - p) % 2 == 1) ? dst : scratch;
    pass3<kErode>(*in, out);
    in = &out;
  }
}

}  // namespace

void packNonzero(const cv::Mat& mask, BitMask& bits) { pack(mask, 0xFF, bits); }

void packClassBit(const cv::Mat& classes, uint8_t bit, BitMask& bits) {
  CV_Assert(bit != 0 && (bit & (bit - 1)) == 0);
  pack(classes, bit, bits);
}

void unpackBits(const BitMask& bits, cv::Mat& mask) {
  const int W = bits.cols(), n = bits.wordsPerRow();
  mask.create(bits.rows(), W, CV_8UC1);
  const auto& expand = expandTable();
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
      uint8_t* o = out + 64 * j;
      const int m = std::min(64, W - 64 * j);
      if (w[j] == 0) {
        std::memset(o, 0, static_cast<std::size_t>(m));
        continue;
      }
#if defined(__SSE2__)
      if (m == 64) {
        // Each byte of the word broadcast over 8 bytes, each of them tested for its own bit.
        const __m128i sel = _mm_set1_epi64x(static_cast<long long>(0x8040201008040201ULL));
        for (int q = 0; q < 4; ++q) {
          const uint64_t lo = ((w[j] >> (16 * q)) & 0xFF) * 0x0101010101010101ULL;
          const uint64_t hi = ((w[j] >> (16 * q + 8)) & 0xFF) * 0x0101010101010101ULL;
          const __m128i b = _mm_and_si128(
              _mm_set_epi64x(static_cast<long long>(hi), static_cast<long long>(lo)), sel);
          _mm_storeu_si128(reinterpret_cast<__m128i*>(o + 16 * q), _mm_cmpeq_epi8(b, sel));
        }
        continue;
      }
#endif
      for (int i = 0; i < m; i += 8) {
        const uint64_t e = expand[static_cast<std::size_t>((w[j] >> i) & 0xFF)];
        std::memcpy(o + i, &e, static_cast<std::size_t>(std::min(8, m - i)));
      }
    }
  }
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

void erodeBits(const BitMask& src, int k, BitMask& dst, BitMask& scratch) {
  square<true>(src, k, dst, scratch);
}

void dilateBits(const BitMask& src, int k, BitMask& dst, BitMask& scratch) {
  square<false>(src, k, dst, scratch);
}

void openCloseBits(const BitMask& src, int k, BitMask& dst, BitMask& scratch) {
  thread_local BitMask a;
  erodeBits(src, k, dst, scratch);
  dilateBits(dst, k, a, scratch);
  dilateBits(a, k, dst, scratch);
  erodeBits(dst, k, a, scratch);
  std::swap(dst, a);
}

}  // namespace mmh::perception
