#pragma once

#include <Eigen/Core>
#include <vector>

#include "mmh/manipulation/camera_motion.hpp"

namespace mmh::manipulation {

/// The classical baseline: image-based visual servoing on point features (Chaumette and
/// Hutchinson, 2006). A point at normalised image coordinates (x, y) = (X/Z, Y/Z) of depth Z moves
/// as s' = L(x, y, Z) V_C under the camera's twist V_C = (v, w) in its own frame, with
///   L = [ -1/Z   0    x/Z   x y     -(1 + x^2)   y ]
///       [  0   -1/Z   y/Z   1 + y^2   -x y      -x ].
Eigen::Matrix<double, 2, 6> pointInteraction(double x, double y, double Z);

/// The camera twist that drives the points' error e = s - s* to zero exponentially:
/// V_C = -gain L^+ e, with L stacked from every point (its pseudo-inverse by SVD), each point's
/// depth as estimated (the nominal model). `points` and `desired` hold normalised coordinates.
Twist ibvsTwist(const std::vector<Eigen::Vector2d>& points,
                const std::vector<Eigen::Vector2d>& desired, const std::vector<double>& depths_m,
                double gain);

}  // namespace mmh::manipulation
