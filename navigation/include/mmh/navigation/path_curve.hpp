#pragma once

#include <Eigen/Core>
#include <limits>
#include <vector>

namespace mmh::navigation {

/// A point of a mark the curve passes through, with the path's direction there (frame O).
struct PathKnot {
  Eigen::Vector2d p{0, 0};
  double theta_rad = 0.0;
  /// The path's curvature there when known (estimateCurvatures), NaN otherwise.
  double curvature_per_m = std::numeric_limits<double>::quiet_NaN();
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

/// The path the marks were laid along, as one smooth curve: a cubic Bezier segment between each
/// pair of consecutive knots with the knots' directions as tangents, a line back from the first
/// knot and a line ahead along the last one. Where both knots carry a curvature, the handles are
/// those of the cubic that has these curvatures at its ends (G2: a line running into an arc, or an
/// S-bend, is followed instead of averaged into one arc); otherwise, or when no such cubic exists,
/// both handles are those of the circular arc that turns by the same angle over the same chord (so
/// marks laid on a circle give it to within 3e-4 of its radius, and a line exactly). Sampled by arc
/// length, so queries cost a few samples.
class PathCurve {
 public:
  PathCurve() = default;
  /// `knots` in path order; back_m and ahead_m are the straight extensions.
  PathCurve(const std::vector<PathKnot>& knots, double back_m, double ahead_m,
            double sample_m = 0.01);
  /// The same in place (the buffers are kept: a tracker refits every cycle).
  void build(const std::vector<PathKnot>& knots, double back_m, double ahead_m,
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

  /// Poses (x, y, heading) along [s0, s1], at most max_step_m and max_turn_rad apart, both ends
  /// included: what a collision check samples (a footprint cannot pass a cell between them).
  std::vector<Eigen::Vector3d> poses(double s0_m, double s1_m, double max_step_m,
                                     double max_turn_rad) const;

  /// The mean curvature of the last segment (its turn over its length; 0 with one knot).
  double endCurvature() const { return end_curvature_; }
  /// Where the path goes on past the last knot if it keeps bending as it did there: the curve up
  /// to the last knot, an arc of endCurvature() beyond it (not the straight extension).
  CurvePoint extrapolated(double s_m) const;

 private:
  std::size_t indexAt(double s_m) const;
  std::vector<CurvePoint> samples_;
  std::vector<CurvePoint> dense_;  ///< scratch of build()
  /// A circle around every kBlockSegments consecutive segments of the samples: project() skips
  /// the blocks that cannot hold a closer point than the best found.
  static constexpr std::size_t kBlockSegments = 16;
  struct Block {
    Eigen::Vector2d centre{0, 0};
    double radius = 0.0;
  };
  std::vector<Block> blocks_;
  double s_first_knot_ = 0.0, s_last_knot_ = 0.0, ds_ = 0.01;
  double end_curvature_ = 0.0;
};

/// The curvature of the path at each knot, from its two segments: each segment's own curvature is
/// that of the circular arc with its tangents (2 sin(turn / 2) / chord), and a knot takes the one
/// of the segment that is more nearly such an arc (its tangents more symmetric about its chord: a
/// knot on a line before a bend is on the line, one inside the bend is on the bend). The first
/// knot is on the straight line back (0); the last knot takes its one segment's.
void estimateCurvatures(std::vector<PathKnot>* knots);

/// Where a path leaving knot `a` along its circle of curvature turns onto a straight line through
/// q, the direction of that line (the tangent from q to the circle); the chord's direction when
/// `a` is straight or q lies inside the circle. For the goal ring: a station is approached
/// straight.
double exitDirection(const PathKnot& a, const Eigen::Vector2d& q);

/// The handles (a, b) of the cubic Bezier from p0 along t0 to p3 along t3 with curvatures k0 and
/// k3 at its ends; false when none lies within (0.01, 1) chords each.
bool g2Handles(const PathKnot& from, const PathKnot& to, double* a, double* b);

/// The Hermite handle (tangent length / 3, i.e. the Bezier control distance) of a circular arc that
/// turns by `turn_rad` over a chord of `chord_m`: (4/3) tan(turn/4) R with R = chord / (2
/// sin(turn/2)); chord / 3 for a straight segment.
double arcHandle(double chord_m, double turn_rad);

}  // namespace mmh::navigation
