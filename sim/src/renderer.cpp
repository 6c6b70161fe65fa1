#include "mmh/sim/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <random>
#include <vector>

#include "mmh/common/simd.hpp"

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
  float a, b;          // strip half extents, or ring outer^2, inner^2 (dirt: radius^2, 0)
  bool ring;
  float r, g, bl;
  uint16_t id;  // surface id: 1 + mark index, kDirtId + dirt index
};

constexpr uint16_t kFloorId = 0, kDirtId = 10000, kSolidId = 20000, kSelfId = 30000,
                   kWallId = 65535;
constexpr int kGlareStep = 4;  ///< the glare is evaluated every 4th pixel each way

struct SolidView {
  const Solid* solid;
  float cx, cy, c, s;
  int u0, v0, u1, v1;                    // image rectangle that holds the solid's projection
  const Workpiece* workpiece = nullptr;  // instead of `solid`: a box with a full 3D pose
  uint16_t id = kSolidId;                // its surface id (kSolidId + i, or kSelfId + i)
  Eigen::Matrix3f R_PW = Eigen::Matrix3f::Identity();
  Eigen::Vector3f p_WP = Eigen::Vector3f::Zero();
  // Set once per frame (setSpanShape): a box's extent in its frame, or a cylinder's.
  bool cylinder = false;
  float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};  // box: [lo, hi]; cylinder: hi = (r, r, h)
  float face_col[6][3] = {};  // box: each face's colour (2 axis + 1 for +); cylinder: 1 the cap
};

}  // namespace

namespace {
constexpr int kTextureSide = 256;             // floor texture tile, cells (5.12 m at 2 cm)
constexpr std::size_t kNoisePairs = 1 << 19;  // more than one 640x480 frame
/// Each block of the noise table runs a row (up to 8192 px) past kNoisePairs, repeating its
/// start, so that a row's samples are always contiguous.
constexpr std::size_t kNoiseStride = kNoisePairs + 8192;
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
    auto t = std::make_shared<std::vector<float>>(2 * kNoiseStride);
    for (std::size_t block = 0; block < 2; ++block) {
      float* p = t->data() + block * kNoiseStride;
      for (std::size_t i = 0; i < kNoisePairs; ++i) p[i] = gauss(rng);
      std::copy(p, p + (kNoiseStride - kNoisePairs), p + kNoisePairs);
    }
    table = std::move(t);
  }
  return table;
}

Renderer::Renderer(const World& world, const RenderEffects& effects)
    : world_(world), effects_(effects) {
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
  std::vector<cv::Mat> planes;
  cv::split(rays_, planes);
  rays_x_ = planes[0];
  rays_y_ = planes[1];
  rays_for_ = k;
  rays_valid_ = true;
}

Renderer::~Renderer() = default;

namespace {

constexpr float kGridCell = 0.1f;        ///< m, cell of the mark lookup grid on the floor
constexpr float kMaxFootprintM = 40.0f;  ///< a view's floor wider than this: no grid, no culling

/// The floor plane n . p = c (tilted about the pivot below the robot) and ray hits on it.
struct FloorPlane {
  Eigen::Vector3f n{0, 0, 1};
  float c = 0.0f;
  /// Ray parameter of the hit, or a negative value when the ray does not go down onto it.
  float hit(const Eigen::Vector3f& o, const Eigen::Vector3f& d) const {
    const float den = n.dot(d);
    if (den > -1e-7f) return -1.0f;
    return (c - n.dot(o)) / den;
  }
};

/// Axis-aligned bounds of the view's floor footprint (rays of the border pixels); unbounded when
/// a border ray does not reach the floor.
struct Footprint {
  bool bounded = false;
  float xmin = 0, xmax = 0, ymin = 0, ymax = 0;
  bool overlaps(float x, float y, float r) const {
    return !bounded || !(x + r < xmin || x - r > xmax || y + r < ymin || y - r > ymax);
  }
};

Footprint viewFootprint(const cv::Mat& rays, const Eigen::Matrix3f& R, const Eigen::Vector3f& o,
                        const FloorPlane& plane) {
  Footprint f;
  float xmin = 1e9f, xmax = -1e9f, ymin = 1e9f, ymax = -1e9f;
  const int W = rays.cols, H = rays.rows;
  for (int i = 0; i <= 16; ++i) {
    const int us[4] = {i * (W - 1) / 16, i * (W - 1) / 16, 0, W - 1};
    const int vs[4] = {0, H - 1, i * (H - 1) / 16, i * (H - 1) / 16};
    for (int j = 0; j < 4; ++j) {
      const cv::Point2f n = rays.at<cv::Point2f>(vs[j], us[j]);
      const Eigen::Vector3f d = R * Eigen::Vector3f(n.x, n.y, 1.0f);
      const float t = plane.hit(o, d);
      if (t <= 0.0f) return f;
      xmin = std::min(xmin, o.x() + t * d.x());
      xmax = std::max(xmax, o.x() + t * d.x());
      ymin = std::min(ymin, o.y() + t * d.y());
      ymax = std::max(ymax, o.y() + t * d.y());
    }
  }
  // A view that reaches nearly to the horizon (a camera tilted up while the arm moves or stalls)
  // is taken as unbounded: its footprint's mark grid would need a cell every 10 cm out to
  // kilometres (a stalled joint's frames asked for 24 GB).
  if (xmax - xmin > kMaxFootprintM || ymax - ymin > kMaxFootprintM) return f;
  // A margin for the subsamples and the motion of a blurred frame.
  return {true, xmin - 0.05f, xmax + 0.05f, ymin - 0.05f, ymax + 0.05f};
}

MarkView markView(const FloorMark& m, uint16_t id) {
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
  mv.id = id;
  return mv;
}

MarkView dirtView(const Dirt& d, uint16_t id) {
  MarkView mv{static_cast<float>(d.p_W.x()),
              static_cast<float>(d.p_W.y()),
              1.0f,
              0.0f,
              static_cast<float>(d.radius_m * d.radius_m),
              0.0f,
              true,
              static_cast<float>(d.color[0]),
              static_cast<float>(d.color[1]),
              static_cast<float>(d.color[2]),
              id};
  return mv;
}

/// The marks and dirt near the view, and a uniform grid over the footprint: each floor point
/// tests only the patches whose bounding circle overlaps its cell (usually none). Dirt is listed
/// first, so it hides the marks below it.
class MarkGrid {
 public:
  MarkGrid(const World& world, const Footprint& f) {
    std::vector<float> radius;
    for (std::size_t i = 0; i < world.dirt.size(); ++i) {
      const Dirt& d = world.dirt[i];
      const auto r = static_cast<float>(d.radius_m);
      if (!f.overlaps(static_cast<float>(d.p_W.x()), static_cast<float>(d.p_W.y()), r)) continue;
      marks_.push_back(dirtView(d, static_cast<uint16_t>(kDirtId + i)));
      radius.push_back(r);
    }
    for (std::size_t i = 0; i < world.marks.size(); ++i) {
      const FloorMark& m = world.marks[i];
      const auto r = static_cast<float>(m.boundingRadius());
      if (!f.overlaps(static_cast<float>(m.X_WK.x), static_cast<float>(m.X_WK.y), r)) continue;
      marks_.push_back(markView(m, static_cast<uint16_t>(1 + i)));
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

  bool empty() const { return marks_.empty(); }

  /// The colour of the patch at floor point (x, y) into col; its surface id, kFloorId for none.
  uint16_t shade(float x, float y, float col[3]) const {
    int first = 0, last = static_cast<int>(marks_.size());
    const bool grid = !start_.empty();
    if (grid) {
      const int gx = static_cast<int>((x - x0_) * (1.0f / kGridCell));
      const int gy = static_cast<int>((y - y0_) * (1.0f / kGridCell));
      if (gx < 0 || gy < 0 || gx >= w_ || gy >= h_) return kFloorId;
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
        return m.id;
      }
    }
    return kFloorId;
  }

 private:
  std::vector<MarkView> marks_;
  float x0_ = 0, y0_ = 0;
  int w_ = 0, h_ = 0;
  std::vector<int> start_, index_;
};

/// The image rectangle (with a margin for lens distortion) that holds the projection of the 8
/// corners; false when it lies wholly outside the image. A corner behind the camera leaves the
/// whole image.
template <typename CornerFn>
bool projectedRect(const Eigen::Isometry3d& X_CW, const CameraIntrinsics& k, CornerFn corner,
                   int rect[4]) {
  double umin = 1e18, umax = -1e18, vmin = 1e18, vmax = -1e18;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d p_C = X_CW * corner(c);
    if (p_C.z() < 1e-3) {
      rect[0] = 0;
      rect[1] = 0;
      rect[2] = k.width - 1;
      rect[3] = k.height - 1;
      return true;
    }
    const double u = k.fx * p_C.x() / p_C.z() + k.cx, v = k.fy * p_C.y() / p_C.z() + k.cy;
    umin = std::min(umin, u);
    umax = std::max(umax, u);
    vmin = std::min(vmin, v);
    vmax = std::max(vmax, v);
  }
  const double margin = k.hasDistortion() ? 0.25 * k.width : 2.0;
  if (umax + margin < 0 || vmax + margin < 0 || umin - margin > k.width - 1 ||
      vmin - margin > k.height - 1) {
    return false;
  }
  rect[0] = static_cast<int>(std::max(0.0, umin - margin));
  rect[1] = static_cast<int>(std::max(0.0, vmin - margin));
  rect[2] = static_cast<int>(std::min(k.width - 1.0, umax + margin));
  rect[3] = static_cast<int>(std::min(k.height - 1.0, vmax + margin));
  return true;
}

/// A solid view in the image rectangle of its 8 corners; false when it is outside the image.
template <typename CornerFn>
bool placeView(const Eigen::Isometry3d& X_CW, const CameraIntrinsics& k, CornerFn corner,
               SolidView* sv) {
  int rect[4];
  if (!projectedRect(X_CW, k, corner, rect)) return false;
  sv->u0 = rect[0];
  sv->v0 = rect[1];
  sv->u1 = rect[2];
  sv->v1 = rect[3];
  return true;
}

/// Boxes with a full pose (workpieces, plates, the camera's attached boxes) culled to the image
/// rectangle of their projected corners, appended to `views`.
void cullBoxes(const std::vector<const Workpiece*>& boxes, const Eigen::Isometry3d& X_CW,
               const CameraIntrinsics& k, std::vector<SolidView>* views) {
  for (const Workpiece* box : boxes) {
    const Workpiece& wp = *box;
    SolidView sv{nullptr, 0, 0, 1, 0, 0, 0, k.width - 1, k.height - 1};
    sv.workpiece = &wp;
    sv.R_PW = wp.X_WP.linear().transpose().cast<float>();
    sv.p_WP = wp.X_WP.translation().cast<float>();
    const auto corner = [&](int c) {
      return Eigen::Vector3d(wp.X_WP * Eigen::Vector3d((c & 1 ? 0.5 : -0.5) * wp.size_m.x(),
                                                       (c & 2 ? 0.5 : -0.5) * wp.size_m.y(),
                                                       (c & 4) ? wp.size_m.z() : 0.0));
    };
    if (placeView(X_CW, k, corner, &sv)) views->push_back(sv);
  }
}

/// Solids and workpieces culled to the image rectangle of their projected bounding box (all
/// pixels when a corner is behind the camera; a margin for lens distortion).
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
    const auto corner = [&](int c) {
      const Eigen::Vector2d p_W = s.X_WS.apply({(c & 1) ? hx : -hx, (c & 2) ? hy : -hy});
      return Eigen::Vector3d(p_W.x(), p_W.y(), (c & 4) ? hz : 0.0);
    };
    if (placeView(X_CW, k, corner, &sv)) solids.push_back(sv);
  }
  std::vector<const Workpiece*> boxes;  // the workpieces and the fixtures' plates
  for (const Workpiece& wp : world.workpieces) boxes.push_back(&wp);
  for (const PlaceFixture& f : world.fixtures) boxes.push_back(&f.plate);
  for (const Workpiece& b : world.on_base) boxes.push_back(&b);
  cullBoxes(boxes, X_CW, k, &solids);
  for (std::size_t i = 0; i < solids.size(); ++i) {
    solids[i].id = static_cast<uint16_t>(kSolidId + i);
  }
  return solids;
}

