#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "mmh/common/camera_model.hpp"

namespace mmh::perception {

enum class ProjectionModel {
  kExact,  ///< the pixel's ray intersected with the floor from the full pose X_BC (any roll, zoom)
  kPaper,  ///< the paper's eqs. (1)-(4): exact on the centre row only, assumes no roll
};

/// Monocular distance perception: image pixels <-> points on the floor plane z_B = 0.
/// X_BC is the camera's optical frame (x right, y down, z forward) in the base frame B.
class GroundProjector {
 public:
  GroundProjector(const CameraIntrinsics& intrinsics, const Eigen::Isometry3d& X_BC,
                  ProjectionModel model = ProjectionModel::kExact);

  /// p_BQ of the floor point Q seen at pixel (u, v); nullopt above the horizon.
  std::optional<Eigen::Vector2d> pixelToGround(const cv::Point2d& px) const;
  /// The same for many pixels at once (one undistortion call); false when any is above the
  /// horizon, `out` then holds nothing useful.
  bool pixelsToGround(const std::vector<cv::Point>& px, std::vector<Eigen::Vector2d>* out) const;
  /// Each pixel's floor point, nullopt for those above the horizon (one undistortion call).
  void pixelsToGroundEach(const std::vector<cv::Point2d>& px,
                          std::vector<std::optional<Eigen::Vector2d>>* out) const;
  /// Pixel of a point given in B (distortion applied); nullopt behind the camera.
  std::optional<cv::Point2d> pointToPixel(const Eigen::Vector3d& p_BQ) const;

  const Eigen::Isometry3d& X_BC() const { return X_BC_; }
  const CameraIntrinsics& intrinsics() const { return k_; }
  ProjectionModel model() const { return model_; }

 private:
  Eigen::Vector2d undistort(const cv::Point2d& px) const;  // normalized image coordinates
  std::optional<Eigen::Vector2d> exact(const cv::Point2d& px) const;
  std::optional<Eigen::Vector2d> exactNormalized(const Eigen::Vector2d& n) const;
  std::optional<Eigen::Vector2d> paper(const cv::Point2d& px) const;

  CameraIntrinsics k_;
  Eigen::Isometry3d X_BC_;
  ProjectionModel model_;
  cv::Mat K_, dist_;
};

/// Centroid (shoelace) of a polygon on the floor; the vertices' mean when the area vanishes.
Eigen::Vector2d polygonCentroid(const std::vector<Eigen::Vector2d>& polygon);
/// Unsigned area (shoelace) of a simple polygon, m^2 for a polygon on the floor.
double polygonArea(const std::vector<Eigen::Vector2d>& polygon);
/// Area moments of a simple polygon (Green's theorem over its edges), for any vertex order.
struct PolygonMoments {
  double area = 0.0;
  Eigen::Vector2d centroid{0, 0};
  double mxx = 0.0, myy = 0.0, mxy = 0.0;  ///< central second moments per area
  /// Principal (major) axis, angle from x in (-pi/2, pi/2].
  double axisAngle() const;
  /// sqrt(12 lambda) of the two eigenvalues: length and width of a rectangle (exact for one).
  Eigen::Vector2d lengthWidth() const;
};
PolygonMoments polygonMoments(const std::vector<Eigen::Vector2d>& polygon);
/// Length and width of a simple polygon as a rectangle with the same area moments: sqrt(12
/// lambda) of the two eigenvalues of its central second moments per area (exact for a rectangle).
Eigen::Vector2d polygonLengthWidth(const std::vector<Eigen::Vector2d>& polygon);

}  // namespace mmh::perception
