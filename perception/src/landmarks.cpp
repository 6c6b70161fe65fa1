#include "mmh/perception/landmarks.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "mmh/common/geometry.hpp"

namespace mmh::perception {

LandmarkOptions loadLandmarkOptions(const ConfigNode& node) {
  LandmarkOptions o;
  o.band = loadHsiBand(node.child("mark_color"));
  o.weighted_average = node.boolean("weighted_average");
  o.morph_kernel_px = node.integer("morph_kernel_px", 1, 15);
  if (o.morph_kernel_px % 2 == 0) {
    node.fail("morph_kernel_px", "must be odd (a square about its centre pixel)");
  }
  o.blobs.min_area_px = node.integer("min_area_px", 1, 1000000);
  o.blobs.min_hole_area_px = node.integer("min_hole_area_px", 1, 100000);
  o.blobs.min_hole_share = node.number("min_hole_share", 0.0, 0.5);
  o.ring_roundness_min = node.number("ring_roundness_min", 0.0, 1.0);
  o.strip_aspect_min = node.number("strip_aspect_min", 1.0, 100.0);
  o.axis_offset_fraction = node.number("axis_offset_fraction", 0.01, 0.5);
  o.reject_border_blobs = node.boolean("reject_border_blobs");
  o.max_mark_area_m2 = node.number("max_mark_area_m2", 0.0, 100.0);
  const ConfigNode v = node.child("validation");
  o.validation.enabled = v.boolean("enabled");
  o.validation.strip_length_tolerance = v.number("strip_length_tolerance", 0.0, 10.0);
  o.validation.strip_width_tolerance = v.number("strip_width_tolerance", 0.0, 10.0);
  o.validation.ring_radius_tolerance_m = v.number("ring_radius_tolerance_m", 0.0, 1.0);
  o.validation.ring_inner_ratio_tolerance = v.number("ring_inner_ratio_tolerance", 0.0, 1.0);
  o.validation.max_range_m = v.number("max_range_m", 0.1, 100.0);
  o.validation.surround_intensity_sigma_max = v.number("surround_intensity_sigma_max", 0.0, 1.0);
  o.validation.surround_chroma_sigma_max = v.number("surround_chroma_sigma_max", 0.0, 1.0);
  return o;
}

PerceptionConfig loadPerceptionFile(const std::string& path) {
  const ConfigNode root = ConfigNode::loadFile(path);
  PerceptionConfig c;
  c.landmarks = loadLandmarkOptions(root.child("landmarks"));
  c.obstacles = loadObstacleOptions(root.child("obstacles"));
  if (root.has("self_mask")) c.self_mask = loadSelfMaskOptions(root.child("self_mask"));
  const std::string m = root.choice("projection_model", {"exact", "paper"});
  c.projection = m == "paper" ? ProjectionModel::kPaper : ProjectionModel::kExact;
  root.finish();
  return c;
}

const char* toString(LandmarkType t) { return t == LandmarkType::kRing ? "ring" : "strip"; }

namespace {
/// A strip's axis direction as an angle in (-pi/2, pi/2] (a strip has no front).
double axisAngle(const Eigen::Vector2d& d) {
  double a = std::atan2(d.y(), d.x());
  if (a > 0.5 * kPi) a -= kPi;
  if (a <= -0.5 * kPi) a += kPi;
  return a;
}
}  // namespace

std::optional<FloorCircle> LandmarkDetector::fitVisibleCircle(const std::vector<cv::Point>& contour,
                                                              const GroundProjector& projector) {
  // The outline's points away from the fingers and the image border, on the floor.
  visible_px_.clear();
  const int W = self_touching_.cols, H = self_touching_.rows;
  for (const cv::Point& p : contour) {
    if (p.x <= 1 || p.y <= 1 || p.x >= W - 2 || p.y >= H - 2) continue;
    if (self_touching_.at<uint8_t>(p)) continue;
    visible_px_.push_back(p);
  }
  if (visible_px_.size() < 20 || !projector.pixelsToGround(visible_px_, &visible_floor_)) {
    return std::nullopt;
  }
  // Kasa's algebraic fit: x^2 + y^2 + D x + E y + F = 0, least squares.
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const Eigen::Vector2d& q : visible_floor_) {
    const Eigen::Vector3d row(q.x(), q.y(), 1.0);
    A += row * row.transpose();
    b -= row * q.squaredNorm();
  }
  const Eigen::Vector3d x = A.ldlt().solve(b);
  FloorCircle c;
  c.centre = -0.5 * x.head<2>();
  const double r2 = c.centre.squaredNorm() - x.z();
  if (!(r2 > 0.0)) return std::nullopt;
  c.radius_m = std::sqrt(r2);
  // Round (the outline within 5% of the radius of the circle, rms) and seen round half of it.
  double ss = 0.0;
  constexpr int kBins = 36;
  std::array<bool, kBins> seen{};
  for (const Eigen::Vector2d& q : visible_floor_) {
    const Eigen::Vector2d d = q - c.centre;
    const double e = d.norm() - c.radius_m;
    ss += e * e;
    const double a = std::atan2(d.y(), d.x()) + kPi;
    seen[static_cast<std::size_t>(std::min(kBins - 1, static_cast<int>(a / (2.0 * kPi) * kBins)))] =
        true;
  }
  const double rms = std::sqrt(ss / static_cast<double>(visible_floor_.size()));
  const auto bins = std::count(seen.begin(), seen.end(), true);
  if (rms > 0.05 * c.radius_m || bins < kBins / 2) return std::nullopt;
  return c;
}

