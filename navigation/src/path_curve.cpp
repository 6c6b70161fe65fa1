#include "mmh/navigation/path_curve.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mmh/common/geometry.hpp"

namespace mmh::navigation {

namespace {

constexpr double kStepChordM = 0.004;  ///< parameter steps per segment: one per 4 mm of chord

Eigen::Vector2d dir(double theta) { return {std::cos(theta), std::sin(theta)}; }

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

/// Appends a line from p along theta of length len (without its first point).
void appendLine(std::vector<CurvePoint>* out, Eigen::Vector2d p, double theta, double len,
                double step) {  // p by value: it may be an element of *out, which grows
  const int n = std::max(1, static_cast<int>(std::ceil(len / step)));
  const double s0 = out->empty() ? 0.0 : out->back().s_m;
  for (int i = 1; i <= n; ++i) {
    const double t = len * i / n;
    out->push_back({s0 + t, p + t * dir(theta), theta, 0.0});
  }
}

/// Appends the cubic Bezier a -> b (without its first point), measured by chords of the
/// parameter steps.
void appendSegment(std::vector<CurvePoint>* out, const PathKnot& a, const PathKnot& b) {
  const double chord = (b.p - a.p).norm();
  double ha = 0.0, hb = 0.0;
  if (!g2Handles(a, b, &ha, &hb)) ha = hb = arcHandle(chord, wrapAngle(b.theta_rad - a.theta_rad));
  const Eigen::Vector2d P0 = a.p, P1 = a.p + ha * dir(a.theta_rad),
                        P2 = b.p - hb * dir(b.theta_rad), P3 = b.p;
  Eigen::Vector2d last = P0;
  double s = out->empty() ? 0.0 : out->back().s_m;
  const int steps = 16 + static_cast<int>(chord / kStepChordM);
  for (int i = 1; i <= steps; ++i) {
    const double u = static_cast<double>(i) / steps, w = 1.0 - u;
    const Eigen::Vector2d p =
        w * w * w * P0 + 3 * w * w * u * P1 + 3 * w * u * u * P2 + u * u * u * P3;
    const Eigen::Vector2d d1 =
        3 * w * w * (P1 - P0) + 6 * w * u * (P2 - P1) + 3 * u * u * (P3 - P2);
    const Eigen::Vector2d d2 = 6 * w * (P2 - 2 * P1 + P0) + 6 * u * (P3 - 2 * P2 + P1);
    const double speed = d1.norm();
    s += (p - last).norm();
    last = p;
    const double theta = speed > 1e-12 ? std::atan2(d1.y(), d1.x()) : b.theta_rad;
    const double kappa = speed > 1e-12 ? cross(d1, d2) / (speed * speed * speed) : 0.0;
    out->push_back({s, p, theta, kappa});
  }
}

double lerpAngle(double a, double b, double w) { return wrapAngle(a + w * wrapAngle(b - a)); }

CurvePoint lerp(const CurvePoint& a, const CurvePoint& b, double s) {
  const double span = b.s_m - a.s_m;
  const double w = span > 1e-12 ? std::clamp((s - a.s_m) / span, 0.0, 1.0) : 0.0;
  return {a.s_m + w * span, a.p + w * (b.p - a.p), lerpAngle(a.theta_rad, b.theta_rad, w),
          a.curvature_per_m + w * (b.curvature_per_m - a.curvature_per_m)};
}

/// A segment's arc curvature and how far its tangents are from symmetric about its chord.
struct SegmentShape {
  double curvature = 0.0, asymmetry = 0.0;
};

SegmentShape shapeOf(const PathKnot& a, const PathKnot& b) {
  const Eigen::Vector2d d = b.p - a.p;
  const double chord = d.norm();
  if (chord < 1e-9) return {0.0, 1e9};
  const double phi = std::atan2(d.y(), d.x());
  return {2.0 * std::sin(0.5 * wrapAngle(b.theta_rad - a.theta_rad)) / chord,
          std::abs(wrapAngle(a.theta_rad - phi) + wrapAngle(b.theta_rad - phi))};
}

}  // namespace

void estimateCurvatures(std::vector<PathKnot>* knots) {
  auto& k = *knots;
  if (k.empty()) return;
  k.front().curvature_per_m = 0.0;
  for (std::size_t i = 1; i < k.size(); ++i) {
    const SegmentShape before = shapeOf(k[i - 1], k[i]);
    if (i + 1 == k.size()) {
      k[i].curvature_per_m = before.curvature;
      break;
    }
    const SegmentShape after = shapeOf(k[i], k[i + 1]);
    k[i].curvature_per_m = before.asymmetry <= after.asymmetry ? before.curvature : after.curvature;
  }
}

double exitDirection(const PathKnot& a, const Eigen::Vector2d& q) {
  const Eigen::Vector2d chord = q - a.p;
  const double fallback = std::atan2(chord.y(), chord.x());
  const double k = a.curvature_per_m;
  if (!(std::abs(k) > 1e-3)) return fallback;
  const double r = 1.0 / std::abs(k);
  const Eigen::Vector2d n(-std::sin(a.theta_rad), std::cos(a.theta_rad));  // left normal
  const Eigen::Vector2d c = a.p + (1.0 / k) * n;
  const Eigen::Vector2d cq = q - c;
  const double dist = cq.norm();
  if (dist <= r * (1.0 + 1e-9)) return fallback;
  const double beta = std::atan2(cq.y(), cq.x()), gamma = std::acos(r / dist);
  // Of the two tangent points, the one whose direction of travel (counter-clockwise for a left
  // turn) points at q.
  for (const double alpha : {beta - gamma, beta + gamma}) {
    const Eigen::Vector2d u(std::cos(alpha), std::sin(alpha));
    const Eigen::Vector2d t =
        k > 0.0 ? Eigen::Vector2d(-u.y(), u.x()) : Eigen::Vector2d(u.y(), -u.x());
    const Eigen::Vector2d tq = q - (c + r * u);
    if (tq.dot(t) > 0.0 && std::abs(cross(t, tq)) < 1e-6 * std::max(1.0, tq.norm())) {
      return std::atan2(tq.y(), tq.x());
    }
  }
  return fallback;
}

bool g2Handles(const PathKnot& from, const PathKnot& to, double* a, double* b) {
  const double k0 = from.curvature_per_m, k3 = to.curvature_per_m;
  if (std::isnan(k0) || std::isnan(k3)) return false;
  const Eigen::Vector2d t0 = dir(from.theta_rad), t3 = dir(to.theta_rad), d = to.p - from.p;
  const double chord = d.norm();
  if (chord < 1e-9) return false;
  // kappa(0) = 2/3 (t0 x (d - b t3)) / a^2 and kappa(1) = 2/3 (t3 x (a t0 - d)) / b^2: two
  // equations in the handles, solved by Newton's method from the arc's handles.
  const double c = cross(t0, t3), e0 = cross(t0, d), e3 = cross(d, t3);
  double x = arcHandle(chord, wrapAngle(to.theta_rad - from.theta_rad)), y = x;
  for (int it = 0; it < 30; ++it) {
    const double f = 1.5 * k0 * x * x - e0 + c * y;
    const double g = 1.5 * k3 * y * y - e3 + c * x;
    if (std::abs(f) + std::abs(g) < 1e-12 * chord) break;
    const double j11 = 3.0 * k0 * x, j12 = c, j21 = c, j22 = 3.0 * k3 * y;
    const double det = j11 * j22 - j12 * j21;
    if (std::abs(det) < 1e-15) return false;
    x -= (f * j22 - g * j12) / det;
    y -= (j11 * g - j21 * f) / det;
  }
  const double f = 1.5 * k0 * x * x - e0 + c * y, g = 1.5 * k3 * y * y - e3 + c * x;
  if (std::abs(f) + std::abs(g) > 1e-9 * chord) return false;
  if (x < 0.01 * chord || y < 0.01 * chord || x > chord || y > chord) return false;
  *a = x;
  *b = y;
  return true;
}

double arcHandle(double chord_m, double turn_rad) {
  const double half = std::sin(0.5 * turn_rad);
  if (std::abs(turn_rad) < 1e-6 || std::abs(half) < 1e-9) return chord_m / 3.0;
  const double radius = chord_m / (2.0 * half);
  return std::abs(4.0 / 3.0 * std::tan(0.25 * turn_rad) * radius);
}

PathCurve::PathCurve(const std::vector<PathKnot>& knots, double back_m, double ahead_m,
                     double sample_m) {
  build(knots, back_m, ahead_m, sample_m);
}

void PathCurve::build(const std::vector<PathKnot>& knots, double back_m, double ahead_m,
                      double sample_m) {
  samples_.clear();
  ds_ = sample_m;
  s_first_knot_ = s_last_knot_ = end_curvature_ = 0.0;
  if (knots.empty()) return;
  std::vector<CurvePoint>& dense = dense_;
  dense.clear();
  const PathKnot& first = knots.front();
  dense.push_back({0.0, first.p - back_m * dir(first.theta_rad), first.theta_rad, 0.0});
  appendLine(&dense, dense.front().p, first.theta_rad, back_m, sample_m);
  s_first_knot_ = dense.back().s_m;
  const PathKnot* prev = &first;
  double s_prev_knot = s_first_knot_;
  for (std::size_t i = 1; i < knots.size(); ++i) {
    if ((knots[i].p - prev->p).norm() < 1e-6) continue;
    s_prev_knot = dense.back().s_m;
    appendSegment(&dense, *prev, knots[i]);
    end_curvature_ =
        wrapAngle(knots[i].theta_rad - prev->theta_rad) / (dense.back().s_m - s_prev_knot);
    prev = &knots[i];
  }
  s_last_knot_ = dense.back().s_m;
  appendLine(&dense, prev->p, prev->theta_rad, ahead_m, sample_m);
  // Resampled at equal arc length steps.
  const double total = dense.back().s_m;
  const int n = std::max(1, static_cast<int>(std::ceil(total / sample_m)));
  ds_ = total / n;
  std::size_t j = 0;
  for (int i = 0; i <= n; ++i) {
    const double s = i * ds_;
    while (j + 2 < dense.size() && dense[j + 1].s_m < s) ++j;
    samples_.push_back(lerp(dense[j], dense[j + 1], s));
  }
  blocks_.clear();
  for (std::size_t b = 0; b + 1 < samples_.size(); b += kBlockSegments) {
    const std::size_t e = std::min(samples_.size() - 1, b + kBlockSegments);
    Eigen::Vector2d lo = samples_[b].p, hi = samples_[b].p;
    for (std::size_t i = b; i <= e; ++i) {
      lo = lo.cwiseMin(samples_[i].p);
      hi = hi.cwiseMax(samples_[i].p);
    }
    Block blk;
    blk.centre = 0.5 * (lo + hi);
    for (std::size_t i = b; i <= e; ++i) {
      blk.radius = std::max(blk.radius, (samples_[i].p - blk.centre).norm());
    }
    blocks_.push_back(blk);
  }
}

std::size_t PathCurve::indexAt(double s_m) const {
  const double i = std::floor(std::clamp(s_m, 0.0, length()) / ds_);
  return std::min(static_cast<std::size_t>(i), samples_.size() - 1);
}

CurvePoint PathCurve::at(double s_m) const {
  if (samples_.empty()) return {};
  const std::size_t i = indexAt(s_m);
  if (i + 1 >= samples_.size()) return samples_.back();
  return lerp(samples_[i], samples_[i + 1], s_m);
}

CurveProjection PathCurve::project(const Eigen::Vector2d& p, double s_hint, double window_m) const {
  CurveProjection out;
  if (samples_.empty()) return out;
  std::size_t lo = 0, hi = samples_.size() - 1;
  if (s_hint >= 0.0) {
    lo = indexAt(s_hint - window_m);
    hi = indexAt(s_hint + window_m);
  }
  double best = std::numeric_limits<double>::infinity();
  std::size_t best_i = lo;
  double best_t = 0.0;
  // The closest point on the polyline of the samples (chords of 1 cm: within 0.1 mm of the curve
  // for radii above 0.1 m).
  // In order of the samples, as a plain scan would; a block whose circle lies farther than the
  // best point so far (by more than rounding) cannot hold a strictly closer one.
  for (std::size_t i = lo; i < hi;) {
    const Block& blk = blocks_[i / kBlockSegments];
    const std::size_t end = std::min(hi, (i / kBlockSegments + 1) * kBlockSegments);
    const double gap = (p - blk.centre).norm() - blk.radius;
    if (gap > 0.0 && gap * gap > best * (1.0 + 1e-9) + 1e-12) {
      i = end;
      continue;
    }
    for (; i < end; ++i) {
      const Eigen::Vector2d a = samples_[i].p, ab = samples_[i + 1].p - a;
      const double len2 = ab.squaredNorm();
      const double t = len2 > 1e-18 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
      const double d2 = (p - (a + t * ab)).squaredNorm();
      if (d2 < best) {
        best = d2;
        best_i = i;
        best_t = t;
      }
    }
  }
  out.at = lo == hi
               ? samples_[lo]
               : lerp(samples_[best_i], samples_[best_i + 1], samples_[best_i].s_m + best_t * ds_);
  out.d_m = cross(dir(out.at.theta_rad), p - out.at.p);
  return out;
}

std::vector<Eigen::Vector3d> PathCurve::poses(double s0_m, double s1_m, double max_step_m,
                                              double max_turn_rad) const {
  std::vector<Eigen::Vector3d> out;
  if (samples_.empty() || s1_m < s0_m) return out;
  double s = s0_m;
  while (true) {
    const CurvePoint p = at(s);
    out.emplace_back(p.p.x(), p.p.y(), p.theta_rad);
    if (s >= s1_m) break;
    // The step that keeps the heading change under max_turn at the largest curvature nearby.
    const double k = maxCurvature(s, std::min(s1_m, s + max_step_m));
    const double step = k > 1e-9 ? std::min(max_step_m, max_turn_rad / k) : max_step_m;
    s = std::min(s1_m, s + std::max(step, 1e-4));
  }
  return out;
}

CurvePoint PathCurve::extrapolated(double s_m) const {
  if (s_m <= s_last_knot_ || samples_.empty()) return at(s_m);
  const CurvePoint end = at(s_last_knot_);
  const double ds = s_m - s_last_knot_, k = end_curvature_;
  CurvePoint p{s_m, end.p, end.theta_rad + k * ds, k};
  if (std::abs(k * ds) < 1e-9) {
    p.p += ds * dir(end.theta_rad);
  } else {
    p.p += Eigen::Vector2d(std::sin(p.theta_rad) - std::sin(end.theta_rad),
                           std::cos(end.theta_rad) - std::cos(p.theta_rad)) /
           k;
  }
  p.theta_rad = wrapAngle(p.theta_rad);
  return p;
}

double PathCurve::maxCurvature(double s0_m, double s1_m) const {
  if (samples_.empty()) return 0.0;
  double k = 0.0;
  for (std::size_t i = indexAt(s0_m); i <= indexAt(s1_m); ++i) {
    k = std::max(k, std::abs(samples_[i].curvature_per_m));
  }
  return k;
}

}  // namespace mmh::navigation