/// A mark or dirt patch and the image rectangle that holds it.
struct MarkSpan {
  MarkView mark;
  int u0, v0, u1, v1;
};

/// The image rectangle of a floor disc (centre, radius) on the floor plane z = 0 near the view;
/// false when it is outside the image. Corners behind the camera: the whole image.
bool discRect(const Eigen::Isometry3d& X_CW, const CameraIntrinsics& k, double x, double y,
              double r, double slope, int rect[4]) {
  // The floor may be tilted: the disc's points lie within +-slope*distance of z = 0... bounded
  // by a box of half-height `slope`.
  return projectedRect(
      X_CW, k,
      [&](int c) {
        return Eigen::Vector3d(x + ((c & 1) ? r : -r), y + ((c & 2) ? r : -r),
                               (c & 4) ? slope : -slope);
      },
      rect);
}

const Eigen::Vector3f kLight = Eigen::Vector3f(0.3f, 0.2f, 0.93f).normalized();

/// Ray o + t d against the culled solids seen at pixel (u, v): when one is nearer than *t_best,
/// its Lambert-shaded colour goes into col and its surface id is returned (else kFloorId).
/// `solids` holds `count` views, each with its id.
uint16_t traceSolids(const SolidView* solids, std::size_t count, int u, int v,
                     const Eigen::Vector3f& o, const Eigen::Vector3f& d, float* t_best,
                     float col[3]) {
  uint16_t hit = kFloorId;
  for (std::size_t i = 0; i < count; ++i) {
    const SolidView& sv = solids[i];
    if (u < sv.u0 || u > sv.u1 || v < sv.v0 || v > sv.v1) continue;
    if (sv.workpiece) {
      // A box with a full pose: the ray in its frame P.
      const Workpiece& wp = *sv.workpiece;
      const Eigen::Vector3f o_P = sv.R_PW * (o - sv.p_WP), d_P = sv.R_PW * d;
      const Eigen::Vector3f half(static_cast<float>(0.5 * wp.size_m.x()),
                                 static_cast<float>(0.5 * wp.size_m.y()),
                                 static_cast<float>(wp.size_m.z()));
      float t_hit = std::numeric_limits<float>::infinity();
      Eigen::Vector3f n_P(0, 0, 1);
      rayBox(half, o_P, d_P, *t_best, &t_hit, &n_P);
      if (t_hit < *t_best) {
        *t_best = t_hit;
        hit = sv.id;
        const Eigen::Vector3f n = sv.R_PW.transpose() * n_P;
        const float shade = 0.55f + 0.45f * std::abs(n.dot(kLight));
        const Rgb& c = n_P.z() > 0.5f ? wp.top_color : wp.color;
        for (int ch = 0; ch < 3; ++ch) col[ch] = static_cast<float>(c[ch]) * shade;
      }
      continue;
    }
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
      hit = sv.id;
      const Eigen::Vector3f n(sv.c * n_local.x() - sv.s * n_local.y(),
                              sv.s * n_local.x() + sv.c * n_local.y(), n_local.z());
      const float shade = 0.55f + 0.45f * std::abs(n.dot(kLight));
      for (int ch = 0; ch < 3; ++ch) col[ch] = static_cast<float>(s.color[ch]) * shade;
    }
  }
  return hit;
}

/// A solid's footprint for contact shadows.
struct ShadowCaster {
  float cx, cy, c, s, hx, hy;            // box half extents; cylinder: hx = radius, hy < 0
  float reach;                           // bounding radius of the shadow
  int u0 = 0, v0 = 0, u1 = -1, v1 = -1;  // image rectangle of that bound
};

/// Light left at floor point (x, y) by the contact shadows of the solids: 1 - depth exp(-d / L)
/// of the nearest footprint distance d.
float shadowFactor(const ShadowCaster* first, const ShadowCaster* last, float x, float y,
                   float inv_len, float depth) {
  float light = 1.0f;
  for (const ShadowCaster* it = first; it != last; ++it) {
    const ShadowCaster& sc = *it;
    const float ex = x - sc.cx, ey = y - sc.cy;
    if (ex * ex + ey * ey > sc.reach * sc.reach) continue;
    float dist;
    if (sc.hy < 0.0f) {
      dist = std::max(0.0f, std::sqrt(ex * ex + ey * ey) - sc.hx);
    } else {
      const float lx = std::abs(sc.c * ex + sc.s * ey) - sc.hx;
      const float ly = std::abs(-sc.s * ex + sc.c * ey) - sc.hy;
      dist = std::hypot(std::max(lx, 0.0f), std::max(ly, 0.0f));
    }
    light = std::min(light, 1.0f - depth * std::exp(-dist * inv_len));
  }
  return light;
}

/// The footprint distance `shadowFactor` uses, over a span of floor points, vectorised (-1 beyond
/// the caster's reach): a box's by hypot as glibc's hypotf computes it (in double: the squares
/// exact, one rounding each for the sum, the root and the float), a disc's by sqrtf.
MMH_SIMD_CLONES void shadowDistSpan(const ShadowCaster& sc, const float* __restrict X,
                                    const float* __restrict Y, float* __restrict dist, int n) {
  const float cx = sc.cx, cy = sc.cy, c = sc.c, s = sc.s, hx = sc.hx, hy = sc.hy;
  const float r2 = sc.reach * sc.reach;
  if (hy < 0.0f) {
    for (int i = 0; i < n; ++i) {
      const float ex = X[i] - cx, ey = Y[i] - cy;
      const float d = std::max(0.0f, std::sqrt(ex * ex + ey * ey) - hx);
      dist[i] = ex * ex + ey * ey > r2 ? -1.0f : d;
    }
    return;
  }
  for (int i = 0; i < n; ++i) {
    const float ex = X[i] - cx, ey = Y[i] - cy;
    const float mx = std::max(std::abs(c * ex + s * ey) - hx, 0.0f);
    const float my = std::max(std::abs(-s * ex + c * ey) - hy, 0.0f);
    const auto d =
        static_cast<float>(std::sqrt(static_cast<double>(mx) * mx + static_cast<double>(my) * my));
    dist[i] = ex * ex + ey * ey > r2 ? -1.0f : d;
  }
}