std::optional<LandmarkDetector::CutRing> LandmarkDetector::fitCutRing(
    const Blob& blob, const GroundProjector& projector) {
  // The outline's part on its convex hull: with the hole cut open, the outline runs round the
  // hole's edge as well, inside the hull.
  cv::convexHull(blob.contour, hull_);
  on_hull_.clear();
  for (const cv::Point& p : blob.contour) {
    const double d = cv::pointPolygonTest(
        hull_, cv::Point2f(static_cast<float>(p.x), static_cast<float>(p.y)), true);
    if (d < 1.5) on_hull_.push_back(p);
  }
  const auto outer = fitVisibleCircle(on_hull_, projector);
  if (!outer) return std::nullopt;
  // The hole's outline: the fingers may cut into it too, so it is the hole of the mark and the
  // fingers together, measured the same way on its visible part.
  const cv::Mat& marks = seg_.mask();
  const cv::Rect roi =
      (blob.bbox + cv::Size(8, 8) - cv::Point(4, 4)) & cv::Rect(0, 0, marks.cols, marks.rows);
  cv::bitwise_or(marks(roi), self_touching_(roi), cut_local_);
  hole_contours_.clear();
  hierarchy_.clear();
  cv::findContours(cut_local_, hole_contours_, hierarchy_, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE,
                   roi.tl());
  const std::vector<cv::Point>* hole = nullptr;
  double hole_area = 0.0;
  for (std::size_t i = 0; i < hole_contours_.size(); ++i) {
    if (hierarchy_[i][3] < 0) continue;  // an outer outline, not a hole
    const double a = cv::contourArea(hole_contours_[i]);
    if (a > hole_area) hole_area = a, hole = &hole_contours_[i];
  }
  if (!hole) return std::nullopt;
  const auto inner = fitVisibleCircle(*hole, projector);
  if (!inner || inner->radius_m >= outer->radius_m ||
      (inner->centre - outer->centre).norm() > 0.25 * outer->radius_m) {
    return std::nullopt;
  }
  return CutRing{outer->centre, outer->radius_m, inner->radius_m};
}

