#include "mmh/perception/landmarks.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "mmh/common/geometry.hpp"

namespace mmh::perception {

LandmarkOptions loadLandmarkOptions(const ConfigNode& node) {
  LandmarkOptions o;
  const ConfigNode band = node.child("mark_color");
  o.band.hue_min_deg = band.number("hue_min_deg", 0.0, 359.999);
  o.band.hue_max_deg = band.number("hue_max_deg", 0.0, 359.999);
  o.band.sat_min = band.number("sat_min", 0.0, 0.999);
  o.band.int_min = band.number("int_min", 0.0, 1.0);
  o.band.int_max = band.number("int_max", 0.0, 1.0);
  if (const std::string err = o.band.validate(); !err.empty()) band.fail("int_min", err);
  o.morph_kernel_px = node.integer("morph_kernel_px", 1, 15);
  o.blobs.min_area_px = node.integer("min_area_px", 1, 1000000);
  o.blobs.min_hole_area_px = node.integer("min_hole_area_px", 1, 100000);
  o.ring_roundness_min = node.number("ring_roundness_min", 0.0, 1.0);
  o.strip_aspect_min = node.number("strip_aspect_min", 1.0, 100.0);
  o.axis_offset_fraction = node.number("axis_offset_fraction", 0.01, 0.5);
  o.reject_border_blobs = node.boolean("reject_border_blobs");
  o.max_mark_area_m2 = node.number("max_mark_area_m2", 0.0, 100.0);
  return o;
}

PerceptionConfig loadPerceptionFile(const std::string& path) {
  const ConfigNode root = ConfigNode::loadFile(path);
  PerceptionConfig c;
  c.landmarks = loadLandmarkOptions(root.child("landmarks"));
  c.obstacles = loadObstacleOptions(root.child("obstacles"));
  const std::string m = root.choice("projection_model", {"exact", "paper"});
  c.projection = m == "paper" ? ProjectionModel::kPaper : ProjectionModel::kExact;
  root.finish();
  return c;
}

const char* toString(LandmarkType t) { return t == LandmarkType::kRing ? "ring" : "strip"; }

LandmarkDetector::LandmarkDetector(const LandmarkOptions& options) : options_(options) {
  kernel_ = cv::getStructuringElement(cv::MORPH_RECT,
                                      cv::Size(options_.morph_kernel_px, options_.morph_kernel_px));
}

std::vector<Landmark> LandmarkDetector::detect(const cv::Mat& bgr,
                                               const GroundProjector& projector) {
  weightedAverageFilter(bgr, filtered_);
  thresholdHsi(filtered_, options_.band, mask_);
  if (options_.morph_kernel_px > 1) {
    cv::morphologyEx(mask_, scratch_, cv::MORPH_OPEN, kernel_);
    cv::morphologyEx(scratch_, mask_, cv::MORPH_CLOSE, kernel_);
  }
  std::vector<Landmark> out;
  mark_contours_.clear();
  // A blob that is no landmark is still part of a mark (never an obstacle) when it covers no more
  // floor than a mark does; a larger one (an orange box) is an obstacle.
  const auto keepAsMark = [&](const Blob& b) {
    if (b.contour.empty()) return;
    if (!projector.pixelsToGround(b.contour, &floor_polygon_) ||
        polygonArea(floor_polygon_) > options_.max_mark_area_m2) {
      mark_contours_.push_back(b.contour);
    }
  };
  for (Blob& blob : extractBlobs(mask_, options_.blobs, labels_)) {
    const cv::Rect& r = blob.bbox;
    if (options_.reject_border_blobs &&
        (r.x <= 0 || r.y <= 0 || r.x + r.width >= bgr.cols || r.y + r.height >= bgr.rows)) {
      keepAsMark(blob);  // cut by the border: its centre would be biased
      continue;
    }
    Landmark lm;
    if (blob.holes == options_.ring_holes && blob.roundness >= options_.ring_roundness_min) {
      lm.type = LandmarkType::kRing;
    } else if (blob.holes == 0 && blob.aspect_ratio >= options_.strip_aspect_min) {
      lm.type = LandmarkType::kStrip;
    } else {
      keepAsMark(blob);
      continue;
    }
    // The centre on the floor: centroid of the outer contour projected onto the floor. Projecting
    // the image CoG instead is biased towards the near end by perspective.
    if (blob.contour.empty() || !projector.pixelsToGround(blob.contour, &floor_polygon_)) continue;
    lm.p_BK = polygonCentroid(floor_polygon_);
    if (lm.type == LandmarkType::kRing) {
      lm.outer_radius_m = std::sqrt(polygonArea(floor_polygon_) / kPi);
    }
    if (lm.type == LandmarkType::kStrip) {
      // §III.B: the CoG and a point offset along the principal axis, both projected to the floor.
      const double offset = options_.axis_offset_fraction * blob.major_length_px;
      const cv::Point2d p0 = blob.cog_px;
      const cv::Point2d p1 =
          p0 + offset * cv::Point2d(std::cos(blob.axis_angle_rad), std::sin(blob.axis_angle_rad));
      const auto q0 = projector.pixelToGround(p0);
      const auto q1 = projector.pixelToGround(p1);
      if (!q0 || !q1) continue;
      const Eigen::Vector2d d = *q1 - *q0;
      double a = std::atan2(d.y(), d.x());
      if (a > 0.5 * kPi) a -= kPi;
      if (a <= -0.5 * kPi) a += kPi;
      lm.orientation_B_rad = a;
    }
    lm.blob = std::move(blob);
    out.push_back(std::move(lm));
  }
  return out;
}

const cv::Mat& LandmarkDetector::markMask(int margin_px) {
  // Every mark-coloured pixel but those of the large blobs, grown by the margin.
  mask_.copyTo(scratch_);
  if (!mark_contours_.empty()) {
    cv::drawContours(scratch_, mark_contours_, -1, cv::Scalar(0), cv::FILLED);
  }
  if (margin_px > 0) {
    const cv::Mat k =
        cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * margin_px + 1, 2 * margin_px + 1));
    cv::dilate(scratch_, marks_, k);
  } else {
    scratch_.copyTo(marks_);
  }
  return marks_;
}

cv::Mat annotate(const cv::Mat& bgr, const std::vector<Landmark>& landmarks) {
  cv::Mat out = bgr.clone();
  for (const Landmark& lm : landmarks) {
    const cv::Scalar colour =
        lm.type == LandmarkType::kRing ? cv::Scalar(255, 0, 255) : cv::Scalar(255, 255, 0);
    std::vector<std::vector<cv::Point>> c{lm.blob.contour};
    cv::polylines(out, c, true, colour, 2);
    const cv::Point2d cog = lm.blob.cog_px;
    cv::circle(out, cog, 4, cv::Scalar(0, 0, 255), cv::FILLED);
    if (lm.type == LandmarkType::kStrip) {
      const double l = 0.5 * lm.blob.major_length_px;
      const cv::Point2d d(std::cos(lm.blob.axis_angle_rad), std::sin(lm.blob.axis_angle_rad));
      cv::line(out, cog - l * d, cog + l * d, cv::Scalar(0, 0, 255), 1);
    }
    char text[96];
    std::snprintf(text, sizeof(text), "%s (%.2f, %.2f) m", toString(lm.type), lm.p_BK.x(),
                  lm.p_BK.y());
    cv::putText(out, text, cog + cv::Point2d(8, -8), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  return out;
}

}  // namespace mmh::perception
