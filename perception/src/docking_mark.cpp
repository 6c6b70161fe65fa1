#include "mmh/perception/docking_mark.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace mmh::perception {

DockingMarkDetector::DockingMarkDetector(const DockingMarkOptions& options)
    : o_(options), seg_(options.band, options.morph_kernel_px) {}

DockingMarkMeasurement DockingMarkDetector::measure(const cv::Mat& bgr,
                                                    const GroundProjector& projector) {
  DockingMarkMeasurement m;
  const cv::Mat& mask = seg_.segment(bgr);
  BlobOptions bo;
  bo.min_area_px = o_.min_area_px;
  std::vector<Blob> blobs = extractBlobs(mask, bo, labels_);
  const Blob* best = nullptr;
  for (const Blob& b : blobs) {
    if (!best || b.area_px > best->area_px) best = &b;
  }
  if (!best) return m;
  m.blob = *best;
  const cv::Rect& r = best->bbox;
  m.touches_border =
      r.x <= 0 || r.y <= 0 || r.x + r.width >= bgr.cols || r.y + r.height >= bgr.rows;
  if (m.touches_border || !projector.pixelsToGround(best->contour, &polygon_)) return m;
  // The size from the outline projected onto the floor (it runs through the boundary pixels'
  // centres: half a pixel short on each side, well within the tolerance).
  const Eigen::Vector2d lw = polygonMoments(polygon_).lengthWidth();
  m.length_m = lw.x();
  m.width_m = lw.y();
  const double tol = o_.size_tolerance;
  if (std::abs(m.length_m / o_.length_m - 1.0) > tol ||
      std::abs(m.width_m / o_.width_m - 1.0) > tol) {
    return m;
  }
  // Centroid and axis to a fraction of a pixel: a binary outline moves in whole pixels (its axis
  // by ~1 px over the mark's length: 0.15 deg), so the moments are taken of a soft membership
  // instead. R - B is linear in a pixel's share of mark (the renderer and a lens mix colours
  // linearly) and blind to the grey floor's texture: w = (c - c_floor) / (c_mark - c_floor),
  // unclamped (noise stays zero-mean), over the blob grown by 3 px.
  cv::Mat grown;
  const cv::Rect roi = (r + cv::Size(8, 8) - cv::Point(4, 4)) & cv::Rect(0, 0, bgr.cols, bgr.rows);
  cv::Mat blob_mask = cv::Mat::zeros(roi.size(), CV_8U);
  std::vector<std::vector<cv::Point>> outline{best->contour};
  cv::drawContours(blob_mask, outline, 0, 255, cv::FILLED, cv::LINE_8, cv::noArray(), 1, -roi.tl());
  cv::Mat inner;
  cv::erode(blob_mask, inner, cv::Mat(), cv::Point(-1, -1), 3);
  cv::dilate(blob_mask, grown, cv::Mat(), cv::Point(-1, -1), 3);
  cv::Mat ring_out;
  cv::dilate(blob_mask, ring_out, cv::Mat(), cv::Point(-1, -1), 4);
  cv::subtract(ring_out, grown, ring_out);  // a 1 px band just outside the grown blob: floor
  double mark_sum = 0.0, floor_sum = 0.0;
  int mark_n = 0, floor_n = 0;
  for (int v = 0; v < roi.height; ++v) {
    const uint8_t* px = seg_.filtered().ptr<uint8_t>(roi.y + v) + 3 * roi.x;
    const uint8_t* in = inner.ptr<uint8_t>(v);
    const uint8_t* out = ring_out.ptr<uint8_t>(v);
    for (int u = 0; u < roi.width; ++u) {
      const double c = static_cast<double>(px[3 * u + 2]) - px[3 * u];
      if (in[u]) mark_sum += c, ++mark_n;
      if (out[u]) floor_sum += c, ++floor_n;
    }
  }
  if (mark_n == 0 || floor_n == 0) return m;
  const double c_mark = mark_sum / mark_n, c_floor = floor_sum / floor_n;
  if (c_mark - c_floor < 10.0) return m;
  double s0 = 0, su = 0, sv = 0, suu = 0, svv = 0, suv = 0;
  for (int v = 0; v < roi.height; ++v) {
    // The unfiltered frame: the weighted average filter would blur the edges symmetrically
    // anyway, but noise is what it is there to reduce and the sums average it already.
    const uint8_t* px = bgr.ptr<uint8_t>(roi.y + v) + 3 * roi.x;
    const uint8_t* g = grown.ptr<uint8_t>(v);
    const double y = v + roi.y;
    for (int u = 0; u < roi.width; ++u) {
      if (!g[u]) continue;
      const double w =
          (static_cast<double>(px[3 * u + 2]) - px[3 * u] - c_floor) / (c_mark - c_floor);
      const double x = u + roi.x;
      s0 += w;
      su += w * x;
      sv += w * y;
      suu += w * x * x;
      svv += w * y * y;
      suv += w * x * y;
    }
  }
  if (s0 <= 1.0) return m;
  const cv::Point2d c(su / s0, sv / s0);
  const double muu = suu / s0 - c.x * c.x, mvv = svv / s0 - c.y * c.y;
  const double muv = suv / s0 - c.x * c.y;
  const double axis = 0.5 * std::atan2(2.0 * muv, muu - mvv);
  // Into the floor: the centroid's ray, and the axis through two points along it (the look-down
  // view is nearly affine over the mark; perspective moves the centroid by microns there).
  const double half = 0.25 * best->major_length_px;
  const cv::Point2d d(half * std::cos(axis), half * std::sin(axis));
  const auto p0 = projector.pixelToGround(c);
  const auto pa = projector.pixelToGround(c - d);
  const auto pb = projector.pixelToGround(c + d);
  if (!p0 || !pa || !pb) return m;
  m.p_BD = *p0;
  const Eigen::Vector2d dir = *pb - *pa;
  double yaw = std::atan2(dir.y(), dir.x());
  if (yaw > 0.5 * 3.14159265358979323846) yaw -= 3.14159265358979323846;
  if (yaw <= -0.5 * 3.14159265358979323846) yaw += 3.14159265358979323846;
  m.yaw_B_rad = yaw;
  m.found = true;
  return m;
}

}  // namespace mmh::perception
