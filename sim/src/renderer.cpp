#include "mmh/sim/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <random>
#include <vector>

namespace mmh::sim {

namespace {

inline uint64_t mix(uint64_t x) {  // splitmix64 finaliser
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// floor() without a libm call (the x86-64 baseline has no SSE4.1 round instruction).
inline int64_t fastFloor(float x) {
  const auto i = static_cast<int64_t>(x);
  return i - (static_cast<float>(i) > x ? 1 : 0);
}

/// Ray o + t d (t > 0) against the box [-hx, hx] x [-hy, hy] x [0, hz] (slab test): the entry
/// distance and the face normal when it enters before t_max.
inline void rayBox(const Eigen::Vector3f& half, const Eigen::Vector3f& o, const Eigen::Vector3f& d,
                   float t_max, float* t_hit, Eigen::Vector3f* normal) {
  const float lo[3] = {-half.x(), -half.y(), 0.0f}, hi[3] = {half.x(), half.y(), half.z()};
  float t0 = 0.0f, t1 = t_max, sign = 1.0f;
  int axis = -1;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-9f) {
      if (o[a] < lo[a] || o[a] > hi[a]) return;
      continue;
    }
    float ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
    float sg = -1.0f;
    if (ta > tb) {
      std::swap(ta, tb);
      sg = 1.0f;
    }
    if (ta > t0) {
      t0 = ta;
      axis = a;
      sign = sg;
    }
    t1 = std::min(t1, tb);
    if (t0 > t1) return;
  }
  if (axis >= 0 && t0 < t_max) {
    *t_hit = t0;
    *normal = Eigen::Vector3f::Zero();
    (*normal)[axis] = sign;
  }
}

/// Ray against the vertical cylinder of radius r from z = 0 to h (side and top cap).
inline void rayCylinder(float r, float h, const Eigen::Vector3f& o, const Eigen::Vector3f& d,
                        float* t_hit, Eigen::Vector3f* normal) {
  const float A = d.x() * d.x() + d.y() * d.y(), B = o.x() * d.x() + o.y() * d.y();
  const float C = o.x() * o.x() + o.y() * o.y() - r * r;
  const float disc = B * B - A * C;
  if (A > 1e-12f && disc >= 0.0f) {
    const float t = (-B - std::sqrt(disc)) / A;
    const float z = o.z() + t * d.z();
    if (t > 0.0f && z >= 0.0f && z <= h) {
      *t_hit = t;
      *normal = Eigen::Vector3f(o.x() + t * d.x(), o.y() + t * d.y(), 0.0f) / r;
    }
  }
  if (std::abs(d.z()) > 1e-9f) {
    const float t = (h - o.z()) / d.z();
    const float x = o.x() + t * d.x(), y = o.y() + t * d.y();
    if (t > 0.0f && t < *t_hit && x * x + y * y <= r * r) {
      *t_hit = t;
      *normal = Eigen::Vector3f(0, 0, 1);
    }
  }
}

struct MarkView {
  float cx, cy, c, s;  // centre and rotation W->K
  float a, b;          // strip half extents, or ring outer^2, inner^2
  bool ring;
  float r, g, bl;
};

struct SolidView {
  const Solid* solid;
  float cx, cy, c, s;
  int u0, v0, u1, v1;  // image rectangle that holds the solid's projection
};

}  // namespace

namespace {
constexpr int kTextureSide = 256;             // floor texture tile, cells (5.12 m at 2 cm)
constexpr std::size_t kNoisePairs = 1 << 19;  // more than one 640x480 frame
}  // namespace

/// The Gaussian table of a seed, shared by every renderer (and thread) that uses that seed.
std::shared_ptr<const std::vector<float>> Renderer::noiseTable(uint64_t seed) {
  static std::mutex mutex;
  static std::map<uint64_t, std::shared_ptr<const std::vector<float>>> tables;
  const std::lock_guard<std::mutex> lock(mutex);
  auto& table = tables[seed];
  if (!table) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<float> gauss(0.0f, 1.0f);
    auto t = std::make_shared<std::vector<float>>(2 * kNoisePairs);
    for (float& x : *t) x = gauss(rng);
    table = std::move(t);
  }
  return table;
}

