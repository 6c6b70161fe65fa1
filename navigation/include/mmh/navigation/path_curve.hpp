#pragma once

#include <Eigen/Core>
#include <vector>

namespace mmh::navigation {

/// A point of a mark the curve passes through, with the path's direction there (frame O).
struct PathKnot {
  Eigen::Vector2d p{0, 0};
  double theta_rad = 0.0;
};

/// A point of the curve at arc length s: position, tangent direction and curvature (1/m, positive
/// turning left).
struct CurvePoint {
  double s_m = 0.0;
  Eigen::Vector2d p{0, 0};
  double theta_rad = 0.0;
  double curvature_per_m = 0.0;
};

/// The closest point of the curve to a position, and the position's signed offset from it.
struct CurveProjection {
  CurvePoint at;
  double d_m = 0.0;  ///< positive left of the direction of travel (eq. 5's sign)
};

/// The path the marks were laid along, as one smooth curve: a cubic Hermite segment between each
/// pair of consecutive knots, with the knots' directions as tangents and both handles sized as
/// for the circular arc that turns by the same angle over the same chord (so an arc through marks
/// laid on a circle is reproduced to within 3e-4 of its radius, and a line exactly), a line back
/// from the first knot and a line ahead along the last one. Sampled by arc length, so queries cost
/// a few samples.
class PathCurve {
 public:
  PathCurve() = default;
  /// `knots` in path order; back_m and ahead_m are the straight extensions.
  PathCurve(const std::vector<PathKnot>& knots, double back_m, double ahead_m,
            double sample_m = 0.01);

  bool empty() const { return samples_.empty(); }
  /// Arc length of the first knot (the back extension lies before it) and of the curve's end.
  double firstKnotS() const { return s_first_knot_; }
  double lastKnotS() const { return s_last_knot_; }
  double length() const { return samples_.empty() ? 0.0 : samples_.back().s_m; }

  /// The point at arc length s, clamped to the curve (linear between samples).
  CurvePoint at(double s_m) const;
  /// The closest point of the curve to p, searched within +- window_m of s_hint when a hint is
  /// given (a robot moves along the curve; a global search could jump to a nearby branch of an
  /// S-curve), over the whole curve otherwise.
  CurveProjection project(const Eigen::Vector2d& p, double s_hint = -1.0,
                          double window_m = 1.0) const;
  /// Largest |curvature| over [s0, s1].
  double maxCurvature(double s0_m, double s1_m) const;

 private:
  std::size_t indexAt(double s_m) const;
  std::vector<CurvePoint> samples_;
  double s_first_knot_ = 0.0, s_last_knot_ = 0.0, ds_ = 0.01;
};

/// The Hermite handle (tangent length / 3, i.e. the Bezier control distance) of a circular arc that
/// turns by `turn_rad` over a chord of `chord_m`: (4/3) tan(turn/4) R with R = chord / (2
/// sin(turn/2)); chord / 3 for a straight segment.
double arcHandle(double chord_m, double turn_rad);

}  // namespace mmh::navigation
