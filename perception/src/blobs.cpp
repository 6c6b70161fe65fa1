#include "mmh/perception/blobs.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace mmh::perception {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Accumulator {
  int64_t n = 0;
  int64_t su = 0, sv = 0;
  int64_t suu = 0, suv = 0, svv = 0;
  int umin = 1 << 30, vmin = 1 << 30, umax = -1, vmax = -1;
};

void measureShape(const cv::Mat& labels, int label, const BlobOptions& options, Blob& blob) {
  // The blob alone in its bounding box, padded by one pixel so the outside background is connected.
  const cv::Rect roi = blob.bbox;
  cv::Mat own(roi.height + 2, roi.width + 2, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < roi.height; ++v) {
    const int* l = labels.ptr<int>(roi.y + v) + roi.x;
    uint8_t* o = own.ptr<uint8_t>(v + 1) + 1;
    for (int u = 0; u < roi.width; ++u) o[u] = (l[u] == label) ? 255 : 0;
  }
  // Holes: background components (4-connected, dual of the 8-connected foreground) other than the
  // outside one.
  cv::Mat background = 255 - own;
  cv::Mat bg_labels, stats, centroids;
  const int n =
      cv::connectedComponentsWithStats(background, bg_labels, stats, centroids, 4, CV_32S);
  const int outside = bg_labels.at<int>(0, 0);
  blob.holes = 0;
  int hole_area = 0;
  for (int i = 1; i < n; ++i) {
    if (i == outside) continue;
    hole_area += stats.at<int>(i, cv::CC_STAT_AREA);
    if (stats.at<int>(i, cv::CC_STAT_AREA) >= options.min_hole_area_px) ++blob.holes;
  }
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(own, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE,
                   cv::Point(roi.x - 1, roi.y - 1));
  if (contours.empty()) return;
  auto largest = std::max_element(contours.begin(), contours.end(),
                                  [](const auto& a, const auto& b) { return a.size() < b.size(); });
  blob.contour = std::move(*largest);
  // Roundness 4 pi A / P^2 of the filled outline. The pixel staircase would inflate the perimeter
  // (by about 5% on a circle): measure it on a polygon fitted within one pixel, and add the half
  // pixel between the pixel-centre contour and the region's true edge (2 pi 0.5).
  std::vector<cv::Point> poly;
  cv::approxPolyDP(blob.contour, poly, 1.0, true);
  const double perimeter = cv::arcLength(poly, true) + kPi;
  const double filled_area = blob.area_px + hole_area;
  blob.roundness = perimeter > 0.0 ? 4.0 * kPi * filled_area / (perimeter * perimeter) : 0.0;
}

}  // namespace

std::vector<Blob> extractBlobs(const cv::Mat& mask, const BlobOptions& options, cv::Mat& labels) {
  CV_Assert(mask.type() == CV_8UC1);
  const int n = cv::connectedComponents(mask, labels, 8, CV_32S, cv::CCL_BBDT);
  std::vector<Accumulator> acc(static_cast<std::size_t>(n));
  for (int v = 0; v < labels.rows; ++v) {
    const int* l = labels.ptr<int>(v);
    for (int u = 0; u < labels.cols; ++u) {
      const int k = l[u];
      if (k == 0) continue;
      Accumulator& a = acc[k];
      ++a.n;
      a.su += u;
      a.sv += v;
      a.suu += int64_t{u} * u;
      a.suv += int64_t{u} * v;
      a.svv += int64_t{v} * v;
      a.umin = std::min(a.umin, u);
      a.umax = std::max(a.umax, u);
      a.vmin = std::min(a.vmin, v);
      a.vmax = std::max(a.vmax, v);
    }
  }
  std::vector<Blob> blobs;
  for (int k = 1; k < n; ++k) {
    const Accumulator& a = acc[k];
    if (a.n < options.min_area_px) continue;
    Blob b;
    b.area_px = static_cast<int>(a.n);
    b.bbox = cv::Rect(a.umin, a.vmin, a.umax - a.umin + 1, a.vmax - a.vmin + 1);
    const double nn = static_cast<double>(a.n);
    const double cu = static_cast<double>(a.su) / nn, cv_ = static_cast<double>(a.sv) / nn;
    b.cog_px = {cu, cv_};
    // Pixels are unit squares: add 1/12 to the variances of the pixel-centre samples.
    b.mu20 = static_cast<double>(a.suu) / nn - cu * cu + 1.0 / 12.0;
    b.mu02 = static_cast<double>(a.svv) / nn - cv_ * cv_ + 1.0 / 12.0;
    b.mu11 = static_cast<double>(a.suv) / nn - cu * cv_;
    b.axis_angle_rad = 0.5 * std::atan2(2.0 * b.mu11, b.mu20 - b.mu02);
    const double mean = 0.5 * (b.mu20 + b.mu02);
    const double root = std::sqrt(0.25 * (b.mu20 - b.mu02) * (b.mu20 - b.mu02) + b.mu11 * b.mu11);
    const double l1 = mean + root, l2 = std::max(mean - root, 1e-9);
    b.aspect_ratio = std::sqrt(l1 / l2);
    b.major_length_px = std::sqrt(12.0 * l1);
    measureShape(labels, k, options, b);
    blobs.push_back(std::move(b));
  }
  return blobs;
}

}  // namespace mmh::perception
