#include "mmh/perception/ground_projection.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>

namespace mmh::perception {

GroundProjector::GroundProjector(const CameraIntrinsics& intrinsics, const Eigen::Isometry3d& X_BC,
                                 ProjectionModel model)
    : k_(intrinsics), X_BC_(X_BC), model_(model) {
  K_ = (cv::Mat_<double>(3, 3) << k_.fx, 0, k_.cx, 0, k_.fy, k_.cy, 0, 0, 1);
  dist_ = cv::Mat(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) dist_.at<double>(i) = k_.distortion[i];
}

Eigen::Vector2d GroundProjector::undistort(const cv::Point2d& px) const {
  if (!k_.hasDistortion()) return {(px.x - k_.cx) / k_.fx, (px.y - k_.cy) / k_.fy};
  std::vector<cv::Point2d> in{px}, out;
  cv::undistortPoints(in, out, K_, dist_);
  return {out[0].x, out[0].y};
}

std::optional<Eigen::Vector2d> GroundProjector::pixelToGround(const cv::Point2d& px) const {
  return model_ == ProjectionModel::kExact ? exact(px) : paper(px);
}

std::optional<Eigen::Vector2d> GroundProjector::exact(const cv::Point2d& px) const {
  return exactNormalized(undistort(px));
}

bool GroundProjector::pixelsToGround(const std::vector<cv::Point>& px,
                                     std::vector<Eigen::Vector2d>* out) const {
  out->clear();
  out->reserve(px.size());
  if (model_ == ProjectionModel::kExact && k_.hasDistortion()) {
    std::vector<cv::Point2d> in(px.begin(), px.end()), normalized;
    cv::undistortPoints(in, normalized, K_, dist_);
    for (const auto& n : normalized) {
      const auto q = exactNormalized({n.x, n.y});
      if (!q) return false;
      out->push_back(*q);
    }
    return true;
  }
  for (const auto& p : px) {
    const auto q = pixelToGround(cv::Point2d(p.x, p.y));
    if (!q) return false;
    out->push_back(*q);
  }
  return true;
}

void GroundProjector::pixelsToGroundEach(const std::vector<cv::Point2d>& px,
                                         std::vector<std::optional<Eigen::Vector2d>>* out) const {
  out->clear();
  out->reserve(px.size());
  if (model_ == ProjectionModel::kExact && k_.hasDistortion()) {
    std::vector<cv::Point2d> normalized;
    cv::undistortPoints(px, normalized, K_, dist_);
    for (const auto& n : normalized) out->push_back(exactNormalized({n.x, n.y}));
    return;
  }
  for (const auto& p : px) out->push_back(pixelToGround(p));
}

std::optional<Eigen::Vector2d> GroundProjector::exactNormalized(const Eigen::Vector2d& n) const {
  const Eigen::Vector3d d_B = X_BC_.linear() * Eigen::Vector3d(n.x(), n.y(), 1.0);
  const Eigen::Vector3d o_B = X_BC_.translation();
  if (d_B.z() >= -1e-9 || o_B.z() <= 0.0) return std::nullopt;
  const double t = -o_B.z() / d_B.z();
  return Eigen::Vector2d(o_B.x() + t * d_B.x(), o_B.y() + t * d_B.y());
}

std::optional<Eigen::Vector2d> GroundProjector::paper(const cv::Point2d& px) const {
  // Eqs. (1)-(4). theta_cp: angle of the optical axis from the downward vertical; E: elevation.
  const Eigen::Vector3d z_B = X_BC_.linear().col(2);
  const double E = X_BC_.translation().z();
  const double theta_cp = std::acos(std::clamp(-z_B.z(), -1.0, 1.0));
  const double theta_x = k_.hfovRad(), theta_y = k_.vfovRad();
  const Eigen::Vector2d n = undistort(px);
  // v' and u' as pixel positions measured from the top-left corner of a centred image.
  const double v_img = n.y() * k_.fy + 0.5 * k_.height;
  const double u_img = n.x() * k_.fx + 0.5 * k_.width;
  const double theta_v = std::atan(std::tan(0.5 * theta_y) * (2.0 * v_img / k_.height - 1.0));
  const double elev = theta_cp - theta_v;  // ray angle from the vertical
  if (elev >= 0.5 * 3.14159265358979323846 || E <= 0.0) return std::nullopt;
  const double Y = E * std::tan(elev);  // (2)
  const double theta_u =
      std::atan(std::tan(0.5 * theta_x) * (2.0 * u_img / k_.width - 1.0));  // (3)
  const double L = E / std::cos(theta_cp);                                  // (3)
  const double X = L * std::tan(theta_u);                                   // (4)
  // Y runs forward along the optical axis' floor direction, X to the image's right.
  Eigen::Vector2d fwd(z_B.x(), z_B.y());
  if (fwd.norm() < 1e-9) fwd = Eigen::Vector2d(-X_BC_.linear()(0, 1), -X_BC_.linear()(1, 1));
  fwd.normalize();
  const Eigen::Vector2d right(fwd.y(), -fwd.x());
  const Eigen::Vector2d foot(X_BC_.translation().x(), X_BC_.translation().y());
  return foot + Y * fwd + X * right;
}

std::optional<cv::Point2d> GroundProjector::pointToPixel(const Eigen::Vector3d& p_BQ) const {
  const Eigen::Vector3d p_C = X_BC_.inverse() * p_BQ;
  if (p_C.z() <= 1e-9) return std::nullopt;
  double x = p_C.x() / p_C.z(), y = p_C.y() / p_C.z();
  if (k_.hasDistortion()) {
    const auto& d = k_.distortion;
    const double r2 = x * x + y * y;
    const double radial = 1.0 + d[0] * r2 + d[1] * r2 * r2 + d[4] * r2 * r2 * r2;
    const double xd = x * radial + 2.0 * d[2] * x * y + d[3] * (r2 + 2.0 * x * x);
    const double yd = y * radial + d[2] * (r2 + 2.0 * y * y) + 2.0 * d[3] * x * y;
    x = xd;
    y = yd;
  }
  return cv::Point2d(k_.fx * x + k_.cx, k_.fy * y + k_.cy);
}

double polygonArea(const std::vector<Eigen::Vector2d>& polygon) {
  double a2 = 0.0;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = polygon[i];
    const Eigen::Vector2d& q = polygon[(i + 1) % n];
    a2 += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * std::abs(a2);
}

PolygonMoments polygonMoments(const std::vector<Eigen::Vector2d>& polygon) {
  PolygonMoments m;
  const std::size_t n = polygon.size();
  if (n < 3) return m;
  // About the first vertex (for precision).
  const Eigen::Vector2d o = polygon[0];
  double a2 = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d p = polygon[i] - o, q = polygon[(i + 1) % n] - o;
    const double c = p.x() * q.y() - q.x() * p.y();
    a2 += c;
    sx += (p.x() + q.x()) * c;
    sy += (p.y() + q.y()) * c;
    sxx += (p.x() * p.x() + p.x() * q.x() + q.x() * q.x()) * c;
    syy += (p.y() * p.y() + p.y() * q.y() + q.y() * q.y()) * c;
    sxy += (p.x() * q.y() + 2 * p.x() * p.y() + 2 * q.x() * q.y() + q.x() * p.y()) * c;
  }
  if (std::abs(a2) < 1e-15) return m;
  const double A = 0.5 * a2;
  const double cx = sx / (6 * A), cy = sy / (6 * A);
  m.area = std::abs(A);
  m.centroid = o + Eigen::Vector2d(cx, cy);
  m.mxx = sxx / (12 * A) - cx * cx;
  m.myy = syy / (12 * A) - cy * cy;
  m.mxy = sxy / (24 * A) - cx * cy;
  return m;
}