/// The contact shadows' light on a row's floor colour planes over [u0, u1) (not on the wall:
/// there the factor is 1, exactly).
MMH_SIMD_CLONES void applyLightSpan(const uint16_t* __restrict ids, const float* __restrict light,
                                    float* __restrict col, int W, int u0, int u1) {
  float* __restrict cr = col;
  float* __restrict cg = col + W;
  float* __restrict cb = col + 2 * W;
  for (int u = u0; u < u1; ++u) {
    const float l = ids[u] == kWallId ? 1.0f : light[u];
    cr[u] *= l;
    cg[u] *= l;
    cb[u] *= l;
  }
}

/// The hall's ceiling lights mirrored by a glossy floor (Floor::glare): Blinn-Phong with the
/// floor's normal up, summed over the 3 x 3 lights of the grid around where the mirrored view ray
/// meets the lights' plane (at a floor's shininess the others add less than a grey level).
struct Glare {
  float strength = 0.0f, shininess = 1.0f, spacing = 1.0f, inv_spacing = 1.0f, height = 1.0f;
  float x0 = 0.0f, y0 = 0.0f;
  float cos_min = 1.0f;  ///< below this a light's highlight adds under a quarter grey level

  static Glare of(const Floor& f) {
    Glare g;
    g.strength = static_cast<float>(f.glare);
    g.shininess = static_cast<float>(f.glare_shininess);
    g.spacing = static_cast<float>(f.light_spacing_m);
    g.inv_spacing = 1.0f / g.spacing;
    g.height = static_cast<float>(f.light_height_m);
    g.x0 = static_cast<float>(f.light_origin_xy_m.x());
    g.y0 = static_cast<float>(f.light_origin_xy_m.y());
    if (f.glare > 0.0) {
      g.cos_min = static_cast<float>(std::pow(0.25 / f.glare, 1.0 / f.glare_shininess));
    }
    return g;
  }
  bool on() const { return strength > 0.0f; }
  /// The white light (grey levels before the gain) the floor at (x, y) sends towards o.
  float at(const Eigen::Vector3f& o, float x, float y) const {
    const float vx = o.x() - x, vy = o.y() - y, vz = o.z();
    if (vz <= 0.0f) return 0.0f;
    const float iv = 1.0f / std::sqrt(vx * vx + vy * vy + vz * vz);
    const float k = height / vz;
    const float gx = (x - vx * k - x0) * inv_spacing, gy = (y - vy * k - y0) * inv_spacing;
    const float i0 = std::floor(gx + 0.5f) - 1.0f, j0 = std::floor(gy + 0.5f) - 1.0f;
    float sum = 0.0f;
    for (int di = 0; di < 3; ++di) {
      for (int dj = 0; dj < 3; ++dj) {
        const float lx = x0 + spacing * (i0 + static_cast<float>(di)) - x;
        const float ly = y0 + spacing * (j0 + static_cast<float>(dj)) - y;
        const float il = 1.0f / std::sqrt(lx * lx + ly * ly + height * height);
        const float hx = lx * il + vx * iv, hy = ly * il + vy * iv, hz = height * il + vz * iv;
        const float c = hz / std::sqrt(hx * hx + hy * hy + hz * hz);
        if (c > cos_min) sum += strength * std::exp(shininess * std::log(c));
      }
    }
    return sum;
  }
};

}  // namespace

/// What every pixel of one (sub-)frame shares.
struct Renderer::Frame {
  Glare glare;
  /// The glare at every kGlareStep-th pixel each way (the last row and column included), from
  /// which a row's pixels interpolate: a highlight spans tens of pixels.
  cv::Mat glare_grid;
  Eigen::Matrix3f R = Eigen::Matrix3f::Identity();
  Eigen::Vector3f o = Eigen::Vector3f::Zero();
  FloorPlane plane;
  std::unique_ptr<MarkGrid> grid;
  std::vector<SolidView> solids;      ///< the world's, then the camera's attached boxes
  std::vector<Workpiece> attached_W;  ///< the request's attached boxes at this frame's pose
  std::vector<MarkSpan> spans;        ///< marks, then dirt, with the image rectangles they fall in
  std::vector<ShadowCaster> shadows;
  float gain = 1.0f, sigma = 0.0f;
  float vignette = 0.0f, inv_r2 = 0.0f, cx = 0.0f, cy = 0.0f;
  std::size_t noise_offset = 0;

  /// Colour (before gain) of the surface the ray d meets, and that surface's id.
  uint16_t shade(const World& world, const float* texture, int u, int v, const Eigen::Vector3f& d,
                 float col[3], const RenderEffects& fx) const;
  /// Gain, vignetting and noise; writes one BGR pixel.
  void expose(const float col[3], const float* noise, int u, int v, int width, uint8_t* px) const;
};

uint16_t Renderer::Frame::shade(const World& world, const float* texture, int u, int v,
                                const Eigen::Vector3f& d, float col[3],
                                const RenderEffects& fx) const {
  float t_best = std::numeric_limits<float>::infinity();
  for (int ch = 0; ch < 3; ++ch) col[ch] = static_cast<float>(world.wall_color[ch]);
  const float t_floor = plane.hit(o, d);
  if (t_floor > 0.0f) t_best = t_floor;
  const uint16_t solid = traceSolids(solids.data(), solids.size(), u, v, o, d, &t_best, col);
  if (solid != kFloorId) return solid;
  if (t_floor <= 0.0f) return kWallId;
  const float x = o.x() + t_best * d.x(), y = o.y() + t_best * d.y();
  for (int ch = 0; ch < 3; ++ch) col[ch] = static_cast<float>(world.floor.color[ch]);
  const uint16_t id = grid->shade(x, y, col);
  const float inv_cell = static_cast<float>(1.0 / world.floor.texture_cell_m);
  const auto cx_t = static_cast<std::size_t>(fastFloor(x * inv_cell)) & (kTextureSide - 1);
  const auto cy_t = static_cast<std::size_t>(fastFloor(y * inv_cell)) & (kTextureSide - 1);
  const float tex = texture[cy_t * kTextureSide + cx_t] *
                    static_cast<float>(world.floor.texture_amplitude) * (id ? 0.4f : 1.0f);
  float light = 1.0f;
  if (!shadows.empty()) {
    light = shadowFactor(shadows.data(), shadows.data() + shadows.size(), x, y,
                         1.0f / static_cast<float>(fx.shadow_length_m),
                         static_cast<float>(fx.shadow_depth));
  }
  const float spec = glare.on() ? glare.at(o, x, y) : 0.0f;
  for (int ch = 0; ch < 3; ++ch) col[ch] = (col[ch] + tex) * light + spec;
  return id;
}

void Renderer::Frame::expose(const float col[3], const float* noise, int u, int v, int width,
                             uint8_t* px) const {
  float g = gain;
  if (vignette > 0.0f) {
    const float du = static_cast<float>(u) - cx, dv = static_cast<float>(v) - cy;
    g *= 1.0f - vignette * (du * du + dv * dv) * inv_r2;
  }
  // Gaussian sensor noise: one sample for intensity, a smaller one for colour. BGR order.
  const std::size_t ni = (noise_offset + static_cast<std::size_t>(v) * width + u) % kNoisePairs;
  const float n = sigma * noise[ni];
  const float nc = sigma * 0.5f * noise[kNoiseStride + ni];
  px[0] = cv::saturate_cast<uint8_t>(g * col[2] + n - nc);
  px[1] = cv::saturate_cast<uint8_t>(g * col[1] + n);
  px[2] = cv::saturate_cast<uint8_t>(g * col[0] + n + nc);
}

namespace {

/// What one row's floor rays share: the plane's normal in the camera frame (a), its offset (num),
/// the rotation's first two rows and the camera's position.
struct FloorRayRow {
  float a0, a1, a2, num, r00, r01, r02, r10, r11, r12, ox, oy;
};

// The row loops below are compiled for several instruction sets (mmh/common/simd.hpp); with
// -ffp-contract=off (CMakeLists) every clone gives the same floats, so a frame's bytes do not
// depend on the CPU.

/// Each pixel's floor hit: ray length (infinity where the ray misses the floor) and point.
MMH_SIMD_CLONES void floorHitsRow(const FloorRayRow& f, const float* __restrict px,
                                  const float* __restrict py, float* __restrict T,
                                  float* __restrict X, float* __restrict Y, int W) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  const FloorRayRow c = f;
  for (int u = 0; u < W; ++u) {
    const float den = c.a0 * px[u] + c.a1 * py[u] + c.a2;
    const float t = c.num / den;
    const bool hit = den < -1e-7f && t > 0.0f;
    T[u] = hit ? t : kInf;
    const float tt = hit ? t : 0.0f;
    X[u] = c.ox + tt * (c.r00 * px[u] + c.r01 * py[u] + c.r02);
    Y[u] = c.oy + tt * (c.r10 * px[u] + c.r11 * py[u] + c.r12);
  }
}