Renderer::Renderer(const World& world) : world_(world) {
  texture_.resize(static_cast<std::size_t>(kTextureSide) * kTextureSide);
  for (std::size_t i = 0; i < texture_.size(); ++i) {
    texture_[i] = static_cast<float>(mix(i * 0x9E3779B1ULL) & 0xffff) * (2.0f / 65535.0f) - 1.0f;
  }
}

void Renderer::updateRays(const CameraIntrinsics& k) {
  const bool same = rays_valid_ && k.width == rays_for_.width && k.height == rays_for_.height &&
                    k.fx == rays_for_.fx && k.fy == rays_for_.fy && k.cx == rays_for_.cx &&
                    k.cy == rays_for_.cy && k.distortion == rays_for_.distortion;
  if (same) return;
  rays_.create(k.height, k.width, CV_32FC2);
  if (k.hasDistortion()) {
    std::vector<cv::Point2f> px, out;
    px.reserve(static_cast<std::size_t>(k.width) * k.height);
    for (int v = 0; v < k.height; ++v) {
      for (int u = 0; u < k.width; ++u)
        px.emplace_back(static_cast<float>(u), static_cast<float>(v));
    }
    const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
    cv::undistortPoints(px, out, K, std::vector<double>(k.distortion.begin(), k.distortion.end()));
    std::copy(out.begin(), out.end(), rays_.ptr<cv::Point2f>(0));
  } else {
    for (int v = 0; v < k.height; ++v) {
      auto* r = rays_.ptr<cv::Point2f>(v);
      for (int u = 0; u < k.width; ++u) {
        r[u] = cv::Point2f(static_cast<float>((u - k.cx) / k.fx),
                           static_cast<float>((v - k.cy) / k.fy));
      }
    }
  }
  rays_for_ = k;
  rays_valid_ = true;
}

namespace {

constexpr float kGridCell = 0.1f;  ///< m, cell of the mark lookup grid on the floor

/// Axis-aligned bounds of the view's floor footprint (rays of the border pixels); unbounded when
/// a border ray does not reach the floor.
struct Footprint {
  bool bounded = false;
  float xmin = 0, xmax = 0, ymin = 0, ymax = 0;
};

Footprint viewFootprint(const cv::Mat& rays, const Eigen::Matrix3f& R, const Eigen::Vector3f& o) {
  Footprint f;
  float xmin = 1e9f, xmax = -1e9f, ymin = 1e9f, ymax = -1e9f;
  if (o.z() <= 0.0f) return f;
  const int W = rays.cols, H = rays.rows;
  for (int i = 0; i <= 16; ++i) {
    const int us[4] = {i * (W - 1) / 16, i * (W - 1) / 16, 0, W - 1};
    const int vs[4] = {0, H - 1, i * (H - 1) / 16, i * (H - 1) / 16};
    for (int j = 0; j < 4; ++j) {
      const cv::Point2f n = rays.at<cv::Point2f>(vs[j], us[j]);
      const Eigen::Vector3f d = R * Eigen::Vector3f(n.x, n.y, 1.0f);
      if (d.z() >= -1e-6f) return f;
      const float t = -o.z() / d.z();
      xmin = std::min(xmin, o.x() + t * d.x());
      xmax = std::max(xmax, o.x() + t * d.x());
      ymin = std::min(ymin, o.y() + t * d.y());
      ymax = std::max(ymax, o.y() + t * d.y());
    }
  }
  return {true, xmin, xmax, ymin, ymax};
}

MarkView markView(const FloorMark& m) {
  MarkView mv;
  mv.cx = static_cast<float>(m.X_WK.x);
  mv.cy = static_cast<float>(m.X_WK.y);
  mv.c = static_cast<float>(std::cos(m.X_WK.yaw));
  mv.s = static_cast<float>(std::sin(m.X_WK.yaw));
  mv.ring = m.shape == FloorMark::Shape::kRing;
  if (mv.ring) {
    mv.a = static_cast<float>(m.outer_radius_m * m.outer_radius_m);
    mv.b = static_cast<float>(m.inner_radius_m * m.inner_radius_m);
  } else {
    mv.a = static_cast<float>(0.5 * m.length_m);
    mv.b = static_cast<float>(0.5 * m.width_m);
  }
  mv.r = static_cast<float>(m.color[0]);
  mv.g = static_cast<float>(m.color[1]);
  mv.bl = static_cast<float>(m.color[2]);
  return mv;
}

/// The marks near the view, and a uniform grid over the footprint: each floor point tests only
/// the marks whose bounding circle overlaps its cell (usually none).
class MarkGrid {
 public:
  MarkGrid(const World& world, const Footprint& f) {
    std::vector<float> radius;
    for (const FloorMark& m : world.marks) {
      const float r = static_cast<float>(m.boundingRadius());
      const float mx = static_cast<float>(m.X_WK.x), my = static_cast<float>(m.X_WK.y);
      if (f.bounded && (mx + r < f.xmin || mx - r > f.xmax || my + r < f.ymin || my - r > f.ymax))
        continue;
      marks_.push_back(markView(m));
      radius.push_back(r);
    }
    if (marks_.empty() || !f.bounded) return;
    x0_ = f.xmin;
    y0_ = f.ymin;
    w_ = std::max(1, static_cast<int>(std::ceil((f.xmax - f.xmin) / kGridCell)) + 1);
    h_ = std::max(1, static_cast<int>(std::ceil((f.ymax - f.ymin) / kGridCell)) + 1);
    std::vector<std::vector<int>> cells(static_cast<std::size_t>(w_) * h_);
    for (std::size_t i = 0; i < marks_.size(); ++i) {
      const int c0 = std::max(0, static_cast<int>((marks_[i].cx - radius[i] - x0_) / kGridCell));
      const int c1 =
          std::min(w_ - 1, static_cast<int>((marks_[i].cx + radius[i] - x0_) / kGridCell));
      const int r0 = std::max(0, static_cast<int>((marks_[i].cy - radius[i] - y0_) / kGridCell));
      const int r1 =
          std::min(h_ - 1, static_cast<int>((marks_[i].cy + radius[i] - y0_) / kGridCell));
      for (int y = r0; y <= r1; ++y) {
        for (int x = c0; x <= c1; ++x)
          cells[static_cast<std::size_t>(y) * w_ + x].push_back(static_cast<int>(i));
      }
    }
    start_.reserve(cells.size() + 1);
    for (const auto& c : cells) {
      start_.push_back(static_cast<int>(index_.size()));
      index_.insert(index_.end(), c.begin(), c.end());
    }
    start_.push_back(static_cast<int>(index_.size()));
  }