double PolygonMoments::axisAngle() const {
  double a = 0.5 * std::atan2(2.0 * mxy, mxx - myy);
  if (a <= -0.5 * 3.14159265358979323846) a += 3.14159265358979323846;
  return a;
}

Eigen::Vector2d PolygonMoments::lengthWidth() const {
  const double mean = 0.5 * (mxx + myy);
  const double diff = std::sqrt(std::max(0.0, 0.25 * (mxx - myy) * (mxx - myy) + mxy * mxy));
  return {std::sqrt(12.0 * std::max(0.0, mean + diff)),
          std::sqrt(12.0 * std::max(0.0, mean - diff))};
}

Eigen::Vector2d polygonLengthWidth(const std::vector<Eigen::Vector2d>& polygon) {
  return polygonMoments(polygon).lengthWidth();
}

Eigen::Vector2d polygonCentroid(const std::vector<Eigen::Vector2d>& polygon) {
  double a2 = 0.0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = polygon[i];
    const Eigen::Vector2d& q = polygon[(i + 1) % n];
    const double cross = p.x() * q.y() - q.x() * p.y();
    a2 += cross;
    c += cross * (p + q);
  }
  if (std::abs(a2) < 1e-12) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& p : polygon) mean += p;
    return n ? Eigen::Vector2d(mean / static_cast<double>(n)) : mean;
  }
  return c / (3.0 * a2);
}

}  // namespace mmh::perception