/// The texture cell of each floor point.
MMH_SIMD_CLONES void textureRow(const float* __restrict X, const float* __restrict Y,
                                float inv_cell, const float* __restrict texture, float amp,
                                float* __restrict tex, int W) {
  for (int u = 0; u < W; ++u) {
    const float sx = X[u] * inv_cell, sy = Y[u] * inv_cell;
    auto ix = static_cast<int32_t>(sx), iy = static_cast<int32_t>(sy);
    ix -= static_cast<float>(ix) > sx ? 1 : 0;  // floor
    iy -= static_cast<float>(iy) > sy ? 1 : 0;
    tex[u] = texture[(iy & (kTextureSide - 1)) * kTextureSide + (ix & (kTextureSide - 1))] * amp;
  }
}

/// Colour planes R, G, B of W each: the floor's colour plus its texture where the ray hits the
/// floor (T finite), the wall's colour where it does not; the surface ids to match.
MMH_SIMD_CLONES void floorColourRow(const float* __restrict floor_rgb,
                                    const float* __restrict wall_rgb, const float* __restrict T,
                                    const float* __restrict tex, float* __restrict col,
                                    uint16_t* __restrict ids, int W) {
  float* __restrict cr = col;
  float* __restrict cg = col + W;
  float* __restrict cb = col + 2 * W;
  const float fr = floor_rgb[0], fg = floor_rgb[1], fb = floor_rgb[2];
  const float wr = wall_rgb[0], wg = wall_rgb[1], wb = wall_rgb[2];
  for (int u = 0; u < W; ++u) {
    const bool floor = T[u] < std::numeric_limits<float>::infinity();
    cr[u] = floor ? fr + tex[u] : wr;
    cg[u] = floor ? fg + tex[u] : wg;
    cb[u] = floor ? fb + tex[u] : wb;
    ids[u] = floor ? kFloorId : kWallId;
  }
}

/// Gain, vignetting and noise on one row's colour planes; BGR bytes out (as cv::saturate_cast
/// rounds: clamp, add one half, truncate).
MMH_SIMD_CLONES void exposeRowLoop(float gain, float vig, float cx, float dv2, float sigma,
                                   float half_sigma, const float* __restrict noise,
                                   const float* __restrict noise_c, const float* __restrict col,
                                   uint8_t* __restrict out, int W) {
  const float* __restrict cr = col;
  const float* __restrict cg = col + W;
  const float* __restrict cb = col + 2 * W;
  for (int u = 0; u < W; ++u) {
    const float du = static_cast<float>(u) - cx;
    const float g = gain * (1.0f - vig * (du * du + dv2));
    const float n = sigma * noise[u];
    const float c = half_sigma * noise_c[u];
    const float b = std::min(std::max(g * cb[u] + n - c, 0.0f), 255.0f) + 0.5f;
    const float gg = std::min(std::max(g * cg[u] + n, 0.0f), 255.0f) + 0.5f;
    const float r = std::min(std::max(g * cr[u] + n + c, 0.0f), 255.0f) + 0.5f;
    out[3 * u + 0] = static_cast<uint8_t>(static_cast<int>(b));
    out[3 * u + 1] = static_cast<uint8_t>(static_cast<int>(gg));
    out[3 * u + 2] = static_cast<uint8_t>(static_cast<int>(r));
  }
}

/// A mark (or a dirt spot: `dirt`, painted over marks too) over the pixels [u0, u1] of one row
/// whose floor point lies inside it; branch-free, so that the loop vectorises (the rotated box or
/// annulus test, the same floats).
/// `ok ? x : old`, bit for bit, as an unconditional store the compiler vectorises (a conditional
/// one becomes a masked store, for which it loses the pointers' restrict).
__attribute__((always_inline)) inline float selectBits(bool ok, float x, float old) {
  uint32_t xb, ob;
  std::memcpy(&xb, &x, sizeof xb);
  std::memcpy(&ob, &old, sizeof ob);
  const uint32_t m = 0u - static_cast<uint32_t>(ok);
  const uint32_t r = (xb & m) | (ob & ~m);
  float out;
  std::memcpy(&out, &r, sizeof out);
  return out;
}

template <bool kRing>
__attribute__((always_inline)) inline void paintMarkSpanImpl(
    const MarkView& mv, bool dirt, const float* __restrict X, const float* __restrict Y,
    const float* __restrict tex, uint16_t* __restrict ids, float* __restrict cr,
    float* __restrict cg, float* __restrict cb, int u0, int u1) {
  const float cx = mv.cx, cy = mv.cy, c = mv.c, s = mv.s, a = mv.a, b = mv.b;
  const float mr = mv.r, mg = mv.g, mb = mv.bl;
  const uint16_t mid = mv.id;
  for (int u = u0; u < u1 + 1; ++u) {
    const float ex = X[u] - cx, ey = Y[u] - cy;
    bool inside;
    if constexpr (kRing) {
      const float r2 = ex * ex + ey * ey;
      inside = (r2 <= a) & (r2 >= b);
    } else {
      const float kx = c * ex + s * ey, ky = -s * ex + c * ey;
      const bool in_x = std::abs(kx) <= a, in_y = std::abs(ky) <= b;
      inside = in_x & in_y;
    }
    const uint16_t id = ids[u];
    const bool ok = inside & (id != kWallId) & (dirt | (id == kFloorId));
    const auto mk = static_cast<uint16_t>(0u - static_cast<unsigned>(ok));
    ids[u] = static_cast<uint16_t>((mid & mk) | (id & ~mk));
    const float t = 0.4f * tex[u];
    cr[u] = selectBits(ok, mr + t, cr[u]);
    cg[u] = selectBits(ok, mg + t, cg[u]);
    cb[u] = selectBits(ok, mb + t, cb[u]);
  }
}

MMH_SIMD_CLONES void paintRingSpan(const MarkView& m, bool dirt, const float* X, const float* Y,
                                   const float* tex, uint16_t* ids, float* col, int u0, int u1,
                                   int W) {
  paintMarkSpanImpl<true>(m, dirt, X, Y, tex, ids, col, col + W, col + 2 * W, u0, u1);
}

MMH_SIMD_CLONES void paintStripSpan(const MarkView& m, bool dirt, const float* X, const float* Y,
                                    const float* tex, uint16_t* ids, float* col, int u0, int u1,
                                    int W) {
  paintMarkSpanImpl<false>(m, dirt, X, Y, tex, ids, col, col + W, col + 2 * W, u0, u1);
}

template <bool kRing>
void paintMarkSpan(const MarkView& m, bool dirt, const float* X, const float* Y, const float* tex,
                   uint16_t* ids, float* col, int u0, int u1, int W) {
  if constexpr (kRing) {
    paintRingSpan(m, dirt, X, Y, tex, ids, col, u0, u1, W);
  } else {
    paintStripSpan(m, dirt, X, Y, tex, ids, col, u0, u1, W);
  }
}

/// The world directions of one row span's rays, d = R (x, y, 1), summed as Eigen's 3x3 product
/// sums (a0 + (a1 + a2)): the same floats as the per-pixel `R * Vector3f(x, y, 1)`.
MMH_SIMD_CLONES void rayDirectionsSpan(const float* __restrict R, const float* __restrict px,
                                       const float* __restrict py, float* __restrict dx,
                                       float* __restrict dy, float* __restrict dz, int n) {
  const float r00 = R[0], r01 = R[1], r02 = R[2], r10 = R[3], r11 = R[4], r12 = R[5], r20 = R[6],
              r21 = R[7], r22 = R[8];
  for (int i = 0; i < n; ++i) {
    dx[i] = r00 * px[i] + (r01 * py[i] + r02);
    dy[i] = r10 * px[i] + (r11 * py[i] + r12);
    dz[i] = r20 * px[i] + (r21 * py[i] + r22);
  }
}

/// The same directions in a solid's frame (a rotation about z by yaw: c = cos, s = sin), in place.
MMH_SIMD_CLONES void yawRaysSpan(float c, float s, float* __restrict dx, float* __restrict dy,
                                 int n) {
  for (int i = 0; i < n; ++i) {
    const float x = dx[i], y = dy[i];
    dx[i] = c * x + s * y;
    dy[i] = -s * x + c * y;
  }
}

/// ... or in a workpiece's frame P (R_PW row-major), in place, summed as Eigen sums.
MMH_SIMD_CLONES void rotateRaysSpan(const float* __restrict P, float* __restrict dx,
                                    float* __restrict dy, float* __restrict dz, int n) {
  for (int i = 0; i < n; ++i) {
    const float x = dx[i], y = dy[i], z = dz[i];
    dx[i] = P[0] * x + (P[1] * y + P[2] * z);
    dy[i] = P[3] * x + (P[4] * y + P[5] * z);
    dz[i] = P[6] * x + (P[7] * y + P[8] * z);
  }
}