  /// The colour of the mark at floor point (x, y) into col; false when no mark is there.
  bool shade(float x, float y, float col[3]) const {
    int first = 0, last = static_cast<int>(marks_.size());
    const bool grid = !start_.empty();
    if (grid) {
      const int gx = static_cast<int>((x - x0_) * (1.0f / kGridCell));
      const int gy = static_cast<int>((y - y0_) * (1.0f / kGridCell));
      if (gx < 0 || gy < 0 || gx >= w_ || gy >= h_) return false;
      first = start_[gy * w_ + gx];
      last = start_[gy * w_ + gx + 1];
    }
    for (int mi = first; mi < last; ++mi) {
      const MarkView& m = marks_[grid ? index_[mi] : mi];
      const float ex = x - m.cx, ey = y - m.cy;
      bool in;
      if (m.ring) {
        const float r2 = ex * ex + ey * ey;
        in = r2 <= m.a && r2 >= m.b;
      } else {
        const float kx = m.c * ex + m.s * ey, ky = -m.s * ex + m.c * ey;
        in = std::abs(kx) <= m.a && std::abs(ky) <= m.b;
      }
      if (in) {
        col[0] = m.r;
        col[1] = m.g;
        col[2] = m.bl;
        return true;
      }
    }
    return false;
  }

