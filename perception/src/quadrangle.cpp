#include "mmh/perception/quadrangle.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "mmh/common/geometry.hpp"

namespace mmh::perception {

namespace {

double length(const cv::Point2d& a, const cv::Point2d& b) {
  return std::hypot(b.x - a.x, b.y - a.y);
}

/// Least-squares line through points: a point on it and its unit direction.
bool fitLine(const std::vector<cv::Point2d>& pts, cv::Point2d* p, cv::Point2d* d) {
  if (pts.size() < 3) return false;
  double mx = 0, my = 0;
  for (const auto& q : pts) mx += q.x, my += q.y;
  mx /= static_cast<double>(pts.size());
  my /= static_cast<double>(pts.size());
  double sxx = 0, syy = 0, sxy = 0;
  for (const auto& q : pts) {
    sxx += (q.x - mx) * (q.x - mx);
    syy += (q.y - my) * (q.y - my);
    sxy += (q.x - mx) * (q.y - my);
  }
  const double a = 0.5 * std::atan2(2.0 * sxy, sxx - syy);
  *p = {mx, my};
  *d = {std::cos(a), std::sin(a)};
  return true;
}

cv::Vec3d sample(const cv::Mat& bgr, double u, double v) {
  const int x = static_cast<int>(std::floor(u)), y = static_cast<int>(std::floor(v));
  const double fx = u - x, fy = v - y;
  cv::Vec3d out(0, 0, 0);
  for (int dy = 0; dy <= 1; ++dy) {
    for (int dx = 0; dx <= 1; ++dx) {
      const int xx = std::clamp(x + dx, 0, bgr.cols - 1), yy = std::clamp(y + dy, 0, bgr.rows - 1);
      const double w = (dx ? fx : 1.0 - fx) * (dy ? fy : 1.0 - fy);
      const cv::Vec3b& p = bgr.at<cv::Vec3b>(yy, xx);
      out += w * cv::Vec3d(p[0], p[1], p[2]);
    }
  }
  return out;
}

/// The side's line refined on the image itself: across the edge at points along it, where the
/// colour is halfway (in the direction from outside to inside colour) between the face's, 3 px in,
/// and the neighbour's, 3 px out. A pixel's colour mixes linearly with its share of face, so the
/// halfway point is the edge whatever lies beyond it (the station's top, the workpiece's own side);
/// the binary outline's edge is where the saturation crosses its threshold, which moves with the
/// neighbour's colour. `usable`, when given, says per whole pixel along a -> b where the side may
/// be looked at (where it is not hidden).
bool refineSide(const cv::Mat& bgr, const cv::Point2d& a, const cv::Point2d& b,
                const cv::Point2d& inward, cv::Point2d* p, cv::Point2d* d,
                const std::vector<bool>* usable = nullptr) {
  const double len = length(a, b);
  if (len < 12.0) return false;
  std::vector<cv::Point2d> pts;
  const cv::Point2d dir = (b - a) / len;
  int tried = 0;
  for (double s = 5.0; s <= len - 5.0; s += 2.0) {
    if (usable && !(*usable)[std::min(usable->size() - 1, static_cast<std::size_t>(s))]) continue;
    ++tried;
    const cv::Point2d q = a + s * dir;
    const cv::Vec3d in = sample(bgr, q.x + 3.0 * inward.x, q.y + 3.0 * inward.y);
    const cv::Vec3d out = sample(bgr, q.x - 3.0 * inward.x, q.y - 3.0 * inward.y);
    const cv::Vec3d span = in - out;
    const double n2 = span.dot(span);
    if (n2 < 400.0) continue;  // too little contrast here
    double prev_t = -3.0, prev_a = 0.0;
    bool found = false;
    for (double t = -3.0; t <= 3.0 + 1e-9; t += 0.5) {
      const double alpha =
          (sample(bgr, q.x + t * inward.x, q.y + t * inward.y) - out).dot(span) / n2;
      if (t > -3.0 && prev_a < 0.5 && alpha >= 0.5) {
        const double tc = prev_t + (0.5 - prev_a) / (alpha - prev_a) * (t - prev_t);
        pts.push_back(q + tc * inward);
        found = true;
        break;
      }
      prev_t = t;
      prev_a = alpha;
    }
    (void)found;
  }
  // Edges found at half the points looked at (at least 4), else the side is left as it was.
  if (pts.size() < 4 || 2 * static_cast<int>(pts.size()) < tried) return false;
  return fitLine(pts, p, d);
}

bool intersect(const cv::Point2d& p1, const cv::Point2d& d1, const cv::Point2d& p2,
               const cv::Point2d& d2, cv::Point2d* out) {
  const double den = d1.x * d2.y - d1.y * d2.x;
  if (std::abs(den) < 1e-9) return false;
  const double t = ((p2.x - p1.x) * d2.y - (p2.y - p1.y) * d2.x) / den;
  *out = p1 + t * d1;
  return true;
}

using Lines = std::array<cv::Point2d, 4>;

/// Corner k of four side lines (a point and a direction each): sides k-1 and k intersected.
bool cornersOf(const Lines& lp, const Lines& ld, std::array<cv::Point2d, 4>* corners) {
  for (int k = 0; k < 4; ++k) {
    if (!intersect(lp[(k + 3) % 4], ld[(k + 3) % 4], lp[k], ld[k], &(*corners)[k])) return false;
  }
  return true;
}

/// The unit normal of side a -> b pointing towards `centre`.
cv::Point2d inwardOf(const cv::Point2d& a, const cv::Point2d& b, const cv::Point2d& centre) {
  const cv::Point2d along = (b - a) / std::max(1e-9, length(a, b));
  const cv::Point2d inward(-along.y, along.x);
  return (centre - 0.5 * (a + b)).dot(inward) < 0 ? -inward : inward;
}

/// Each side between the corners refined on the colour image (refineSide; `usable[k]`, when
/// given, where side k may be looked at); the corners moved to the refined lines' intersections
/// when all four sides refine, else left as they are.
void refineCorners(const cv::Mat& bgr, std::array<cv::Point2d, 4>* corners,
                   const std::array<std::vector<bool>, 4>* usable = nullptr) {
  cv::Point2d centre(0, 0);
  for (const auto& c : *corners) centre += 0.25 * c;
  Lines rp, rd;
  for (int k = 0; k < 4; ++k) {
    const cv::Point2d a = (*corners)[k], b = (*corners)[(k + 1) % 4];
    if (!refineSide(bgr, a, b, inwardOf(a, b, centre), &rp[k], &rd[k],
                    usable ? &(*usable)[k] : nullptr)) {
      return;
    }
  }
  std::array<cv::Point2d, 4> refined;
  if (cornersOf(rp, rd, &refined)) *corners = refined;
}

/// Corners counter-clockwise in image coordinates from the one nearest the top-left, shifted by
/// the window's offset.
std::array<cv::Point2d, 4> ordered(std::array<cv::Point2d, 4> corners, const cv::Point& off) {
  cv::Point2d g(0, 0);
  for (const auto& p : corners) g += 0.25 * p;
  std::sort(corners.begin(), corners.end(), [&](const cv::Point2d& a, const cv::Point2d& b) {
    return std::atan2(a.y - g.y, a.x - g.x) < std::atan2(b.y - g.y, b.x - g.x);
  });
  std::size_t start = 0;
  for (std::size_t k = 1; k < 4; ++k) {
    if (corners[k].x + corners[k].y < corners[start].x + corners[start].y) start = k;
  }
  std::array<cv::Point2d, 4> out;
  for (int k = 0; k < 4; ++k) out[k] = corners[(start + k) % 4] + cv::Point2d(off);
  return out;
}

/// The occluded-inside fit: each side's line through the outline points within 1.5 px of the
/// hull's side between two of its four vertices (corners' neighbourhoods left out); the corners
/// are the intersections of adjacent lines, in the detector's order. Each side is then refined on
/// the colour image where the outline runs along it (3 px either way: not at a notch, where an
/// occluder's edge would pull the line), as an unhidden face's sides are.
std::optional<Quadrangle> fitHullSides(const cv::Mat& bgr, const std::vector<cv::Point>& outline,
                                       const std::vector<cv::Point>& poly, const cv::Point& off,
                                       Quadrangle q) {
  std::array<cv::Point2d, 4> lp, ld, corners;
  std::array<std::vector<cv::Point2d>, 4> on_side;
  for (int k = 0; k < 4; ++k) {
    const cv::Point2d a(poly[k]), b(poly[(k + 1) % 4]);
    const double len = length(a, b);
    if (len < 12.0) return std::nullopt;
    const cv::Point2d dir = (b - a) / len;
    std::vector<cv::Point2d>& pts = on_side[k];
    for (const cv::Point& c : outline) {
      const cv::Point2d p(c);
      const double s = (p - a).dot(dir), d = std::abs((p - a).cross(dir));
      if (d < 1.5 && s > 3.0 && s < len - 3.0) pts.push_back(p);
    }
    if (static_cast<double>(pts.size()) < 0.25 * len || !fitLine(pts, &lp[k], &ld[k])) {
      return std::nullopt;
    }
  }
  if (!cornersOf(lp, ld, &corners)) return std::nullopt;
  // Where along each side its outline points lie, then only where they do 3 px either way.
  std::array<std::vector<bool>, 4> usable;
  for (int k = 0; k < 4; ++k) {
    const cv::Point2d a = corners[k], b = corners[(k + 1) % 4];
    const double len = length(a, b);
    const cv::Point2d along = (b - a) / std::max(1e-9, len);
    std::vector<bool> seen(static_cast<std::size_t>(len) + 1, false);
    usable[k].assign(seen.size(), false);
    for (const cv::Point2d& p : on_side[k]) {
      const double s = (p - a).dot(along);
      if (s >= 0.0 && s < len) seen[static_cast<std::size_t>(s)] = true;
    }
    for (std::size_t i = 3; i + 3 < seen.size(); ++i) {
      bool all = true;
      for (std::size_t j = i - 3; j <= i + 3 && all; ++j) all = seen[j];
      usable[k][i] = all;
    }
  }
  refineCorners(bgr, &corners, &usable);
  q.corners = ordered(corners, off);
  return q;
}

}  // namespace

QuadrangleFeatures quadrangleFeatures(const std::array<cv::Point2d, 4>& c, double hint) {
  QuadrangleFeatures f;
  // Area moments of the polygon (Green's theorem), about the first corner.
  double a2 = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  for (int i = 0; i < 4; ++i) {
    const cv::Point2d p = c[i] - c[0], q = c[(i + 1) % 4] - c[0];
    const double k = p.x * q.y - q.x * p.y;
    a2 += k;
    sx += (p.x + q.x) * k;
    sy += (p.y + q.y) * k;
    sxx += (p.x * p.x + p.x * q.x + q.x * q.x) * k;
    syy += (p.y * p.y + p.y * q.y + q.y * q.y) * k;
    sxy += (p.x * q.y + 2 * p.x * p.y + 2 * q.x * q.y + q.x * p.y) * k;
  }
  const double A = 0.5 * a2;
  if (std::abs(A) < 1e-12) return f;
  const double cx = sx / (6 * A), cy = sy / (6 * A);
  f.xg_px = c[0].x + cx;
  f.yg_px = c[0].y + cy;
  f.size_px = std::sqrt(std::abs(A));
  const double mxx = sxx / (12 * A) - cx * cx, myy = syy / (12 * A) - cy * cy;
  const double mxy = sxy / (24 * A) - cx * cy;
  f.angle_rad = hint + wrapHalfTurn(0.5 * std::atan2(2.0 * mxy, mxx - myy) - hint);
  // Sides by their direction against the principal axis: the pair more nearly parallel to it,
  // and the other pair.
  const cv::Point2d axis(std::cos(f.angle_rad), std::sin(f.angle_rad));
  const cv::Point2d normal(-axis.y, axis.x);
  const cv::Point2d g(f.xg_px, f.yg_px);
  int along[2], n_along = 0, across[2], n_across = 0;
  double best = -1.0;
  int first = 0;
  for (int i = 0; i < 4; ++i) {  // the side most parallel to the axis starts pair "along"
    const cv::Point2d d = c[(i + 1) % 4] - c[i];
    const double par = std::abs(d.dot(axis)) / std::max(1e-12, length(c[i], c[(i + 1) % 4]));
    if (par > best) best = par, first = i;
  }
  along[n_along++] = first;
  along[n_along++] = (first + 2) % 4;
  across[n_across++] = (first + 1) % 4;
  across[n_across++] = (first + 3) % 4;
  const auto mid = [&](int i) { return 0.5 * (c[i] + c[(i + 1) % 4]); };
  const auto len = [&](int i) { return length(c[i], c[(i + 1) % 4]); };
  // Along-pair: the side on the -normal side (image "left" of the axis) over the other.
  const int a_neg = (mid(along[0]) - g).dot(normal) < 0 ? along[0] : along[1];
  const int a_pos = a_neg == along[0] ? along[1] : along[0];
  f.ratio_along = len(a_neg) / len(a_pos);
  // Across-pair: the side ahead along the axis over the one behind.
  const int b_ahead = (mid(across[0]) - g).dot(axis) > 0 ? across[0] : across[1];
  const int b_behind = b_ahead == across[0] ? across[1] : across[0];
  f.ratio_across = len(b_ahead) / len(b_behind);
  return f;
}

std::array<double, 6> featureErrors(const QuadrangleFeatures& f, const QuadrangleFeatures& r) {
  return {f.xg_px - r.xg_px,
          f.yg_px - r.yg_px,
          f.size_px - r.size_px,
          f.ratio_along - r.ratio_along,
          f.ratio_across - r.ratio_across,
          wrapHalfTurn(f.angle_rad - r.angle_rad)};
}

QuadrangleDetector::QuadrangleDetector(const QuadrangleOptions& options)
    : o_(options), seg_(options.band, options.morph_kernel_px) {}

std::optional<Quadrangle> QuadrangleDetector::detect(const cv::Mat& bgr) {
  const cv::Rect frame(0, 0, bgr.cols, bgr.rows);
  bool at_edge = false;
  std::optional<Quadrangle> q;
  if (window_) q = detectIn(bgr, *window_ & frame, &at_edge);
  if (!window_ || !q || at_edge) q = detectIn(bgr, frame, &at_edge);
  window_.reset();
  if (q) {
    q->fill = fillOf(*q);
    double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
    for (const auto& c : q->corners) {
      u0 = std::min(u0, c.x), v0 = std::min(v0, c.y), u1 = std::max(u1, c.x),
      v1 = std::max(v1, c.y);
    }
    const double gu = 0.25 * (u1 - u0) + 8.0, gv = 0.25 * (v1 - v0) + 8.0;
    window_ = cv::Rect(cv::Point(static_cast<int>(u0 - gu), static_cast<int>(v0 - gv)),
                       cv::Point(static_cast<int>(u1 + gu) + 1, static_cast<int>(v1 + gv) + 1)) &
              frame;
  }
  return q;
}

double QuadrangleDetector::fillOf(const Quadrangle& q) {
  // The band's share of the quadrangle's pixels, its sides moved 2 px in: the corners lie on the
  // edges to a fraction of a pixel, and the filtered edge's softness must not count as hidden.
  cv::Point2d centre(0, 0);
  for (const auto& c : q.corners) centre += 0.25 * c;
  Lines lp, ld;
  for (int k = 0; k < 4; ++k) {
    const cv::Point2d a = q.corners[k], b = q.corners[(k + 1) % 4];
    ld[k] = (b - a) / std::max(1e-9, length(a, b));
    lp[k] = a + 2.0 * inwardOf(a, b, centre);
  }
  std::array<cv::Point2d, 4> inset;
  if (!cornersOf(lp, ld, &inset)) return 0.0;
  std::vector<cv::Point> poly;
  for (const auto& c : inset) {
    poly.emplace_back(static_cast<int>(std::lround(c.x)) - last_offset_.x,
                      static_cast<int>(std::lround(c.y)) - last_offset_.y);
  }
  inside_.create(seg_.mask().size(), CV_8U);
  inside_.setTo(0);
  cv::fillConvexPoly(inside_, poly, 255);
  const int area = cv::countNonZero(inside_);
  if (area == 0) return 0.0;
  cv::bitwise_and(inside_, seg_.mask(), inside_);
  return static_cast<double>(cv::countNonZero(inside_)) / area;
}

std::optional<Quadrangle> QuadrangleDetector::detectIn(const cv::Mat& full, const cv::Rect& window,
                                                       bool* at_edge) {
  *at_edge = false;
  if (window.width < 8 || window.height < 8) return std::nullopt;
  const cv::Mat bgr = full(window);
  const cv::Point off = window.tl();
  last_offset_ = off;
  const cv::Mat& mask = seg_.segment(bgr);
  // The largest outline (the blob features' holes and roundness are not needed here).
  contours_.clear();
  cv::findContours(mask, contours_, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  const std::vector<cv::Point>* best = nullptr;
  double best_area = o_.min_area_px;
  for (const auto& c : contours_) {
    const double a = cv::contourArea(c);
    if (a >= best_area && c.size() >= 8) best_area = a, best = &c;
  }
  if (!best) return std::nullopt;
  Quadrangle q;
  q.area_px = static_cast<int>(best_area);
  if (o_.occluded_inside) {
    // Something in front may cut the plate into pieces (the held workpiece inside it, the fingers
    // across its sides): its outline is that of every sizeable piece together.
    merged_.clear();
    for (const auto& c : contours_) {
      const double a = cv::contourArea(c);
      if (&c != best && (a < 0.05 * best_area || c.size() < 8)) continue;
      merged_.insert(merged_.end(), c.begin(), c.end());
      if (&c != best) q.area_px += static_cast<int>(a);
    }
    best = &merged_;
  }
  const cv::Rect r = cv::boundingRect(*best);
  *at_edge = r.x <= 0 || r.y <= 0 || r.x + r.width >= bgr.cols || r.y + r.height >= bgr.rows;
  const cv::Rect in_frame = r + off;
  q.touches_border = in_frame.x <= 0 || in_frame.y <= 0 ||
                     in_frame.x + in_frame.width >= full.cols ||
                     in_frame.y + in_frame.height >= full.rows;
  // Four vertices on the outline (on its convex hull when the face may be hidden inside it).
  std::vector<cv::Point> hull;
  if (o_.occluded_inside) cv::convexHull(*best, hull);
  const std::vector<cv::Point>& outline = o_.occluded_inside ? hull : *best;
  const double perimeter = cv::arcLength(outline, true);
  std::vector<cv::Point> poly;
  for (double eps = 0.08 * perimeter; eps > 0.002 * perimeter; eps *= 0.8) {
    cv::approxPolyDP(outline, poly, eps, true);
    if (poly.size() >= 4) break;
  }
  if (poly.size() != 4) return std::nullopt;
  if (o_.occluded_inside) return fitHullSides(bgr, *best, poly, off, q);
  // Each side's outline points, the corners' neighbourhoods left out, fitted by a line.
  const std::vector<cv::Point>& ct = *best;
  std::array<std::size_t, 4> at{};
  for (int k = 0; k < 4; ++k) {
    at[k] = static_cast<std::size_t>(
        std::find(ct.begin(), ct.end(), poly[static_cast<std::size_t>(k)]) - ct.begin());
    if (at[k] >= ct.size()) return std::nullopt;
  }
  std::array<cv::Point2d, 4> lp, ld;
  for (int k = 0; k < 4; ++k) {
    const cv::Point2d a(poly[k]), b(poly[(k + 1) % 4]);
    std::vector<cv::Point2d> pts;
    for (std::size_t i = at[k]; i != at[(k + 1) % 4]; i = (i + 1) % ct.size()) {
      const cv::Point2d p(ct[i]);
      if (length(p, a) > 3.0 && length(p, b) > 3.0) pts.push_back(p);
    }
    if (!fitLine(pts, &lp[k], &ld[k])) return std::nullopt;
  }
  std::array<cv::Point2d, 4> corners;
  if (!cornersOf(lp, ld, &corners)) return std::nullopt;
  refineCorners(bgr, &corners);  // on the colour image (in the window's coordinates)
  // The outline runs through the boundary pixels' centres, half a pixel inside the edge: the
  // size comes out about a pixel short, as it does in the reference image measured the same way;
  // the centre, the ratios and the angle are unbiased by it. Order: counter-clockwise in image
  // coordinates, from the corner nearest the top-left.
  q.corners = ordered(corners, off);
  return q;
}

}  // namespace mmh::perception