/// `rayBox` over a span, branch-free: where the ray from o (box frame) along d meets the box
/// [lo, hi] nearer than T[i], T[i] becomes that distance and face[i] the face (2 axis + 1 for the
/// + side); face[i] = -1 elsewhere. The same comparisons and quotients as `rayBox`.
/// Eight floats / eight lane masks (GCC's vector extension: the clones lower it to AVX-512, AVX2
/// or SSE2). Never passed or returned by value (the ABI differs between those).
using Floats8 = float __attribute__((vector_size(32)));
using Masks8 = int32_t __attribute__((vector_size(32)));

/// One slab of `rayBox` on eight rays (d: their components along the axis), branch-free, with
/// `rayBox`'s comparisons and quotients: `code_a` is the face code of the slab's - side (+1 for
/// the + side); `outside`: the origin is outside the slab, so a ray parallel to it misses.
inline void slab8(float o, float lo, float hi, const Floats8& d, float code_a, bool outside,
                  Floats8& t0, Floats8& t1, Floats8& code, Masks8& miss) {
  const Masks8 parallel = (d < 1e-9f) & (d > -1e-9f);  // |d| < 1e-9
  const Floats8 ta = (lo - o) / d, tb = (hi - o) / d;
  const Masks8 swap = ta > tb;
  const Floats8 near = swap ? tb : ta, far = swap ? ta : tb;
  const Floats8 c = swap ? Floats8{} + (code_a + 1.0f) : Floats8{} + code_a;
  const Masks8 take = ~parallel & (near > t0);
  code = take ? c : code;
  t0 = take ? near : t0;
  t1 = (~parallel & (far < t1)) ? far : t1;
  if (outside) miss |= parallel;
  miss |= ~parallel & (t0 > t1);
}

/// `rayBox` over a span of n rays (n a multiple of 8; the buffers padded to it): where the ray
/// from o (box frame) along d meets the box [lo, hi] nearer than T[i], T[i] becomes that distance
/// and face[i] the face (2 axis + 1 for the + side); face[i] = -1 elsewhere.
MMH_SIMD_CLONES void boxSpan(const float* __restrict o, const float* __restrict lo,
                             const float* __restrict hi, const float* __restrict dx,
                             const float* __restrict dy, const float* __restrict dz,
                             float* __restrict T, float* __restrict face, int n) {
  bool outside[3];
  for (int a = 0; a < 3; ++a) outside[a] = o[a] < lo[a] || o[a] > hi[a];
  for (int i = 0; i < n; i += 8) {
    Floats8 t_max, d[3];
    std::memcpy(&t_max, T + i, sizeof t_max);
    std::memcpy(&d[0], dx + i, sizeof d[0]);
    std::memcpy(&d[1], dy + i, sizeof d[1]);
    std::memcpy(&d[2], dz + i, sizeof d[2]);
    Floats8 t0 = Floats8{}, t1 = t_max, code = Floats8{} - 1.0f;
    Masks8 miss = Masks8{};
    for (int a = 0; a < 3; ++a) {
      slab8(o[a], lo[a], hi[a], d[a], 2.0f * static_cast<float>(a), outside[a], t0, t1, code, miss);
    }
    const Masks8 hit = ~miss & (code >= 0.0f) & (t0 < t_max);
    const Floats8 t_out = hit ? t0 : t_max, face_out = hit ? code : Floats8{} - 1.0f;
    std::memcpy(T + i, &t_out, sizeof t_out);
    std::memcpy(face + i, &face_out, sizeof face_out);
  }
}

/// `rayCylinder` (radius r, height h, side and top cap) over a span, branch-free, as `boxSpan`:
/// face 0 the side, 1 the cap.
MMH_SIMD_CLONES void cylinderSpan(const float* __restrict o, float r, float h,
                                  const float* __restrict dx, const float* __restrict dy,
                                  const float* __restrict dz, float* __restrict T,
                                  float* __restrict face, int n) {
  // Each condition of `rayCylinder` one select on a float (GCC does not vectorise the loop with
  // the conditions combined as booleans): a side or cap hit that fails one is at infinity.
  const float inf = std::numeric_limits<float>::infinity();
  const float ox = o[0], oy = o[1], oz = o[2];
  const float C = ox * ox + oy * oy - r * r;
  for (int i = 0; i < n; ++i) {
    const float A = dx[i] * dx[i] + dy[i] * dy[i], B = ox * dx[i] + oy * dy[i];
    const float disc = B * B - A * C;
    const float t_side = (-B - std::sqrt(disc >= 0.0f ? disc : 0.0f)) / A;
    const float z = oz + t_side * dz[i];
    float ts = A > 1e-12f ? t_side : inf;
    ts = disc >= 0.0f ? ts : inf;
    ts = t_side > 0.0f ? ts : inf;
    ts = z >= 0.0f ? ts : inf;
    ts = z <= h ? ts : inf;
    const float t_cap = (h - oz) / dz[i];
    const float x = ox + t_cap * dx[i], y = oy + t_cap * dy[i];
    float tc = std::fabs(dz[i]) > 1e-9f ? t_cap : inf;
    tc = t_cap > 0.0f ? tc : inf;
    tc = x * x + y * y <= r * r ? tc : inf;
    const float t_hit = tc < ts ? tc : ts;
    const float f = tc < ts ? 1.0f : 0.0f;
    face[i] = t_hit < T[i] ? f : -1.0f;
    T[i] = t_hit < T[i] ? t_hit : T[i];
  }
}

/// A box's hits over a span: each pixel whose face (0..5, -1: none) is hit takes that face's
/// colour and the hit's distance Tn (col: three planes W apart, from the span's first pixel).
MMH_SIMD_CLONES void paintFacesSpan(const float* __restrict face, const float (*face_col)[3],
                                    const float* __restrict Tn, int n, float* __restrict T,
                                    float* __restrict col, int W) {
  float* __restrict cr = col;
  float* __restrict cg = col + W;
  float* __restrict cb = col + 2 * W;
  float c[6][3];  // a local copy: no store in the loop can change it
  for (int k = 0; k < 6; ++k)
    for (int ch = 0; ch < 3; ++ch) c[k][ch] = face_col[k][ch];
  for (int i = 0; i < n; ++i) {
    const float f = face[i];
    // The six faces' selects written out (a loop over them is not unrolled before vectorising).
    const auto pick = [&](float v, int ch) {
      v = f == 0.0f ? c[0][ch] : v;
      v = f == 1.0f ? c[1][ch] : v;
      v = f == 2.0f ? c[2][ch] : v;
      v = f == 3.0f ? c[3][ch] : v;
      v = f == 4.0f ? c[4][ch] : v;
      return f == 5.0f ? c[5][ch] : v;
    };
    cr[i] = pick(cr[i], 0);
    cg[i] = pick(cg[i], 1);
    cb[i] = pick(cb[i], 2);
    T[i] = f >= 0.0f ? Tn[i] : T[i];
  }
}

/// Colour of a solid's face under the light: (0.55 + 0.45 |n . light|) times `rgb`.
void shadeFace(const Eigen::Vector3f& n_W, const Rgb& rgb, float col[3]) {
  const float shade = 0.55f + 0.45f * std::abs(n_W.dot(kLight));
  for (int ch = 0; ch < 3; ++ch) col[ch] = static_cast<float>(rgb[ch]) * shade;
}

/// One solid's pixels on a row (rays rx, ry of W pixels from the camera at o turned by R): hits
/// nearer than T, colours and ids where they hit (the same values as `traceSolids` per pixel).
/// A solid's extent and face colours in its frame (what `traceSolidSpan` needs on every row).
void setSpanShape(SolidView& sv) {
  const auto world = [&](const Eigen::Vector3f& n_S) {
    return Eigen::Vector3f(sv.c * n_S.x() - sv.s * n_S.y(), sv.s * n_S.x() + sv.c * n_S.y(),
                           n_S.z());
  };
  if (!sv.workpiece && sv.solid->shape == Solid::Shape::kCylinder) {
    sv.cylinder = true;
    const auto r = static_cast<float>(sv.solid->radius_m);
    sv.hi[0] = sv.hi[1] = r;
    sv.hi[2] = static_cast<float>(sv.solid->height_m);
    shadeFace(world(Eigen::Vector3f(0, 0, 1)), sv.solid->color, sv.face_col[1]);
    return;
  }
  const Eigen::Vector3d size = sv.workpiece ? sv.workpiece->size_m : sv.solid->size_m;
  sv.hi[0] = static_cast<float>(0.5 * size.x());
  sv.hi[1] = static_cast<float>(0.5 * size.y());
  sv.hi[2] = static_cast<float>(size.z());
  sv.lo[0] = -sv.hi[0];
  sv.lo[1] = -sv.hi[1];
  for (int k = 0; k < 6; ++k) {
    Eigen::Vector3f n_L = Eigen::Vector3f::Zero();
    n_L[k / 2] = (k & 1) ? 1.0f : -1.0f;
    if (sv.workpiece) {
      const Workpiece& wp = *sv.workpiece;
      shadeFace(sv.R_PW.transpose() * n_L, n_L.z() > 0.5f ? wp.top_color : wp.color,
                sv.face_col[k]);
    } else {
      shadeFace(world(n_L), sv.solid->color, sv.face_col[k]);
    }
  }
}