 private:
  std::vector<MarkView> marks_;
  float x0_ = 0, y0_ = 0;
  int w_ = 0, h_ = 0;
  std::vector<int> start_, index_;
};

/// Solids culled to the image rectangle of their projected bounding box (all pixels when a
/// corner is behind the camera; a margin for lens distortion).
std::vector<SolidView> cullSolids(const World& world, const Eigen::Isometry3d& X_WC,
                                  const CameraIntrinsics& k) {
  std::vector<SolidView> solids;
  const Eigen::Isometry3d X_CW = X_WC.inverse();
  for (const Solid& s : world.solids) {
    SolidView sv{&s,
                 static_cast<float>(s.X_WS.x),
                 static_cast<float>(s.X_WS.y),
                 static_cast<float>(std::cos(s.X_WS.yaw)),
                 static_cast<float>(std::sin(s.X_WS.yaw)),
                 0,
                 0,
                 k.width - 1,
                 k.height - 1};
    const bool box = s.shape == Solid::Shape::kBox;
    const double hx = box ? 0.5 * s.size_m.x() : s.radius_m;
    const double hy = box ? 0.5 * s.size_m.y() : s.radius_m;
    const double hz = box ? s.size_m.z() : s.height_m;
    double umin = 1e18, umax = -1e18, vmin = 1e18, vmax = -1e18;
    bool all_in_front = true;
    for (int c = 0; c < 8 && all_in_front; ++c) {
      const Eigen::Vector2d p_W = s.X_WS.apply({(c & 1) ? hx : -hx, (c & 2) ? hy : -hy});
      const Eigen::Vector3d p_C = X_CW * Eigen::Vector3d(p_W.x(), p_W.y(), (c & 4) ? hz : 0.0);
      if (p_C.z() < 1e-3) {
        all_in_front = false;
        break;
      }
      const double u = k.fx * p_C.x() / p_C.z() + k.cx, v = k.fy * p_C.y() / p_C.z() + k.cy;
      umin = std::min(umin, u);
      umax = std::max(umax, u);
      vmin = std::min(vmin, v);
      vmax = std::max(vmax, v);
    }
    if (all_in_front) {
      const double margin = k.hasDistortion() ? 0.25 * k.width : 2.0;
      if (umax + margin < 0 || vmax + margin < 0 || umin - margin > k.width - 1 ||
          vmin - margin > k.height - 1) {
        continue;  // entirely outside the image
      }
      sv.u0 = static_cast<int>(std::max(0.0, umin - margin));
      sv.v0 = static_cast<int>(std::max(0.0, vmin - margin));
      sv.u1 = static_cast<int>(std::min(k.width - 1.0, umax + margin));
      sv.v1 = static_cast<int>(std::min(k.height - 1.0, vmax + margin));
    }
    solids.push_back(sv);
  }
  return solids;
}

const Eigen::Vector3f kLight = Eigen::Vector3f(0.3f, 0.2f, 0.93f).normalized();

/// Ray o + t d against the culled solids seen at pixel (u, v): when one is nearer than *t_best,
/// its Lambert-shaded colour goes into col and true is returned.
bool traceSolids(const std::vector<SolidView>& solids, int u, int v, const Eigen::Vector3f& o,
                 const Eigen::Vector3f& d, float* t_best, float col[3]) {
  bool hit = false;
  for (const SolidView& sv : solids) {
    if (u < sv.u0 || u > sv.u1 || v < sv.v0 || v > sv.v1) continue;
    const Solid& s = *sv.solid;
    // Ray in the solid's frame (rotation about z only).
    const float px = o.x() - sv.cx, py = o.y() - sv.cy;
    const Eigen::Vector3f o_S(sv.c * px + sv.s * py, -sv.s * px + sv.c * py, o.z());
    const Eigen::Vector3f d_S(sv.c * d.x() + sv.s * d.y(), -sv.s * d.x() + sv.c * d.y(), d.z());
    float t_hit = std::numeric_limits<float>::infinity();
    Eigen::Vector3f n_local(0, 0, 1);
    if (s.shape == Solid::Shape::kBox) {
      const Eigen::Vector3f half(static_cast<float>(0.5 * s.size_m.x()),
                                 static_cast<float>(0.5 * s.size_m.y()),
                                 static_cast<float>(s.size_m.z()));
      rayBox(half, o_S, d_S, *t_best, &t_hit, &n_local);
    } else {
      rayCylinder(static_cast<float>(s.radius_m), static_cast<float>(s.height_m), o_S, d_S, &t_hit,
                  &n_local);
    }
    if (t_hit < *t_best) {
      *t_best = t_hit;
      hit = true;
      const Eigen::Vector3f n(sv.c * n_local.x() - sv.s * n_local.y(),
                              sv.s * n_local.x() + sv.c * n_local.y(), n_local.z());
      const float shade = 0.55f + 0.45f * std::abs(n.dot(kLight));
      for (int i = 0; i < 3; ++i) col[i] = static_cast<float>(s.color[i]) * shade;
    }
  }
  return hit;
}

}  // namespace

