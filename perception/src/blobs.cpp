#include "mmh/perception/blobs.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace mmh::perception {

namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

std::vector<Blob> extractBlobs(const cv::Mat& mask, const BlobOptions& options, cv::Mat& labels) {
  CV_Assert(mask.type() == CV_8UC1);
  // A landmark frame is mostly background: find each 8-connected region by its outer border
  // (findContours skips empty runs fast), then label and measure only inside its bounding box.
  // This is several times cheaper than labeling the whole frame with statistics.
  std::vector<std::vector<cv::Point>> outlines;
  cv::findContours(mask, outlines, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  std::vector<Blob> blobs;
  cv::Mat own, bg_labels, stats, centroids;
  for (auto& outline : outlines) {
    const cv::Rect roi = cv::boundingRect(outline);
    if (roi.area() < options.min_area_px) continue;
    cv::connectedComponents(mask(roi), labels, 8, CV_32S);
    const int k = labels.at<int>(outline[0] - roi.tl());
    // The region alone, padded by one pixel so the outside background is connected.
    own.create(roi.height + 2, roi.width + 2, CV_8UC1);
    own.setTo(0);
    int64_t n = 0, su = 0, sv = 0, suu = 0, suv = 0, svv = 0;
    for (int y = 0; y < roi.height; ++y) {
      const int* l = labels.ptr<int>(y);
      uint8_t* o = own.ptr<uint8_t>(y + 1) + 1;
      const int v = roi.y + y;
      for (int x = 0; x < roi.width; ++x) {
        if (l[x] != k) continue;
        o[x] = 255;
        const int u = roi.x + x;
        ++n;
        su += u;
        sv += v;
        suu += int64_t{u} * u;
        suv += int64_t{u} * v;
        svv += int64_t{v} * v;
      }
    }
    if (n < options.min_area_px) continue;
    Blob b;
    b.area_px = static_cast<int>(n);
    b.bbox = roi;
    const double nn = static_cast<double>(n);
    const double cu = static_cast<double>(su) / nn, cv_ = static_cast<double>(sv) / nn;
    b.cog_px = {cu, cv_};
    // Pixels are unit squares: add 1/12 to the variances of the pixel-centre samples.
    b.mu20 = static_cast<double>(suu) / nn - cu * cu + 1.0 / 12.0;
    b.mu02 = static_cast<double>(svv) / nn - cv_ * cv_ + 1.0 / 12.0;
    b.mu11 = static_cast<double>(suv) / nn - cu * cv_;
    b.axis_angle_rad = 0.5 * std::atan2(2.0 * b.mu11, b.mu20 - b.mu02);
    const double mean = 0.5 * (b.mu20 + b.mu02);
    const double root = std::sqrt(0.25 * (b.mu20 - b.mu02) * (b.mu20 - b.mu02) + b.mu11 * b.mu11);
    const double l1 = mean + root, l2 = std::max(mean - root, 1e-9);
    b.aspect_ratio = std::sqrt(l1 / l2);
    b.major_length_px = std::sqrt(12.0 * l1);
    // Holes: background regions (4-connected, the dual of 8-connected foreground) other than the
    // outside one.
    const int nb =
        cv::connectedComponentsWithStats(255 - own, bg_labels, stats, centroids, 4, CV_32S);
    const int outside = bg_labels.at<int>(0, 0);
    int hole_area = 0;
    for (int i = 1; i < nb; ++i) {
      if (i == outside) continue;
      hole_area += stats.at<int>(i, cv::CC_STAT_AREA);
      if (stats.at<int>(i, cv::CC_STAT_AREA) >= options.min_hole_area_px) ++b.holes;
    }
    // Roundness 4 pi A / P^2 of the filled outline. The pixel staircase would inflate the
    // perimeter (by about 5% on a circle): measure it on a polygon fitted within one pixel, and
    // add the half pixel between the pixel-centre contour and the region's true edge (2 pi 0.5).
    std::vector<cv::Point> poly;
    cv::approxPolyDP(outline, poly, 1.0, true);
    const double perimeter = cv::arcLength(poly, true) + kPi;
    b.roundness = 4.0 * kPi * (b.area_px + hole_area) / (perimeter * perimeter);
    b.contour = std::move(outline);
    blobs.push_back(std::move(b));
  }
  return blobs;
}

}  // namespace mmh::perception