/// One solid's pixels on a row (rays rx, ry of W pixels from the camera at o turned by R): hits
/// nearer than T, colours and ids where they hit (the same values as `traceSolids` per pixel).
void traceSolidSpan(const Eigen::Matrix3f& R_WC, const Eigen::Vector3f& o, const float* rx,
                    const float* ry, int W, const SolidView& sv, uint16_t id, float* T, float* col,
                    uint16_t* ids) {
  const int u0 = std::max(sv.u0, 0), u1 = std::min(sv.u1, W - 1);
  const int n = u1 - u0 + 1;
  if (n <= 0) return;
  // Padded to whole groups of eight: rays along +z, T = 0 (nothing is nearer).
  const int n8 = (n + 7) / 8 * 8;
  thread_local std::vector<float> buf;
  buf.assign(5 * static_cast<std::size_t>(n8), 0.0f);
  float *dx = buf.data(), *dy = dx + n8, *dz = dy + n8, *Tn = dz + n8, *face = Tn + n8;
  std::fill(dz + n, dz + n8, 1.0f);
  const float R[9] = {R_WC(0, 0), R_WC(0, 1), R_WC(0, 2), R_WC(1, 0), R_WC(1, 1),
                      R_WC(1, 2), R_WC(2, 0), R_WC(2, 1), R_WC(2, 2)};
  rayDirectionsSpan(R, rx + u0, ry + u0, dx, dy, dz, n);
  std::copy(T + u0, T + u0 + n, Tn);
  // The rays in the solid's frame: a workpiece's full pose, a solid's yaw.
  Eigen::Vector3f o_L;
  if (sv.workpiece) {
    o_L = sv.R_PW * (o - sv.p_WP);
    float P[9];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) P[3 * r + c] = sv.R_PW(r, c);
    rotateRaysSpan(P, dx, dy, dz, n8);
  } else {
    const float px = o.x() - sv.cx, py = o.y() - sv.cy;
    o_L = Eigen::Vector3f(sv.c * px + sv.s * py, -sv.s * px + sv.c * py, o.z());
    yawRaysSpan(sv.c, sv.s, dx, dy, n8);
  }
  if (!sv.cylinder) {
    boxSpan(o_L.data(), sv.lo, sv.hi, dx, dy, dz, Tn, face, n8);
    paintFacesSpan(face, sv.face_col, Tn, n, T + u0, col + u0, W);
    for (int i = 0; i < n; ++i) {
      if (face[i] >= 0.0f) ids[u0 + i] = id;
    }
    return;
  }
  const float r = sv.hi[0];
  cylinderSpan(o_L.data(), r, sv.hi[2], dx, dy, dz, Tn, face, n);
  for (int i = 0; i < n; ++i) {
    if (face[i] < 0) continue;
    ids[u0 + i] = id;
    T[u0 + i] = Tn[i];
    float c[3];
    if (face[i] == 0) {  // the side: its normal varies along the span
      const float t = Tn[i];
      const Eigen::Vector3f n_S =
          Eigen::Vector3f(o_L.x() + t * dx[i], o_L.y() + t * dy[i], 0.0f) / r;
      shadeFace(Eigen::Vector3f(sv.c * n_S.x() - sv.s * n_S.y(), sv.s * n_S.x() + sv.c * n_S.y(),
                                n_S.z()),
                sv.solid->color, c);
    } else {
      std::copy(sv.face_col[1], sv.face_col[1] + 3, c);
    }
    for (int ch = 0; ch < 3; ++ch) col[ch * W + u0 + i] = c[ch];
  }
}

}  // namespace

void Renderer::shadeRow(const Frame& f, int v, float* col, uint16_t* ids) const {
  // The floor is a plane: per pixel its ray's hit (one division) and a texture lookup, in loops
  // the compiler vectorises. Marks, shadows and solids are then painted over the few pixels they
  // cover.
  const float* rx = rays_x_.ptr<float>(v);
  const float* ry = rays_y_.ptr<float>(v);
  const int W = rays_.cols;
  thread_local std::vector<float> t_buf, x_buf, y_buf, tex_buf;
  for (auto* b : {&t_buf, &x_buf, &y_buf, &tex_buf}) b->resize(static_cast<std::size_t>(W));
  float *T = t_buf.data(), *X = x_buf.data(), *Y = y_buf.data(), *tex = tex_buf.data();
  const Floor& fl = world_.floor;
  const float amp = static_cast<float>(fl.texture_amplitude);
  const float inv_cell = static_cast<float>(1.0 / fl.texture_cell_m);
  const Eigen::Vector3f n = f.plane.n;
  const float num = f.plane.c - n.dot(f.o);
  const Eigen::Vector3f nR = f.R.transpose() * n;  // n . (R r) = (R^T n) . r
  const Eigen::Matrix3f& R = f.R;
  const float ox = f.o.x(), oy = f.o.y();
  // Locals and restrict pointers: the stores must not look as if they could change R or n.
  const float a0 = nR.x(), a1 = nR.y(), a2 = nR.z();
  const float r00 = R(0, 0), r01 = R(0, 1), r02 = R(0, 2), r10 = R(1, 0), r11 = R(1, 1),
              r12 = R(1, 2);
  const FloorRayRow fr{a0, a1, a2, num, r00, r01, r02, r10, r11, r12, ox, oy};
  floorHitsRow(fr, rx, ry, T, X, Y, W);
  textureRow(X, Y, inv_cell, texture_.data(), amp, tex, W);
  const float floor_rgb[3] = {static_cast<float>(fl.color[0]), static_cast<float>(fl.color[1]),
                              static_cast<float>(fl.color[2])};
  const float wall_rgb[3] = {static_cast<float>(world_.wall_color[0]),
                             static_cast<float>(world_.wall_color[1]),
                             static_cast<float>(world_.wall_color[2])};
  floorColourRow(floor_rgb, wall_rgb, T, tex, col, ids, W);
  // Marks, then dirt over them, only inside their image rectangles.
  for (const MarkSpan& sp : f.spans) {
    if (v < sp.v0 || v > sp.v1) continue;
    const MarkView& m = sp.mark;
    const bool dirt = m.id >= kDirtId;
    if (m.ring) {
      paintMarkSpan<true>(m, dirt, X, Y, tex, ids, col, sp.u0, sp.u1, W);
    } else {
      paintMarkSpan<false>(m, dirt, X, Y, tex, ids, col, sp.u0, sp.u1, W);
    }
  }
  // Contact shadows, only inside the image rectangles of their reach: the light left at a floor
  // point is that of its nearest footprint (the least over the casters, as `shadowFactor`).
  const float inv_len = 1.0f / static_cast<float>(effects_.shadow_length_m);
  const auto depth = static_cast<float>(effects_.shadow_depth);
  thread_local std::vector<float> light_buf, dist_buf;
  int lit_lo = W, lit_hi = -1;  // the columns some caster reaches
  for (const ShadowCaster& sc : f.shadows) {
    if (v < sc.v0 || v > sc.v1) continue;
    const int u0 = std::max(sc.u0, 0), count = std::min(sc.u1, W - 1) - u0 + 1;
    if (count <= 0) continue;
    if (lit_hi < 0) light_buf.assign(static_cast<std::size_t>(W), 1.0f);
    lit_lo = std::min(lit_lo, u0);
    lit_hi = std::max(lit_hi, u0 + count - 1);
    dist_buf.resize(static_cast<std::size_t>(count));
    float* dist = dist_buf.data();
    shadowDistSpan(sc, X + u0, Y + u0, dist, count);
    float* light = light_buf.data() + u0;
    for (int i = 0; i < count; ++i) {
      if (dist[i] < 0.0f) continue;  // beyond reach
      light[i] = std::min(light[i], 1.0f - depth * std::exp(-dist[i] * inv_len));
    }
  }
  if (lit_hi >= lit_lo) applyLightSpan(ids, light_buf.data(), col, W, lit_lo, lit_hi + 1);
  if (f.glare.on()) {
    const int j = std::min(v, rays_.rows - 1) / kGlareStep;
    const float tv = static_cast<float>(v - j * kGlareStep) / kGlareStep;
    const float* g0 = f.glare_grid.ptr<float>(j);
    const float* g1 = f.glare_grid.ptr<float>(j + 1);
    for (int u = 0; u < W; ++u) {
      if (ids[u] == kWallId) continue;
      const int i = u / kGlareStep;
      const float tu = static_cast<float>(u - i * kGlareStep) / kGlareStep;
      const float a = g0[i] + tu * (g0[i + 1] - g0[i]), b = g1[i] + tu * (g1[i + 1] - g1[i]);
      const float spec = a + tv * (b - a);
      col[u] += spec;
      col[W + u] += spec;
      col[2 * W + u] += spec;
    }
  }
  for (const SolidView& sv : f.solids) {
    if (v < sv.v0 || v > sv.v1) continue;
    traceSolidSpan(R, f.o, rx, ry, W, sv, sv.id, T, col, ids);
  }
}