/// What every pixel of one frame shares.
struct Renderer::Frame {
  Eigen::Matrix3f R;
  Eigen::Vector3f o;
  std::unique_ptr<MarkGrid> grid;
  std::vector<SolidView> solids;
  float sigma = 0.0f, light_gain = 1.0f;
  std::size_t noise_offset = 0;
};

void Renderer::shadeRow(const Frame& f, int v, uint8_t* out) const {
  const cv::Point2f* ray = rays_.ptr<cv::Point2f>(v);
  const float floor_rgb[3] = {static_cast<float>(world_.floor.color[0]),
                              static_cast<float>(world_.floor.color[1]),
                              static_cast<float>(world_.floor.color[2])};
  const float tex_amp = static_cast<float>(world_.floor.texture_amplitude);
  const float inv_cell = static_cast<float>(1.0 / world_.floor.texture_cell_m);
  const float* noise = noise_->data();
  const int width = rays_.cols;
  for (int u = 0; u < width; ++u) {
    const Eigen::Vector3f d = f.R * Eigen::Vector3f(ray[u].x, ray[u].y, 1.0f);
    float t_best = std::numeric_limits<float>::infinity();
    float col[3] = {static_cast<float>(world_.wall_color[0]),
                    static_cast<float>(world_.wall_color[1]),
                    static_cast<float>(world_.wall_color[2])};
    bool floor_hit = false;
    if (d.z() < -1e-7f) {
      t_best = -f.o.z() / d.z();
      floor_hit = true;
    }
    if (traceSolids(f.solids, u, v, f.o, d, &t_best, col)) floor_hit = false;
    if (floor_hit) {
      const float x = f.o.x() + t_best * d.x(), y = f.o.y() + t_best * d.y();
      std::copy(floor_rgb, floor_rgb + 3, col);
      const bool on_mark = f.grid->shade(x, y, col);
      const auto cx = static_cast<std::size_t>(fastFloor(x * inv_cell)) & (kTextureSide - 1);
      const auto cy = static_cast<std::size_t>(fastFloor(y * inv_cell)) & (kTextureSide - 1);
      const float tex = texture_[cy * kTextureSide + cx] * tex_amp * (on_mark ? 0.4f : 1.0f);
      for (float& c : col) c += tex;
    }
    // Gaussian sensor noise: one sample for intensity, a smaller one for colour. BGR order.
    const std::size_t ni =
        2 * ((f.noise_offset + static_cast<std::size_t>(v) * width + u) % kNoisePairs);
    const float n = f.sigma * noise[ni];
    const float nc = f.sigma * 0.5f * noise[ni + 1];
    out[3 * u + 0] = cv::saturate_cast<uint8_t>(f.light_gain * col[2] + n - nc);
    out[3 * u + 1] = cv::saturate_cast<uint8_t>(f.light_gain * col[1] + n);
    out[3 * u + 2] = cv::saturate_cast<uint8_t>(f.light_gain * col[0] + n + nc);
  }
}

void Renderer::render(const Eigen::Isometry3d& X_WC, const CameraIntrinsics& k, double noise_sigma,
                      uint64_t seed, uint64_t frame_index, cv::Mat& bgr) {
  updateRays(k);
  if (!noise_ || noise_seed_ != seed) {
    noise_ = noiseTable(seed);
    noise_seed_ = seed;
  }
  bgr.create(k.height, k.width, CV_8UC3);
  Frame f;
  f.R = X_WC.linear().cast<float>();
  f.o = X_WC.translation().cast<float>();
  f.grid = std::make_unique<MarkGrid>(world_, viewFootprint(rays_, f.R, f.o));
  f.solids = cullSolids(world_, X_WC, k);
  f.sigma = static_cast<float>(noise_sigma);
  f.light_gain = static_cast<float>(world_.illumination);
  f.noise_offset =
      static_cast<std::size_t>(mix(seed ^ mix(frame_index + 0x51ed27ULL)) % kNoisePairs);
  cv::parallel_for_(cv::Range(0, k.height), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) shadeRow(f, v, bgr.ptr<uint8_t>(v));
  });
}

}  // namespace mmh::sim