std::optional<LandmarkDetector::CutStrip> LandmarkDetector::fitCutStrip(
    const Blob& blob, const GroundProjector& projector) {
  if (blob.holes != 0) return std::nullopt;
  const double L = options_.geometry.strip_length_m, W = options_.geometry.strip_width_m;
  // The outline's points on the floor: those away from the fingers and the border (the strip's
  // own edges) and those next to the fingers (where it is cut).
  visible_px_.clear();
  cut_px_.clear();
  const int cols = self_touching_.cols, rows = self_touching_.rows;
  for (const cv::Point& p : blob.contour) {
    if (p.x <= 1 || p.y <= 1 || p.x >= cols - 2 || p.y >= rows - 2) return std::nullopt;
    (self_touching_.at<uint8_t>(p) ? cut_px_ : visible_px_).push_back(p);
  }
  if (visible_px_.size() < 20 || cut_px_.empty() ||
      !projector.pixelsToGround(visible_px_, &visible_floor_) ||
      !projector.pixelsToGround(cut_px_, &cut_floor_)) {
    return std::nullopt;
  }
  // The axis first from the visible outline's principal direction, then from the two long edges
  // (one direction, two offsets, least squares), away from the ends.
  Eigen::Vector2d c0 = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& q : visible_floor_) c0 += q;
  c0 /= static_cast<double>(visible_floor_.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector2d& q : visible_floor_) cov += (q - c0) * (q - c0).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  Eigen::Vector2d u = eig.eigenvectors().col(1);
  double width = 0.0, t_min = 0.0, t_max = 0.0;
  for (int pass = 0; pass < 3; ++pass) {
    const Eigen::Vector2d n(-u.y(), u.x());
    t_min = std::numeric_limits<double>::infinity();
    t_max = -t_min;
    for (const Eigen::Vector2d& q : visible_floor_) {
      const double t = (q - c0).dot(u);
      t_min = std::min(t_min, t);
      t_max = std::max(t_max, t);
    }
    // s = a_side + b t on each long edge: normal equations in (a+, a-, b).
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    int counts[2] = {0, 0};
    double spans[2][2] = {{1e9, -1e9}, {1e9, -1e9}};
    for (const Eigen::Vector2d& q : visible_floor_) {
      const double t = (q - c0).dot(u), s = (q - c0).dot(n);
      if (t < t_min + 0.5 * W || t > t_max - 0.5 * W || std::abs(s) < 0.25 * W) continue;
      const int side = s > 0.0 ? 0 : 1;
      const Eigen::Vector3d row(side == 0 ? 1.0 : 0.0, side == 1 ? 1.0 : 0.0, t);
      A += row * row.transpose();
      rhs += row * (q - c0).dot(n);
      ++counts[side];
      spans[side][0] = std::min(spans[side][0], t);
      spans[side][1] = std::max(spans[side][1], t);
    }
    // Each long edge seen along a third of the strip at least.
    for (int side = 0; side < 2; ++side) {
      if (counts[side] < 5 || spans[side][1] - spans[side][0] < L / 3.0) return std::nullopt;
    }
    const Eigen::Vector3d x = A.ldlt().solve(rhs);
    width = x(0) - x(1);
    u = (u + x(2) * n).normalized();
    c0 += 0.5 * (x(0) + x(1)) * n;  // the centreline through c0 from here on
  }
  // Which end is cut: the side of the visible part's middle where the cut lies.
  const double t_mid = 0.5 * (t_min + t_max);
  int cut_far = 0, cut_near = 0;
  for (const Eigen::Vector2d& q : cut_floor_) ((q - c0).dot(u) > t_mid ? cut_far : cut_near)++;
  const int cut_total = cut_far + cut_near;
  if (std::max(cut_far, cut_near) < 0.9 * cut_total) return std::nullopt;  // both ends cut
  const double sign = cut_far > cut_near ? 1.0 : -1.0;                     // towards the cut end
  // The end shown: the middle of its edge (away from the long edges' corners).
  const Eigen::Vector2d n(-u.y(), u.x());
  const double t_end_raw = sign > 0.0 ? t_min : t_max;
  double sum = 0.0;
  int count = 0;
  for (const Eigen::Vector2d& q : visible_floor_) {
    const double t = (q - c0).dot(u), s = (q - c0).dot(n);
    if (std::abs(s) < 0.3 * W && std::abs(t - t_end_raw) < 0.25 * W) sum += t, ++count;
  }
  if (count < 2) return std::nullopt;
  // The outline runs through the edge pixels' centres, inside the edge by about half of what
  // the measured width falls short of the strip's.
  const double inset = std::clamp(0.5 * (W - width), 0.0, 0.25 * W);
  const double t_end = sum / count - sign * inset;
  CutStrip out;
  out.visible_length_m = t_max - t_min + 2.0 * inset;
  out.width_m = width + 2.0 * inset;
  out.centre = c0 + (t_end + sign * 0.5 * L) * u;
  out.axis_rad = axisAngle(u);
  return out;
}

