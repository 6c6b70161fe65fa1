#include "mmh/manipulation/ibvs.hpp"

#include <Eigen/SVD>
#include <stdexcept>

namespace mmh::manipulation {

Eigen::Matrix<double, 2, 6> pointInteraction(double x, double y, double Z) {
  Eigen::Matrix<double, 2, 6> L;
  L << -1.0 / Z, 0.0, x / Z, x * y, -(1.0 + x * x), y,  //
      0.0, -1.0 / Z, y / Z, 1.0 + y * y, -x * y, -x;
  return L;
}

Twist ibvsTwist(const std::vector<Eigen::Vector2d>& points,
                const std::vector<Eigen::Vector2d>& desired, const std::vector<double>& depths_m,
                double gain) {
  const std::size_t n = points.size();
  if (n == 0 || desired.size() != n || depths_m.size() != n) {
    throw std::invalid_argument("ibvsTwist: points, desired and depths must have one size > 0");
  }
  Eigen::MatrixXd L(2 * n, 6);
  Eigen::VectorXd e(2 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<Eigen::Index>(2 * i);
    L.middleRows<2>(k) = pointInteraction(points[i].x(), points[i].y(), depths_m[i]);
    e.segment<2>(k) = points[i] - desired[i];
  }
  const Eigen::VectorXd v = -gain * L.jacobiSvd(Eigen::ComputeThinU | Eigen::ComputeThinV).solve(e);
  Twist V;
  V.v = v.head<3>();
  V.w = v.tail<3>();
  return V;
}

}  // namespace mmh::manipulation
