#include "mmh/manipulation/ibvs.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace mmh::manipulation {
namespace {

/// A point fixed in the world, seen from a camera moving with twist V (in its own frame): its
/// coordinates in the camera frame change as P' = -v - w x P.
Eigen::Vector2d projectAfter(const Eigen::Vector3d& P, const Twist& V, double dt) {
  const Eigen::Vector3d Q = P + dt * (-V.v - V.w.cross(P));
  return {Q.x() / Q.z(), Q.y() / Q.z()};
}

TEST(Ibvs, InteractionMatrixMatchesTheNumericalImageMotion) {
  const Eigen::Vector3d P(0.12, -0.07, 0.55);
  const Eigen::Vector2d s(P.x() / P.z(), P.y() / P.z());
  const Eigen::Matrix<double, 2, 6> L = pointInteraction(s.x(), s.y(), P.z());
  for (int k = 0; k < 6; ++k) {
    Twist V;
    if (k < 3)
      V.v[k] = 1.0;
    else
      V.w[k - 3] = 1.0;
    const double dt = 1e-7;
    const Eigen::Vector2d ds = (projectAfter(P, V, dt) - projectAfter(P, V, -dt)) / (2 * dt);
    EXPECT_NEAR(ds.x(), L(0, k), 1e-6) << "column " << k;
    EXPECT_NEAR(ds.y(), L(1, k), 1e-6) << "column " << k;
  }
}

TEST(Ibvs, FourPointsConvergeOntoTheirReferenceWithTrueDepths) {
  // A 10 x 6 cm rectangle; the reference is the view 0.3 m above its centre, square-on. The
  // camera starts shifted, turned and tilted; each step applies the twist for 0.1 s exactly.
  const std::vector<Eigen::Vector3d> P_W = {
      {-0.05, -0.03, 0.0}, {0.05, -0.03, 0.0}, {0.05, 0.03, 0.0}, {-0.05, 0.03, 0.0}};
  const auto view = [&](const Eigen::Isometry3d& X_WC, std::vector<Eigen::Vector2d>* s,
                        std::vector<double>* Z) {
    s->clear();
    Z->clear();
    for (const auto& p : P_W) {
      const Eigen::Vector3d q = X_WC.inverse() * p;
      s->emplace_back(q.x() / q.z(), q.y() / q.z());
      Z->push_back(q.z());
    }
  };
  Eigen::Isometry3d X_ref = Eigen::Isometry3d::Identity();
  X_ref.linear() = Eigen::AngleAxisd(3.14159265358979, Eigen::Vector3d::UnitX()).toRotationMatrix();
  X_ref.translation() = Eigen::Vector3d(0, 0, 0.3);
  std::vector<Eigen::Vector2d> s_ref, s;
  std::vector<double> Z;
  view(X_ref, &s_ref, &Z);
  Eigen::Isometry3d X = X_ref;
  X.translate(Eigen::Vector3d(0.03, -0.02, -0.08));
  X.rotate(Eigen::AngleAxisd(0.15, Eigen::Vector3d(0.3, -0.2, 1.0).normalized()));
  double e0 = 0, e = 0;
  for (int k = 0; k < 60; ++k) {
    view(X, &s, &Z);
    e = 0;
    for (std::size_t i = 0; i < s.size(); ++i) e += (s[i] - s_ref[i]).squaredNorm();
    if (k == 0) e0 = e;
    const Twist V = ibvsTwist(s, s_ref, Z, 2.0);
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    const double dt = 0.1;
    if (V.w.norm() > 0)
      step.linear() = Eigen::AngleAxisd(V.w.norm() * dt, V.w.normalized()).toRotationMatrix();
    step.translation() = V.v * dt;
    X = X * step;
  }
  EXPECT_LT(std::sqrt(e), 1e-3 * std::sqrt(e0));
  EXPECT_LT((X.translation() - X_ref.translation()).norm(), 1e-4);
}

}  // namespace
}  // namespace mmh::manipulation
