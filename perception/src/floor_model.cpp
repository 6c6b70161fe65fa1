#include "mmh/perception/floor_model.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>

#include "mmh/common/error.hpp"
#include "mmh/common/io.hpp"

namespace mmh::perception {

namespace {

constexpr int kCells = FloorModel::kTableCells;
constexpr int kB = FloorModel::kTableBits;
constexpr int kMaskB = (1 << kB) - 1;
constexpr double kStep = 256.0 / (1 << kB);
constexpr int kBins = FloorModel::kHueBins * FloorModel::kSatBins * FloorModel::kIntBins;
constexpr double kHueBinDeg = 360.0 / FloorModel::kHueBins;

/// HSI of every RGB cell's centre (structure of arrays, so the table rebuild vectorises) and the
/// histogram bin it falls in. Built once per process.
struct CellHsi {
  std::vector<float> h, s, i;
  std::vector<uint16_t> bin;
  CellHsi() : h(kCells), s(kCells), i(kCells), bin(kCells) {
    for (int c = 0; c < kCells; ++c) {
      const double r = ((c >> (2 * kB)) & kMaskB) * kStep + 0.5 * (kStep - 1),
                   g = ((c >> kB) & kMaskB) * kStep + 0.5 * (kStep - 1),
                   b = (c & kMaskB) * kStep + 0.5 * (kStep - 1);
      const Hsi p = rgbToHsi(r, g, b);
      h[c] = static_cast<float>(p.h_deg);
      s[c] = static_cast<float>(p.s);
      i[c] = static_cast<float>(p.i);
      const int hb = std::min(FloorModel::kHueBins - 1, static_cast<int>(p.h_deg / kHueBinDeg));
      const int sb =
          std::min(FloorModel::kSatBins - 1, static_cast<int>(p.s * FloorModel::kSatBins));
      const int ib =
          std::min(FloorModel::kIntBins - 1, static_cast<int>(p.i * FloorModel::kIntBins));
      bin[c] = static_cast<uint16_t>((hb * FloorModel::kSatBins + sb) * FloorModel::kIntBins + ib);
    }
  }
};

const CellHsi& cellHsi() {
  static const CellHsi table;
  return table;
}

double hueDistance(double a_deg, double b_deg) {
  const double d = std::fmod(std::abs(a_deg - b_deg), 360.0);
  return std::min(d, 360.0 - d);
}

/// Weighted mean and standard deviation.
struct Moments {
  double w = 0, sx = 0, sxx = 0;
  void add(double x, double weight) {
    w += weight;
    sx += weight * x;
    sxx += weight * x * x;
  }
  double mean() const { return w > 0 ? sx / w : 0.0; }
  double sigma() const { return w > 0 ? std::sqrt(std::max(0.0, sxx / w - mean() * mean())) : 0.0; }
};

/// Runs of consecutive bins above `floor` in a 1D histogram; circular when `wrap`. Each run is
/// the list of its bin indices in order.
std::vector<std::vector<int>> runsOf(const std::vector<double>& h, double floor, bool wrap) {
  const int n = static_cast<int>(h.size());
  std::vector<std::vector<int>> runs;
  int start = 0;
  if (wrap) {
    // Start at an empty bin so that no run is cut at the wrap-around.
    start = -1;
    for (int k = 0; k < n; ++k) {
      if (h[static_cast<std::size_t>(k)] <= floor) {
        start = k;
        break;
      }
    }
    if (start < 0) {
      std::vector<int> all(static_cast<std::size_t>(n));
      std::iota(all.begin(), all.end(), 0);
      return {all};
    }
  }
  std::vector<int> cur;
  for (int k = 0; k < n; ++k) {
    const int b = (start + k) % n;
    if (h[static_cast<std::size_t>(b)] > floor) {
      cur.push_back(b);
    } else if (!cur.empty()) {
      runs.push_back(std::move(cur));
      cur.clear();
    }
  }
  if (!cur.empty()) runs.push_back(std::move(cur));
  return runs;
}

}  // namespace

std::string FloorModelOptions::validate() const {
  if (!(chroma_sat_min > 0.0 && chroma_sat_min < 1.0)) return "chroma_sat_min must be in (0, 1)";
  if (!(k_sigma > 0.0)) return "k_sigma must be > 0";
  if (!(min_sigma_hue_deg > 0.0 && min_sigma_sat > 0.0 && min_sigma_int > 0.0)) {
    return "the minimum standard deviations must be > 0";
  }
  if (!(min_class_fraction > 0.0 && min_class_fraction < 1.0)) {
    return "min_class_fraction must be in (0, 1)";
  }
  if (max_classes < 1) return "max_classes must be >= 1";
  if (!(adapt_rate >= 0.0 && adapt_rate <= 1.0)) return "adapt_rate must be in [0, 1]";
  if (!(light_tolerance >= 0.0 && light_tolerance < 1.0))
    return "light_tolerance must be in [0, 1)";
  if (!(glare_white >= 0.0 && glare_white < 1.0)) return "glare_white must be in [0, 1)";
  return {};
}

FloorModelOptions loadFloorModelOptions(const ConfigNode& node) {
  FloorModelOptions o;
  o.chroma_sat_min = node.number("chroma_sat_min", 0.001, 0.999);
  o.k_sigma = node.number("k_sigma", 0.1, 20.0);
  o.min_sigma_hue_deg = node.number("min_sigma_hue_deg", 0.1, 90.0);
  o.min_sigma_sat = node.number("min_sigma_sat", 0.001, 1.0);
  o.min_sigma_int = node.number("min_sigma_int", 0.001, 1.0);
  o.min_class_fraction = node.number("min_class_fraction", 0.001, 0.999);
  o.max_classes = node.integer("max_classes", 1, 16);
  o.adapt_rate = node.number("adapt_rate", 0.0, 1.0);
  o.light_tolerance = node.number("light_tolerance", 0.0, 0.999);
  o.glare_white = node.numberOr("glare_white", 0.0, 0.0, 0.999);
  return o;
}

FloorModel::FloorModel(const FloorModelOptions& options)
    : options_(options), hist_(kBins, 0.0f), table_(kCells, 0) {}

int FloorModel::histogram(const cv::Mat& bgr, const cv::Rect& area, const cv::Mat& exclude,
                          int step, std::vector<float>& hist) const {
  CV_Assert(bgr.type() == CV_8UC3);
  CV_Assert(exclude.empty() || (exclude.type() == CV_8UC1 && exclude.size() == bgr.size()));
  const cv::Rect r = area & cv::Rect(0, 0, bgr.cols, bgr.rows);
  step = std::max(1, step);
  const CellHsi& t = cellHsi();
  hist.assign(kBins, 0.0f);
  int n = 0;
  for (int v = r.y; v < r.y + r.height; v += step) {
    const uint8_t* px = bgr.ptr<uint8_t>(v);
    const uint8_t* ex = exclude.empty() ? nullptr : exclude.ptr<uint8_t>(v);
    for (int u = r.x; u < r.x + r.width; u += step) {
      if (ex && ex[u]) continue;
      hist[t.bin[static_cast<std::size_t>(cellOf(px + 3 * u))]] += 1.0f;
      ++n;
    }
  }
  if (n > 0) {
    const float inv = 1.0f / static_cast<float>(n);
    for (float& x : hist) x *= inv;
  }
  return n;
}

int FloorModel::learn(const cv::Mat& bgr, const cv::Rect& area, const cv::Mat& exclude, int step,
                      int min_pixels, const cv::Rect& core) {
  const int n = histogram(bgr, area, exclude, step, scratch_);
  if (n < std::max(1, min_pixels)) return n;
  const cv::Rect c = core & area;
  if (c.area() > 0) {
    if (histogram(bgr, c, exclude, step, scratch_core_) == 0) return 0;  // no surely-free floor
    core_.swap(scratch_core_);
  } else {
    core_.clear();
  }
  hist_.swap(scratch_);
  extractClasses();
  rebuildTable();
  return n;
}

int FloorModel::adapt(const cv::Mat& bgr, const cv::Rect& area, const cv::Mat& exclude, int step,
                      int min_pixels, const cv::Rect& core) {
  if (empty()) return learn(bgr, area, exclude, step, min_pixels, core);
  const int n = histogram(bgr, area, exclude, step, scratch_);
  if (n < std::max(1, min_pixels) || options_.adapt_rate <= 0.0) return n;
  const auto a = static_cast<float>(options_.adapt_rate);
  const cv::Rect c = core & area;
  if (c.area() > 0 && histogram(bgr, c, exclude, step, scratch_core_) > 0) {
    if (core_.size() != scratch_core_.size()) core_ = scratch_core_;
    for (std::size_t k = 0; k < core_.size(); ++k) {
      core_[k] = (1.0f - a) * core_[k] + a * scratch_core_[k];
    }
  }
  for (std::size_t k = 0; k < hist_.size(); ++k) hist_[k] = (1.0f - a) * hist_[k] + a * scratch_[k];
  extractClasses();
  rebuildTable();
  return n;
}

void FloorModel::extractClasses() {
  const int s_split = std::clamp(
      static_cast<int>(std::ceil(options_.chroma_sat_min * kSatBins - 1e-9)), 0, kSatBins);
  std::vector<double> achrom(kIntBins, 0.0), chrom(kHueBins, 0.0);
  double total = 0.0;
  for (int hb = 0; hb < kHueBins; ++hb) {
    for (int sb = 0; sb < kSatBins; ++sb) {
      for (int ib = 0; ib < kIntBins; ++ib) {
        const double w = hist_[static_cast<std::size_t>((hb * kSatBins + sb) * kIntBins + ib)];
        if (w <= 0.0) continue;
        total += w;
        if (sb < s_split) {
          achrom[static_cast<std::size_t>(ib)] += w;
        } else {
          chrom[static_cast<std::size_t>(hb)] += w;
        }
      }
    }
  }
  std::vector<FloorClass> found;
  std::vector<double> core_mass;  // share of the core's pixels in each class, parallel to found
  if (total <= 0.0) {
    classes_.clear();
    return;
  }
  // Bins below a thousandth of the mass separate the peaks.
  const double gap = 1e-3 * total;
  const auto bin = [](int hb, int sb, int ib) {
    return static_cast<std::size_t>((hb * kSatBins + sb) * kIntBins + ib);
  };
  for (const auto& run : runsOf(achrom, gap, false)) {
    Moments I, S;
    double in_core = 0.0;
    for (const int ib : run) {
      for (int hb = 0; hb < kHueBins; ++hb) {
        for (int sb = 0; sb < s_split; ++sb) {
          if (!core_.empty()) in_core += core_[bin(hb, sb, ib)];
          const double w = hist_[bin(hb, sb, ib)];
          if (w <= 0.0) continue;
          I.add((ib + 0.5) / kIntBins, w);
          S.add((sb + 0.5) / kSatBins, w);
        }
      }
    }
    FloorClass c;
    c.chromatic = false;
    c.int_mean = I.mean();
    c.int_sigma = I.sigma();
    c.sat_mean = S.mean();
    c.sat_sigma = S.sigma();
    c.weight = I.w / total;
    found.push_back(c);
    core_mass.push_back(in_core);
  }
  for (const auto& run : runsOf(chrom, gap, true)) {
    Moments H, I, S;
    double in_core = 0.0;
    const int first = run.front();
    for (const int hb : run) {
      // Unwrapped hue: bins after the run's first bin, counted on from it.
      const int k = (hb - first + kHueBins) % kHueBins;
      for (int sb = s_split; sb < kSatBins; ++sb) {
        for (int ib = 0; ib < kIntBins; ++ib) {
          if (!core_.empty()) in_core += core_[bin(hb, sb, ib)];
          const double w = hist_[bin(hb, sb, ib)];
          if (w <= 0.0) continue;
          H.add((first + k + 0.5) * kHueBinDeg, w);
          S.add((sb + 0.5) / kSatBins, w);
          I.add((ib + 0.5) / kIntBins, w);
        }
      }
    }
    FloorClass c;
    c.chromatic = true;
    c.hue_mean_deg = std::fmod(H.mean(), 360.0);
    c.hue_sigma_deg = H.sigma();
    c.sat_mean = S.mean();
    c.sat_sigma = S.sigma();
    c.int_mean = I.mean();
    c.int_sigma = I.sigma();
    c.weight = H.w / total;
    found.push_back(c);
    core_mass.push_back(in_core);
  }
  if (!core_.empty()) {
    std::vector<FloorClass> kept;
    for (std::size_t k = 0; k < found.size(); ++k) {
      if (core_mass[k] >= options_.min_class_fraction) kept.push_back(found[k]);
    }
    found.swap(kept);
  }
  found.erase(
      std::remove_if(found.begin(), found.end(),
                     [&](const FloorClass& c) { return c.weight < options_.min_class_fraction; }),
      found.end());
  std::sort(found.begin(), found.end(),
            [](const FloorClass& a, const FloorClass& b) { return a.weight > b.weight; });
  if (found.size() > static_cast<std::size_t>(options_.max_classes)) {
    found.resize(static_cast<std::size_t>(options_.max_classes));
  }
  classes_ = std::move(found);
}

namespace {

/// Whether a pixel of saturation s and intensity i is a class's (mean, half-width) in saturation
/// and intensity once some white w in [0, white] is taken away: its chroma c = s i stays, its
/// intensity is i - w, so the class holds it when [i - white, i] meets the class's intensity band
/// and the band of intensities c / (sm +- ts) where its saturation is the class's.
template <typename T>
bool inClassLessWhite(T s, T i, T sm, T ts, T im, T ti, T white) {
  if (white <= T(0)) return std::abs(s - sm) <= ts && std::abs(i - im) <= ti;
  const T c = s * i;
  T lo = std::max(im - ti, i - white), hi = std::min(im + ti, i);
  lo = std::max(lo, c / (sm + ts));
  if (sm - ts > T(0)) hi = std::min(hi, c / (sm - ts));
  return lo <= hi && hi > T(0);
}

}  // namespace

bool FloorModel::isFloor(const Hsi& p) const {
  const double k = options_.k_sigma;
  for (const FloorClass& c : classes_) {
    const double ts = k * std::max(c.sat_sigma, options_.min_sigma_sat);
    const double ti =
        k * std::max(c.int_sigma, options_.min_sigma_int) + options_.light_tolerance * c.int_mean;
    if (!inClassLessWhite(p.s, p.i, c.sat_mean, ts, c.int_mean, ti, options_.glare_white)) continue;
    if (c.chromatic) {
      if (p.s < options_.chroma_sat_min && options_.glare_white <= 0.0) continue;  // no valid hue
      if (p.s * p.i <= 0.0) continue;
      const double th = k * std::max(c.hue_sigma_deg, options_.min_sigma_hue_deg);
      if (hueDistance(p.h_deg, c.hue_mean_deg) > th) continue;
    }
    return true;
  }
  return false;
}

void FloorModel::rebuildTable() {
  static std::atomic<uint64_t> revisions{0};
  revision_ = ++revisions;
  const CellHsi& t = cellHsi();
  std::fill(table_.begin(), table_.end(), 0);
  const float k = static_cast<float>(options_.k_sigma);
  const auto chroma = static_cast<float>(options_.chroma_sat_min);
  for (const FloorClass& c : classes_) {
    // The AND of the class's binary hue, saturation and intensity tests, for every RGB cell.
    const float sm = static_cast<float>(c.sat_mean), im = static_cast<float>(c.int_mean);
    const float ts = k * static_cast<float>(std::max(c.sat_sigma, options_.min_sigma_sat));
    const float ti = k * static_cast<float>(std::max(c.int_sigma, options_.min_sigma_int)) +
                     static_cast<float>(options_.light_tolerance * c.int_mean);
    const float* S = t.s.data();
    const float* I = t.i.data();
    const float* H = t.h.data();
    uint8_t* out = table_.data();
    const auto white = static_cast<float>(options_.glare_white);
    if (white > 0.0f) {
      // The glare's test (isFloor's, cell by cell: not the hot path, the table is rebuilt on
      // learning and adapting only).
      const float hm = static_cast<float>(c.hue_mean_deg);
      const float th =
          k * static_cast<float>(std::max(c.hue_sigma_deg, options_.min_sigma_hue_deg));
      for (int x = 0; x < kCells; ++x) {
        bool in = inClassLessWhite(S[x], I[x], sm, ts, im, ti, white);
        if (in && c.chromatic) {
          float d = std::abs(H[x] - hm);
          d = std::min(d, 360.0f - d);
          in = S[x] * I[x] > 0.0f && d <= th;
        }
        out[x] = static_cast<uint8_t>(out[x] | static_cast<uint8_t>(in));
      }
      continue;
    }
    if (!c.chromatic) {
      for (int x = 0; x < kCells; ++x) {
        const bool in = std::abs(S[x] - sm) <= ts && std::abs(I[x] - im) <= ti;
        out[x] = static_cast<uint8_t>(out[x] | static_cast<uint8_t>(in));
      }
    } else {
      const float hm = static_cast<float>(c.hue_mean_deg);
      const float th =
          k * static_cast<float>(std::max(c.hue_sigma_deg, options_.min_sigma_hue_deg));
      for (int x = 0; x < kCells; ++x) {
        float d = std::abs(H[x] - hm);
        d = std::min(d, 360.0f - d);
        const bool in =
            S[x] >= chroma && d <= th && std::abs(S[x] - sm) <= ts && std::abs(I[x] - im) <= ti;
        out[x] = static_cast<uint8_t>(out[x] | static_cast<uint8_t>(in));
      }
    }
  }
}

void FloorModel::histogramFromClasses() {
  std::fill(hist_.begin(), hist_.end(), 0.0f);
  const int s_split = std::clamp(
      static_cast<int>(std::ceil(options_.chroma_sat_min * kSatBins - 1e-9)), 0, kSatBins);
  const auto gauss = [](double x, double m, double s) {
    const double z = (x - m) / std::max(s, 1e-3);
    return std::exp(-0.5 * z * z);
  };
  for (const FloorClass& c : classes_) {
    std::vector<double> w(kBins, 0.0);
    double sum = 0.0;
    for (int hb = 0; hb < kHueBins; ++hb) {
      const double hc = (hb + 0.5) * kHueBinDeg;
      const double wh = c.chromatic ? gauss(hueDistance(hc, c.hue_mean_deg), 0.0,
                                            c.hue_sigma_deg + 0.5 * kHueBinDeg)
                                    : (hb == 0 ? 1.0 : 0.0);
      if (wh < 1e-6) continue;
      for (int sb = c.chromatic ? s_split : 0; sb < (c.chromatic ? kSatBins : s_split); ++sb) {
        const double ws = gauss((sb + 0.5) / kSatBins, c.sat_mean, c.sat_sigma + 0.5 / kSatBins);
        for (int ib = 0; ib < kIntBins; ++ib) {
          const double x =
              wh * ws * gauss((ib + 0.5) / kIntBins, c.int_mean, c.int_sigma + 0.5 / kIntBins);
          if (x < 1e-6) continue;
          w[static_cast<std::size_t>((hb * kSatBins + sb) * kIntBins + ib)] = x;
          sum += x;
        }
      }
    }
    if (sum <= 0.0) continue;
    for (int b = 0; b < kBins; ++b) {
      hist_[static_cast<std::size_t>(b)] +=
          static_cast<float>(c.weight * w[static_cast<std::size_t>(b)] / sum);
    }
  }
}

FloorModel FloorModel::fromClasses(const FloorModelOptions& options,
                                   std::vector<FloorClass> classes) {
  FloorModel m(options);
  m.classes_ = std::move(classes);
  m.histogramFromClasses();
  m.rebuildTable();
  return m;
}

void FloorModel::save(const std::string& path) const {
  std::ostringstream os;
  os.precision(9);
  os << "# mmh floor model: the HSI background model of the floor (mmh perceive, the robot loop)\n"
     << "version: " << kFileVersion << "\n"
     << "options:\n"
     << "  chroma_sat_min: " << options_.chroma_sat_min << "\n"
     << "  k_sigma: " << options_.k_sigma << "\n"
     << "  min_sigma_hue_deg: " << options_.min_sigma_hue_deg << "\n"
     << "  min_sigma_sat: " << options_.min_sigma_sat << "\n"
     << "  min_sigma_int: " << options_.min_sigma_int << "\n"
     << "  min_class_fraction: " << options_.min_class_fraction << "\n"
     << "  max_classes: " << options_.max_classes << "\n"
     << "  adapt_rate: " << options_.adapt_rate << "\n"
     << "  light_tolerance: " << options_.light_tolerance << "\n"
     << "  glare_white: " << options_.glare_white << "\n"
     << "classes:\n";
  for (const FloorClass& c : classes_) {
    os << "  - {chromatic: " << (c.chromatic ? "true" : "false")
       << ", hue_mean_deg: " << c.hue_mean_deg << ", hue_sigma_deg: " << c.hue_sigma_deg
       << ", sat_mean: " << c.sat_mean << ", sat_sigma: " << c.sat_sigma
       << ", int_mean: " << c.int_mean << ", int_sigma: " << c.int_sigma << ", weight: " << c.weight
       << "}\n";
  }
  writeFileAtomic(path, os.str());
}

FloorModel FloorModel::load(const std::string& path) {
  const ConfigNode root = ConfigNode::loadFile(path);
  const int version = root.integer("version", 0, 1000000);
  if (version != kFileVersion) {
    root.fail("version", "floor model version " + std::to_string(version) +
                             " is not supported (this build reads version " +
                             std::to_string(kFileVersion) + ")");
  }
  const FloorModelOptions o = loadFloorModelOptions(root.child("options"));
  if (const std::string e = o.validate(); !e.empty()) root.fail("options", e);
  std::vector<FloorClass> classes;
  for (const ConfigNode& n : root.list("classes")) {
    FloorClass c;
    c.chromatic = n.boolean("chromatic");
    c.hue_mean_deg = n.number("hue_mean_deg", 0.0, 360.0);
    c.hue_sigma_deg = n.number("hue_sigma_deg", 0.0, 180.0);
    c.sat_mean = n.number("sat_mean", 0.0, 1.0);
    c.sat_sigma = n.number("sat_sigma", 0.0, 1.0);
    c.int_mean = n.number("int_mean", 0.0, 1.0);
    c.int_sigma = n.number("int_sigma", 0.0, 1.0);
    c.weight = n.number("weight", 0.0, 1.0);
    classes.push_back(c);
  }
  if (classes.empty()) root.fail("classes", "a floor model needs at least one class");
  root.finish();
  return fromClasses(o, std::move(classes));
}

}  // namespace mmh::perception