LandmarkDetector::LandmarkDetector(const LandmarkOptions& options)
    : options_(options), seg_(options.band, options.morph_kernel_px, options.weighted_average) {}

std::vector<Landmark> LandmarkDetector::detect(const cv::Mat& bgr, const GroundProjector& projector,
                                               const FloorModel* floor) {
  const cv::Mat& mask = seg_.segment(bgr, floor);
  std::vector<Landmark> out;
  mark_contours_.clear();
  rejected_.clear();
  const MarkGeometry& g = options_.geometry;
  const MarkValidation& val = options_.validation;
  const Eigen::Vector2d p_BC = projector.X_BC().translation().head<2>();
  // A rejected blob is still part of a mark (never an obstacle) when it covers no more floor than
  // a mark does; a larger one (an orange box) is an obstacle.
  const auto reject = [&](Blob& b, const char* reason, bool on_floor, RejectedCandidate c) {
    const bool projected = on_floor || projector.pixelsToGround(b.contour, &floor_polygon_);
    if (b.contour.empty() || !projected ||
        polygonArea(floor_polygon_) > options_.max_mark_area_m2) {
      mark_contours_.push_back(b.contour);
    }
    c.reason = reason;
    c.on_floor = projected;
    c.blob = std::move(b);
    rejected_.push_back(std::move(c));
  };
  for (Blob& blob : extractBlobs(mask, options_.blobs, labels_)) {
    const cv::Rect& r = blob.bbox;
    if (options_.reject_border_blobs &&
        (r.x <= 0 || r.y <= 0 || r.x + r.width >= bgr.cols || r.y + r.height >= bgr.rows)) {
      reject(blob, "border", false, {});  // its centre would be biased
      continue;
    }
    // Cut by the fingers: a ring is measured by circles fitted on the floor to its outline's and
    // its hole's visible parts, a strip cut at one end from its long edges and the end it shows.
    std::optional<CutRing> cut;
    std::optional<CutStrip> cut_strip;
    if (!self_touching_.empty() && self_touching_.size() == bgr.size() &&
        std::any_of(blob.contour.begin(), blob.contour.end(),
                    [&](const cv::Point& p) { return self_touching_.at<uint8_t>(p) != 0; })) {
      cut = fitCutRing(blob, projector);
      if (!cut) cut_strip = fitCutStrip(blob, projector);
      if (!cut && !cut_strip) {
        reject(blob, "self", false, {});
        continue;
      }
    }
    Landmark lm;
    if (cut_strip) {
      lm.type = LandmarkType::kStrip;
    } else if (cut || (blob.holes == options_.ring_holes &&
                       blob.roundness >= options_.ring_roundness_min)) {
      lm.type = LandmarkType::kRing;
    } else if (blob.holes == 0 && blob.aspect_ratio >= options_.strip_aspect_min) {
      lm.type = LandmarkType::kStrip;
    } else {
      reject(blob, "shape", false, {});
      continue;
    }
    // The centre on the floor: centroid of the outer contour projected onto the floor. Projecting
    // the image CoG instead is biased towards the near end by perspective.
    if (blob.contour.empty() || !projector.pixelsToGround(blob.contour, &floor_polygon_)) {
      reject(blob, "horizon", false, {});
      continue;
    }
    RejectedCandidate measured;
    lm.p_BK = cut ? cut->centre : cut_strip ? cut_strip->centre : polygonCentroid(floor_polygon_);
    measured.p_BK = lm.p_BK;
    if (val.enabled && (lm.p_BK - p_BC).norm() > val.max_range_m) {
      reject(blob, "range", true, measured);
      continue;
    }
    // The size on the floor must be a mark's.
    if (lm.type == LandmarkType::kRing) {
      lm.outer_radius_m = cut ? cut->outer_radius_m : std::sqrt(polygonArea(floor_polygon_) / kPi);
      // The hole's share of the outline's area is kept by the projection (locally affine); the
      // ring's one hole, not a worn ring's scuffs (a cut ring: its fitted circles).
      const double outline_px = cv::contourArea(blob.contour);
      const double hole = outline_px > 0 ? std::min(1.0, blob.largest_hole_px / outline_px) : 0.0;
      lm.inner_radius_m = cut ? cut->inner_radius_m : lm.outer_radius_m * std::sqrt(hole);
      measured.outer_radius_m = lm.outer_radius_m;
      measured.inner_radius_m = lm.inner_radius_m;
      double code_error = 1e9;
      for (const double code : g.ring_outer_radii_m) {
        code_error = std::min(code_error, std::abs(lm.outer_radius_m - code));
      }
      const double ratio = lm.outer_radius_m > 0 ? lm.inner_radius_m / lm.outer_radius_m : 0.0;
      if (val.enabled && (code_error > val.ring_radius_tolerance_m ||
                          std::abs(ratio - g.ring_inner_ratio) > val.ring_inner_ratio_tolerance)) {
        reject(blob, "size", true, measured);
        continue;
      }
    } else {
      // A cut strip: its visible length, at least 40% of a strip's and no more than one.
      const Eigen::Vector2d lw =
          cut_strip ? Eigen::Vector2d(cut_strip->visible_length_m, cut_strip->width_m)
                    : polygonLengthWidth(floor_polygon_);
      lm.length_m = lw.x();
      lm.width_m = lw.y();
      measured.length_m = lm.length_m;
      measured.width_m = lm.width_m;
      const double length_error = lm.length_m / g.strip_length_m - 1.0;
      const bool length_ok =
          cut_strip ? length_error >= -0.6 && length_error <= val.strip_length_tolerance
                    : std::abs(length_error) <= val.strip_length_tolerance;
      if (val.enabled && (!length_ok || std::abs(lm.width_m / g.strip_width_m - 1.0) >
                                            val.strip_width_tolerance)) {
        reject(blob, "size", true, measured);
        continue;
      }
    }
    const Eigen::Vector2d sur = val.enabled ? surround(blob) : Eigen::Vector2d::Zero();
    measured.surround_intensity_sigma = sur.x();
    measured.surround_chroma_sigma = sur.y();
    if (sur.x() > val.surround_intensity_sigma_max || sur.y() > val.surround_chroma_sigma_max) {
      reject(blob, "surround", true, measured);
      continue;
    }
    if (cut_strip) {
      lm.orientation_B_rad = cut_strip->axis_rad;
    } else if (lm.type == LandmarkType::kStrip) {
      // §III.B: the CoG and a point offset along the principal axis, both projected to the floor.
      const double offset = options_.axis_offset_fraction * blob.major_length_px;
      const cv::Point2d p0 = blob.cog_px;
      const cv::Point2d p1 =
          p0 + offset * cv::Point2d(std::cos(blob.axis_angle_rad), std::sin(blob.axis_angle_rad));
      const auto q0 = projector.pixelToGround(p0);
      const auto q1 = projector.pixelToGround(p1);
      if (!q0 || !q1) {
        reject(blob, "horizon", true, measured);
        continue;
      }
      lm.orientation_B_rad = axisAngle(*q1 - *q0);
    }
    lm.blob = std::move(blob);
    out.push_back(std::move(lm));
  }
  return out;
}

