#include "mmh/perception/blobs.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "mmh/perception/pixel_classes.hpp"

namespace mmh::perception {

namespace {

constexpr double kPi = 3.14159265358979323846;

/// Sets every pixel of value `from` connected to `seed` (8- or 4-connected, the seed's own value
/// `from`) to `to`, in a continuous CV_8UC1 image; returns how many. What cv::floodFill does with
/// zero tolerances, without its per-call buffers (it zeroes one on every call, which cost more
/// than a mark's small holes).
int fillRegion(cv::Mat& img, cv::Point seed, uint8_t from, uint8_t to, bool eight,
               std::vector<cv::Point>& stack) {
  CV_Assert(from != to);
  const int W = img.cols, H = img.rows;
  if (img.at<uint8_t>(seed) != from) return 0;
  // Scanline fill: a popped pixel's run in its row is filled whole, and the rows above and below
  // are searched under it (one pixel wider each side when 8-connected) for runs to push.
  const int reach = eight ? 1 : 0;
  stack.clear();
  stack.push_back(seed);
  int n = 0;
  while (!stack.empty()) {
    const cv::Point q = stack.back();
    stack.pop_back();
    uint8_t* row = img.ptr<uint8_t>(q.y);
    if (row[q.x] != from) continue;
    int x0 = q.x, x1 = q.x;
    while (x0 > 0 && row[x0 - 1] == from) --x0;
    while (x1 + 1 < W && row[x1 + 1] == from) ++x1;
    std::fill(row + x0, row + x1 + 1, to);
    n += x1 - x0 + 1;
    const int lo = std::max(0, x0 - reach), hi = std::min(W - 1, x1 + reach);
    for (const int y : {q.y - 1, q.y + 1}) {
      if (y < 0 || y >= H) continue;
      const uint8_t* r = img.ptr<uint8_t>(y);
      for (int x = lo; x <= hi; ++x) {
        if (r[x] != from) continue;
        stack.emplace_back(x, y);
        while (x + 1 <= hi && r[x + 1] == from) ++x;  // one seed per run
      }
    }
  }
  return n;
}

}  // namespace

std::vector<Blob> extractBlobs(const cv::Mat& mask, const BlobOptions& options, cv::Mat& labels) {
  CV_Assert(mask.type() == CV_8UC1);
  // A landmark frame is mostly background: find each 8-connected region by its outer border
  // (findContours skips empty runs fast), then flood-fill and measure only inside its bounding
  // box. This is several times cheaper than labeling the whole frame with statistics, or even the
  // box with cv::connectedComponents.
  // Only the box around the mask's nonzero pixels is traced (findContours pads it itself).
  const cv::Rect used = nonzeroBox(mask);
  if (used.empty()) return {};
  std::vector<std::vector<cv::Point>> outlines;
  cv::findContours(mask(used), outlines, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE, used.tl());
  std::vector<Blob> blobs;
  thread_local std::vector<cv::Point> stack;
  cv::Mat& own = labels;  // the blob's box, padded by one pixel so the outside is connected
  constexpr uint8_t kRegion = 128, kOutside = 64, kHole = 32;
  for (auto& outline : outlines) {
    const cv::Rect roi = cv::boundingRect(outline);
    if (roi.area() < options.min_area_px) continue;
    own.create(roi.height + 2, roi.width + 2, CV_8UC1);
    own.setTo(0);
    cv::compare(mask(roi), 0, own(cv::Rect(1, 1, roi.width, roi.height)), cv::CMP_NE);
    // The region: the 8-connected pixels of the outline's first point (other regions may reach
    // into its box, and islands into its holes).
    fillRegion(own, outline[0] - roi.tl() + cv::Point(1, 1), 255, kRegion, true, stack);
    int64_t n = 0, su = 0, sv = 0, suu = 0, suv = 0, svv = 0;
    for (int y = 0; y < roi.height; ++y) {
      uint8_t* o = own.ptr<uint8_t>(y + 1) + 1;
      const int v = roi.y + y;
      for (int x = 0; x < roi.width; ++x) {
        if (o[x] != kRegion) {
          o[x] = 0;  // background for the holes below
          continue;
        }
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
    // outside one, which the padding connects.
    fillRegion(own, cv::Point(0, 0), 0, kOutside, false, stack);
    int hole_area = 0;
    std::vector<int> hole_areas;
    for (int y = 1; y <= roi.height; ++y) {
      const uint8_t* o = own.ptr<uint8_t>(y);
      for (int x = 1; x <= roi.width; ++x) {
        if (o[x] != 0) continue;
        const int area = fillRegion(own, cv::Point(x, y), 0, kHole, false, stack);
        hole_area += area;
        hole_areas.push_back(area);
      }
    }
    const double min_hole =
        std::max(static_cast<double>(options.min_hole_area_px),
                 options.min_hole_share * static_cast<double>(b.area_px + hole_area));
    for (const int area : hole_areas) {
      if (area < min_hole) continue;
      ++b.holes;
      b.largest_hole_px = std::max(b.largest_hole_px, area);
    }
    // Roundness 4 pi A / P^2 of the filled outline. The pixel staircase would inflate the
    // perimeter (by about 5% on a circle): measure it on a polygon fitted within one pixel, and
    // add the half pixel between the pixel-centre contour and the region's true edge (2 pi 0.5).
    // The outline's convex hull: a worn mark's scuffs bite notches into its edge that would
    // lengthen the perimeter (a ring scuffed on a fifth of its area: 0.44 on its outline, 0.87 on
    // its hull), and for a convex outline the hull is the outline.
    std::vector<cv::Point> hull, poly;
    cv::convexHull(outline, hull);
    cv::approxPolyDP(hull, poly, 1.0, true);
    const double perimeter = cv::arcLength(poly, true) + kPi;
    b.roundness = 4.0 * kPi * (b.area_px + hole_area) / (perimeter * perimeter);
    b.contour = std::move(outline);
    blobs.push_back(std::move(b));
  }
  return blobs;
}

}  // namespace mmh::perception
