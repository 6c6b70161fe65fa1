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

/// One radius-1 pass of the square (a 3 x 3 minimum or maximum), src != dst: the three rows'
/// AND / OR, then each bit with its neighbours in the row, across word boundaries. Outside the
/// image counts as set for the erosion and clear for the dilation, so it never decides. Only the
/// words where the result can be set are computed: the rows' common span (erosion) or their
/// spans' union grown by a word (dilation); the rest of the row is zero.
template <bool kErode>
void pass3(const BitMask& src, BitMask& dst) {
  const int H = src.rows(), n = src.wordsPerRow();
  dst.create(H, src.cols());
  if (n == 0) return;
  thread_local std::vector<WordSpan> spans;
  thread_local std::vector<uint64_t> t_buffer;
  rowSpans(src, spans);
  // t[-1] and t[n]: the outside, so that the row's ends need no test.
  t_buffer.resize(static_cast<std::size_t>(n + 2));
  uint64_t* t = t_buffer.data() + 1;
  constexpr uint64_t kOutside = kErode ? ~uint64_t{0} : 0;
  const uint64_t pad = src.padBits();
  for (int v = 0; v < H; ++v) {
    const int up = std::max(0, v - 1), down = std::min(H - 1, v + 1);
    const WordSpan a = spans[static_cast<std::size_t>(up)], b = spans[static_cast<std::size_t>(v)],
                   c = spans[static_cast<std::size_t>(down)];
    int lo = 0, hi = -1;
    if (kErode) {
      lo = std::max({a.lo, b.lo, c.lo});
      hi = std::min({a.hi, b.hi, c.hi});
    } else {
      lo = std::min({a.lo <= a.hi ? a.lo : n, b.lo <= b.hi ? b.lo : n, c.lo <= c.hi ? c.lo : n});
      hi = std::max({a.lo <= a.hi ? a.hi : -1, b.lo <= b.hi ? b.hi : -1, c.lo <= c.hi ? c.hi : -1});
      lo = std::max(0, lo - 1);
      hi = std::min(n - 1, hi + 1);
    }
    uint64_t* out = dst.row(v);
    std::fill(out, out + n, uint64_t{0});
    if (lo > hi) continue;
    const uint64_t *pa = src.row(up), *pb = src.row(v), *pc = src.row(down);
    // The words beside [lo, hi]: the row's own (erosion: zero there, so their bits never pass;
    // dilation: zero too), or the outside at the row's ends.
    t[lo - 1] = lo > 0 ? (kErode ? (pa[lo - 1] & pb[lo - 1] & pc[lo - 1])
                                 : (pa[lo - 1] | pb[lo - 1] | pc[lo - 1]))
                       : kOutside;
    t[hi + 1] = hi + 1 < n ? (kErode ? (pa[hi + 1] & pb[hi + 1] & pc[hi + 1])
                                     : (pa[hi + 1] | pb[hi + 1] | pc[hi + 1]))
                           : kOutside;
    for (int j = lo; j <= hi; ++j) {
      t[j] = kErode ? (pa[j] & pb[j] & pc[j]) : (pa[j] | pb[j] | pc[j]);
    }
    if (kErode && hi == n - 1) t[n - 1] |= pad;
    for (int j = lo; j <= hi; ++j) {
      const uint64_t left = (t[j] << 1) | (t[j - 1] >> 63);   // column x - 1, moved to x
      const uint64_t right = (t[j] >> 1) | (t[j + 1] << 63);  // column x + 1, moved to x
      out[j] = kErode ? (t[j] & left & right) : (t[j] | left | right);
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