Eigen::Vector2d LandmarkDetector::surround(const Blob& blob) {
  constexpr int kIn = 2, kOut = 5;  // the band: 2 to 5 px outside the outline
  const cv::Mat& filtered = seg_.filtered();
  const cv::Rect image(0, 0, filtered.cols, filtered.rows);
  const cv::Rect roi = (blob.bbox + cv::Size(2 * kOut, 2 * kOut) - cv::Point(kOut, kOut)) & image;
  blob_mask_ = cv::Mat::zeros(roi.size(), CV_8UC1);
  std::vector<std::vector<cv::Point>> c{blob.contour};
  cv::drawContours(blob_mask_, c, 0, cv::Scalar(255), cv::FILLED, cv::LINE_8, cv::noArray(), 0,
                   -roi.tl());
  dilateSquare(blob_mask_, 2 * kIn + 1, band_inner_);
  dilateSquare(band_inner_, 2 * (kOut - kIn) + 1, band_outer_);
  // Intensity per angular sector about the centroid, its measure the third largest over the
  // sectors, so that a shadow's edge across the mark (which splits two sectors) does not count;
  // chromaticity over the whole band, since a shadow keeps it.
  constexpr int kSectors = 8;
  struct Acc {
    double n = 0, si = 0, sii = 0, sr = 0, srr = 0, sg = 0, sgg = 0;
  };
  std::array<Acc, kSectors> acc{};
  const double cx = blob.cog_px.x - roi.x, cy = blob.cog_px.y - roi.y;
  for (int y = 0; y < roi.height; ++y) {
    const uint8_t* in = band_inner_.ptr<uint8_t>(y);
    const uint8_t* out = band_outer_.ptr<uint8_t>(y);
    const uint8_t* px = filtered.ptr<uint8_t>(roi.y + y) + 3 * roi.x;
    const uint8_t* self = self_touching_.size() == filtered.size()
                              ? self_touching_.ptr<uint8_t>(roi.y + y) + roi.x
                              : nullptr;
    for (int x = 0; x < roi.width; ++x) {
      if (!out[x] || in[x] || (self && self[x])) continue;  // the fingers are not around the mark
      const double b = px[3 * x], g = px[3 * x + 1], r = px[3 * x + 2];
      const double sum = std::max(1.0, r + g + b);
      const double i = (r + g + b) / 765.0, cr = r / sum, cg = g / sum;
      // The octant of (dx, dy), without trigonometry.
      const double dx = x - cx, dy = y - cy;
      const int octant =
          (dy < 0 ? 4 : 0) + (dx < 0 ? 2 : 0) + (std::abs(dx) < std::abs(dy) ? 1 : 0);
      Acc& a = acc[static_cast<std::size_t>(octant)];
      a.n += 1;
      a.si += i;
      a.sii += i * i;
      a.sr += cr;
      a.srr += cr * cr;
      a.sg += cg;
      a.sgg += cg * cg;
    }
  }
  std::vector<double> si;
  Acc all;
  const auto sd = [](double n, double s1, double s2) {
    return std::sqrt(std::max(0.0, s2 / n - (s1 / n) * (s1 / n)));
  };
  for (const Acc& a : acc) {
    all.n += a.n;
    all.sr += a.sr;
    all.srr += a.srr;
    all.sg += a.sg;
    all.sgg += a.sgg;
    if (a.n >= 4) si.push_back(sd(a.n, a.si, a.sii));
  }
  if (si.empty()) return {0.0, 0.0};
  const double chroma = std::hypot(sd(all.n, all.sr, all.srr), sd(all.n, all.sg, all.sgg));
  const auto thirdLargest = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() >= 3 ? v.size() - 3 : 0];
  };
  return {thirdLargest(si), chroma};
}