void Renderer::exposeRow(const Frame& f, int v, const float* col, uint8_t* out) const {
  const int W = rays_.cols;
  const std::size_t base = (f.noise_offset + static_cast<std::size_t>(v) * W) % kNoisePairs;
  const float* noise = noise_->data();
  const float gain = f.gain, vig = f.vignette * f.inv_r2, cx = f.cx;
  const float dv = static_cast<float>(v) - f.cy, dv2 = dv * dv;
  const float sigma = f.sigma, half_sigma = 0.5f * f.sigma;
  // The tables run W samples past kNoisePairs.
  exposeRowLoop(gain, vig, cx, dv2, sigma, half_sigma, noise + base, noise + kNoiseStride + base,
                col, out, W);
}

void Renderer::referenceRow(const Frame& f, int v, float* col, uint16_t* ids) const {
  const cv::Point2f* ray = rays_.ptr<cv::Point2f>(v);
  const int W = rays_.cols;
  for (int u = 0; u < W; ++u) {
    const Eigen::Vector3f d = f.R * Eigen::Vector3f(ray[u].x, ray[u].y, 1.0f);
    float c[3];
    ids[u] = f.shade(world_, texture_.data(), u, v, d, c, effects_);
    for (int ch = 0; ch < 3; ++ch) col[ch * W + u] = c[ch];
  }
}

int Renderer::supersampleEdges(const Frame& f, cv::Mat& bgr, int v_begin, int v_end) const {
  const int s = effects_.supersampling, W = rays_.cols, H = rays_.rows;
  const float inv_s = 1.0f / static_cast<float>(s);
  const float* noise = noise_->data();
  int count = 0;
  for (int v = std::max(v_begin, 0); v < std::min(v_end, H); ++v) {
    const uint16_t* id = ids_.ptr<uint16_t>(v);
    const uint16_t* up = ids_.ptr<uint16_t>(std::max(0, v - 1));
    const uint16_t* down = ids_.ptr<uint16_t>(std::min(H - 1, v + 1));
    for (int u = 0; u < W; ++u) {
      const uint16_t c = id[u];
      const bool edge =
          c != up[u] || c != down[u] || (u > 0 && c != id[u - 1]) || (u + 1 < W && c != id[u + 1]);
      if (!edge) continue;
      ++count;
      // Subsample rays: bilinear between the pixel rays (exact without distortion).
      float sum[3] = {0, 0, 0}, col[3];
      for (int j = 0; j < s; ++j) {
        for (int i = 0; i < s; ++i) {
          const float fu = static_cast<float>(u) + (static_cast<float>(i) + 0.5f) * inv_s - 0.5f;
          const float fv = static_cast<float>(v) + (static_cast<float>(j) + 0.5f) * inv_s - 0.5f;
          const int u0 = std::clamp(static_cast<int>(std::floor(fu)), 0, W - 2);
          const int v0 = std::clamp(static_cast<int>(std::floor(fv)), 0, H - 2);
          const float a = fu - static_cast<float>(u0), b = fv - static_cast<float>(v0);
          const cv::Point2f r00 = rays_.at<cv::Point2f>(v0, u0),
                            r10 = rays_.at<cv::Point2f>(v0, u0 + 1);
          const cv::Point2f r01 = rays_.at<cv::Point2f>(v0 + 1, u0),
                            r11 = rays_.at<cv::Point2f>(v0 + 1, u0 + 1);
          const cv::Point2f r = (1 - b) * ((1 - a) * r00 + a * r10) + b * ((1 - a) * r01 + a * r11);
          f.shade(world_, texture_.data(), u, v, f.R * Eigen::Vector3f(r.x, r.y, 1.0f), col,
                  effects_);
          for (int ch = 0; ch < 3; ++ch) sum[ch] += col[ch];
        }
      }
      for (float& x : sum) x *= inv_s * inv_s;
      f.expose(sum, noise, u, v, W, bgr.ptr<uint8_t>(v) + 3 * u);
    }
  }
  return count;
}

void Renderer::prepare(const RenderRequest& r, const Eigen::Isometry3d& X_WC, Frame& f) const {
  f.R = X_WC.linear().cast<float>();
  f.o = X_WC.translation().cast<float>();
  f.glare = Glare::of(world_.floor);
  if (f.glare.on()) {
    const int gw = (rays_.cols - 1) / kGlareStep + 2, gh = (rays_.rows - 1) / kGlareStep + 2;
    f.glare_grid.create(gh, gw, CV_32F);
    for (int j = 0; j < gh; ++j) {
      const int v = std::min(j * kGlareStep, rays_.rows - 1);
      for (int i = 0; i < gw; ++i) {
        const int u = std::min(i * kGlareStep, rays_.cols - 1);
        const cv::Point2f ray = rays_.at<cv::Point2f>(v, u);
        const Eigen::Vector3f d = f.R * Eigen::Vector3f(ray.x, ray.y, 1.0f);
        const float t = f.plane.hit(f.o, d);
        f.glare_grid.at<float>(j, i) =
            t > 0.0f ? f.glare.at(f.o, f.o.x() + t * d.x(), f.o.y() + t * d.y()) : 0.0f;
      }
    }
  }
  const Eigen::Vector3d n = Eigen::AngleAxisd(world_.floor.tilt_x_rad, Eigen::Vector3d::UnitX()) *
                            Eigen::AngleAxisd(world_.floor.tilt_y_rad, Eigen::Vector3d::UnitY()) *
                            Eigen::Vector3d::UnitZ();
  f.plane.n = n.cast<float>();
  f.plane.c = static_cast<float>(n.x() * r.p_W_pivot.x() + n.y() * r.p_W_pivot.y());
  const Footprint fp = viewFootprint(rays_, f.R, f.o, f.plane);
  f.grid = std::make_unique<MarkGrid>(world_, fp);
  f.solids = cullSolids(world_, X_WC, r.k);
  {
    // Boxes fixed to the camera (its gripper's fingers) go where the camera is at this frame.
    f.attached_W = r.attached_C;
    std::vector<const Workpiece*> boxes;
    for (Workpiece& b : f.attached_W) {
      b.X_WP = X_WC * b.X_WP;
      boxes.push_back(&b);
    }
    const std::size_t first = f.solids.size();
    cullBoxes(boxes, X_WC.inverse(), r.k, &f.solids);
    for (std::size_t i = first; i < f.solids.size(); ++i) {
      f.solids[i].id = static_cast<uint16_t>(kSelfId + (i - first));
    }
  }
  for (SolidView& sv : f.solids) setSpanShape(sv);
  {
    const Eigen::Isometry3d X_CW = X_WC.inverse();
    // Tilted floor: a point at distance D from the pivot is at most D tan(tilt) off z = 0.
    const double tilt =
        std::tan(std::abs(world_.floor.tilt_x_rad) + std::abs(world_.floor.tilt_y_rad));
    const auto add = [&](const MarkView& mv, double x, double y, double radius) {
      const double slope = tilt * (std::hypot(x - r.p_W_pivot.x(), y - r.p_W_pivot.y()) + radius);
      int rect[4];
      if (!fp.overlaps(static_cast<float>(x), static_cast<float>(y), static_cast<float>(radius)) ||
          !discRect(X_CW, r.k, x, y, radius, slope, rect)) {
        return;
      }
      f.spans.push_back({mv, rect[0], rect[1], rect[2], rect[3]});
    };
    for (std::size_t i = 0; i < world_.marks.size(); ++i) {
      const FloorMark& m = world_.marks[i];
      add(markView(m, static_cast<uint16_t>(1 + i)), m.X_WK.x, m.X_WK.y, m.boundingRadius());
    }
    for (std::size_t i = 0; i < world_.dirt.size(); ++i) {
      const Dirt& d = world_.dirt[i];
      add(dirtView(d, static_cast<uint16_t>(kDirtId + i)), d.p_W.x(), d.p_W.y(), d.radius_m);
    }
  }
  if (effects_.soft_shadows) {
    const auto reach = static_cast<float>(6.0 * effects_.shadow_length_m);
    for (const Solid& s : world_.solids) {
      const bool box = s.shape == Solid::Shape::kBox;
      const auto hx = static_cast<float>(box ? 0.5 * s.size_m.x() : s.radius_m);
      const auto hy = static_cast<float>(box ? 0.5 * s.size_m.y() : -1.0);
      const float bound = std::hypot(hx, std::max(hy, 0.0f)) + reach;
      const auto sx = static_cast<float>(s.X_WS.x), sy = static_cast<float>(s.X_WS.y);
      if (!fp.overlaps(sx, sy, bound)) continue;
      ShadowCaster sc{sx,
                      sy,
                      static_cast<float>(std::cos(s.X_WS.yaw)),
                      static_cast<float>(std::sin(s.X_WS.yaw)),
                      hx,
                      hy,
                      bound};
      int rect[4];
      if (!discRect(X_WC.inverse(), r.k, sx, sy, bound, 0.0, rect)) continue;
      sc.u0 = rect[0];
      sc.v0 = rect[1];
      sc.u1 = rect[2];
      sc.v1 = rect[3];
      f.shadows.push_back(sc);
    }
  }
  f.gain = static_cast<float>(r.gain);
  f.sigma = static_cast<float>(r.noise_sigma);
  f.vignette = static_cast<float>(effects_.vignetting);
  f.cx = static_cast<float>(r.k.cx);
  f.cy = static_cast<float>(r.k.cy);
  f.inv_r2 = 1.0f / static_cast<float>(r.k.cx * r.k.cx + r.k.cy * r.k.cy);
  f.noise_offset =
      static_cast<std::size_t>(mix(r.seed ^ mix(r.frame_index + 0x51ed27ULL)) % kNoisePairs);
}

int Renderer::subframesFor(const RenderRequest& r) const {
  if (!r.X_WC_start || effects_.max_subframes <= 1) return 1;
  // Image motion during the exposure: floor points of five pixels, seen from the start pose,
  // projected from the end pose.
  const Eigen::Isometry3d X_CsCe = r.X_WC_start->inverse() * r.X_WC;
  const Eigen::Isometry3d X_CeCs = X_CsCe.inverse();
  double shift = 0.0;
  const double us[5] = {0.5, 0.1, 0.9, 0.1, 0.9}, vs[5] = {0.5, 0.1, 0.1, 0.9, 0.9};
  for (int i = 0; i < 5; ++i) {
    const cv::Point2f n = rays_.at<cv::Point2f>(static_cast<int>(vs[i] * (r.k.height - 1)),
                                                static_cast<int>(us[i] * (r.k.width - 1)));
    const Eigen::Vector3d d_W = r.X_WC_start->linear() * Eigen::Vector3d(n.x, n.y, 1.0);
    const double depth = d_W.z() < -1e-6 ? -r.X_WC_start->translation().z() / d_W.z() : 10.0;
    const Eigen::Vector3d p_Ce = X_CeCs * (depth * Eigen::Vector3d(n.x, n.y, 1.0));
    if (p_Ce.z() < 1e-3) continue;
    shift =
        std::max(shift, r.k.fx * std::hypot(p_Ce.x() / p_Ce.z() - n.x, p_Ce.y() / p_Ce.z() - n.y));
  }
  return std::clamp(static_cast<int>(std::ceil(shift - 0.01)), 1, effects_.max_subframes);
}

/// A frame taken from the world as it was when `begin` ran: its sub-frames' poses, culled solids
/// (their poses copied), marks and shadows; drawing it reads nothing the world changes.
struct Renderer::Job {
  RenderRequest request;
  std::vector<std::unique_ptr<Frame>> frames;
  /// A rolling shutter: per band of rows, its last row + 1 and its first frame in `frames`.
  std::vector<int> band_v_end, band_first;
};

void Renderer::JobDeleter::operator()(Job* job) const { delete job; }

Renderer::JobPtr Renderer::begin(const RenderRequest& r) {
  updateRays(r.k);
  if (!noise_ || noise_seed_ != r.seed) {
    noise_ = noiseTable(r.seed);
    noise_seed_ = r.seed;
  }
  JobPtr job(new Job);
  job->request = r;
  const auto add = [&](const RenderRequest& band) {
    const int n = subframesFor(band);
    for (int j = 0; j < n; ++j) {
      Eigen::Isometry3d X = band.X_WC;
      if (n > 1) {  // sub-frames at the middles of n equal parts of the exposure
        const double s = (j + 0.5) / n;
        const Eigen::Quaterniond q0(band.X_WC_start->linear()), q1(band.X_WC.linear());
        X.linear() = q0.slerp(s, q1).toRotationMatrix();
        X.translation() = (1.0 - s) * band.X_WC_start->translation() + s * band.X_WC.translation();
      }
      job->frames.push_back(std::make_unique<Frame>());
      prepare(band, X, *job->frames.back());
    }
  };
  if (r.bands.empty()) {
    add(r);
    return job;
  }
  for (const RenderRequest::RowBand& b : r.bands) {
    RenderRequest band = r;
    band.X_WC = b.X_WC;
    band.X_WC_start = b.X_WC_start;
    job->band_first.push_back(static_cast<int>(job->frames.size()));
    job->band_v_end.push_back(b.v_end);
    add(band);
  }
  job->band_first.push_back(static_cast<int>(job->frames.size()));
  return job;
}

void Renderer::finish(const Job& job, cv::Mat& bgr) {
  const RenderRequest& r = job.request;
  const auto& frames = job.frames;
  const int n = static_cast<int>(frames.size());
  bgr.create(r.k.height, r.k.width, CV_8UC3);
  ids_.create(r.k.height, r.k.width, CV_16U);
  const int W = r.k.width;
  cv::parallel_for_(cv::Range(0, r.k.height), [&](const cv::Range& rows) {
    std::vector<float> col(3 * static_cast<std::size_t>(W)), sum(col.size());
    std::size_t band = 0;
    for (int v = rows.start; v < rows.end; ++v) {
      // The frames this row is exposed in: all of them, or its band's (a rolling shutter).
      int first = 0, last = n;
      if (!job.band_v_end.empty()) {
        while (band + 1 < job.band_v_end.size() && v >= job.band_v_end[band]) ++band;
        first = job.band_first[band];
        last = job.band_first[band + 1];
      }
      const int m = last - first;
      uint16_t* ids = ids_.ptr<uint16_t>(v);
      if (m > 1) std::fill(sum.begin(), sum.end(), 0.0f);
      for (int k = first; k < last; ++k) {
        const Frame& f = *frames[static_cast<std::size_t>(k)];
        if (effects_.reference) {
          referenceRow(f, v, col.data(), ids);
        } else {
          shadeRow(f, v, col.data(), ids);
        }
        if (m == 1) break;
        const float w = 1.0f / static_cast<float>(m);
        for (std::size_t i = 0; i < sum.size(); ++i) sum[i] += w * col[i];
      }
      exposeRow(*frames[static_cast<std::size_t>(last - 1)], v, m > 1 ? sum.data() : col.data(),
                bgr.ptr<uint8_t>(v));
    }
  });
  last_subframes_ = n;
  // A blurred frame's edges are smooth already; a still's are re-cast with subsamples (a rolling
  // shutter's: each band that is a still, with its own pose).
  last_supersampled_ = 0;
  if (effects_.supersampling > 1) {
    if (job.band_v_end.empty()) {
      if (n == 1) last_supersampled_ = supersampleEdges(*frames.back(), bgr, 0, r.k.height);
    } else {
      for (std::size_t b = 0; b < job.band_v_end.size(); ++b) {
        if (job.band_first[b + 1] - job.band_first[b] != 1) continue;
        last_supersampled_ +=
            supersampleEdges(*frames[static_cast<std::size_t>(job.band_first[b])], bgr,
                             b == 0 ? 0 : job.band_v_end[b - 1], job.band_v_end[b]);
      }
    }
  }
  if (effects_.response_gamma != 1.0) {
    if (response_lut_.empty()) {
      response_lut_.create(1, 256, CV_8U);
      for (int i = 0; i < 256; ++i) {
        response_lut_.at<uint8_t>(i) =
            cv::saturate_cast<uint8_t>(255.0 * std::pow(i / 255.0, 1.0 / effects_.response_gamma));
      }
    }
    cv::LUT(bgr, response_lut_, bgr);
  }
}

void Renderer::render(const RenderRequest& r, cv::Mat& bgr) { finish(*begin(r), bgr); }

void Renderer::surfaces(cv::Mat& out) const {
  out.create(ids_.size(), CV_8UC1);
  for (int v = 0; v < ids_.rows; ++v) {
    const uint16_t* id = ids_.ptr<uint16_t>(v);
    uint8_t* o = out.ptr<uint8_t>(v);
    for (int u = 0; u < ids_.cols; ++u) {
      const uint16_t i = id[u];
      o[u] = i == kFloorId   ? kFloor
             : i == kWallId  ? kBeyond
             : i >= kSelfId  ? kSelf
             : i >= kSolidId ? kSolid
             : i >= kDirtId  ? kDirt
                             : kMark;
    }
  }
}

void Renderer::render(const Eigen::Isometry3d& X_WC, const CameraIntrinsics& k, double noise_sigma,
                      uint64_t seed, uint64_t frame_index, cv::Mat& bgr) {
  RenderRequest r;
  r.X_WC = X_WC;
  r.k = k;
  r.gain = world_.illumination;
  r.noise_sigma = noise_sigma;
  r.seed = seed;
  r.frame_index = frame_index;
  r.p_W_pivot = X_WC.translation().head<2>();
  const RenderEffects saved = effects_;
  effects_ = RenderEffects{};
  effects_.max_subframes = 1;
  effects_.reference = saved.reference;
  render(r, bgr);
  effects_ = saved;
}

}  // namespace mmh::sim