const cv::Mat& LandmarkDetector::markMask(int margin_px) {
  // Every mark-coloured pixel but those of the large blobs, grown by the margin: the mask's,
  // and the band's before the opening (the slivers it takes off a worn mark between its scuffs
  // are the mark's, not an obstacle's).
  orBits(seg_.bits(), seg_.rawBits(), mark_bits_);
  if (!mark_contours_.empty()) {
    unpackBits(mark_bits_, scratch_);
    cv::drawContours(scratch_, mark_contours_, -1, cv::Scalar(0), cv::FILLED);
    packNonzero(scratch_, mark_bits_);
  }
  if (margin_px > 0) {
    dilateBits(mark_bits_, 2 * margin_px + 1, grown_bits_);
    return marks_.unpack(grown_bits_);
  }
  return marks_.unpack(mark_bits_);
}

cv::Mat annotate(const cv::Mat& bgr, const std::vector<Landmark>& landmarks,
                 const std::vector<RejectedCandidate>& rejected) {
  cv::Mat out = bgr.clone();
  for (const RejectedCandidate& c : rejected) {
    std::vector<std::vector<cv::Point>> outline{c.blob.contour};
    cv::polylines(out, outline, true, cv::Scalar(160, 160, 160), 1);
    cv::putText(out, "rejected: " + c.reason, c.blob.cog_px + cv::Point2d(6, 12),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(200, 200, 200), 1, cv::LINE_AA);
  }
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
