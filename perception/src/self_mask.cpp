#include "mmh/perception/self_mask.hpp"

#include <algorithm>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "mmh/perception/pixel_classes.hpp"

namespace mmh::perception {

SelfMaskOptions loadSelfMaskOptions(const ConfigNode& node) {
  SelfMaskOptions o;
  o.enabled = node.boolean("enabled");
  o.search_margin_px = node.integer("search_margin_px", 0, 400);
  o.learn_frames = node.integer("learn_frames", 1, 1000);
  o.margin_px = node.integer("margin_px", 0, 50);
  return o;
}

namespace {

bool sameIntrinsics(const CameraIntrinsics& a, const CameraIntrinsics& b) {
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy &&
         a.cx == b.cx && a.cy == b.cy && a.distortion == b.distortion;
}

bool sameBoxes(const std::vector<BodyBox>& a, const std::vector<BodyBox>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a[i].X_CB.isApprox(b[i].X_CB, 1e-12) || a[i].size_m != b[i].size_m) return false;
  }
  return true;
}

cv::Mat grow(const cv::Mat& m, int px) {
  if (px <= 0) return m.clone();
  cv::Mat out;
  cv::dilate(m, out,
             cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * px + 1, 2 * px + 1)));
  return out;
}

}  // namespace

SelfMask::SelfMask(const SelfMaskOptions& options) : options_(options) {}

void SelfMask::setGeometry(const std::vector<BodyBox>& boxes_C, const CameraIntrinsics& k) {
  if (has_geometry_ && sameIntrinsics(k, k_) && sameBoxes(boxes_C, boxes_)) return;
  if (learnt_) {
    learnt_cache_.push_back({boxes_, k_, learnt_mask_, touching_});
    if (learnt_cache_.size() > 8) learnt_cache_.erase(learnt_cache_.begin());
  }
  boxes_ = boxes_C;
  k_ = k;
  has_geometry_ = true;
  frames_ = 0;
  learnt_ = false;
  nominal_.release();
  search_.release();
  evidence_.release();
  learnt_mask_.release();
  touching_.release();
  ++revision_;
  if (!options_.enabled || boxes_.empty()) return;
  // Back at a geometry learnt before (the zoom or the opening returned): its mask as learnt.
  for (auto it = learnt_cache_.begin(); it != learnt_cache_.end(); ++it) {
    if (!sameIntrinsics(k, it->k) || !sameBoxes(boxes_C, it->boxes)) continue;
    learnt_mask_ = it->mask;
    touching_ = it->touching;
    frames_ = options_.learn_frames;
    learnt_ = true;
    learnt_cache_.erase(it);
    return;
  }
  // Each box's outline: the convex hull of points along its edges (a box in front of the lens
  // projects to a convex polygon; along the edges, so that the lens' distortion bends it).
  const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  const std::vector<double> dist(k.distortion.begin(), k.distortion.end());
  nominal_ = cv::Mat::zeros(k.height, k.width, CV_8UC1);
  constexpr int kSteps = 8;
  for (const BodyBox& b : boxes_) {
    std::vector<cv::Point3d> p_C;
    for (int axis = 0; axis < 3; ++axis) {
      for (int c = 0; c < 4; ++c) {
        for (int s = 0; s <= kSteps; ++s) {
          Eigen::Vector3d f;
          const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
          f[axis] = static_cast<double>(s) / kSteps;
          f[a1] = (c & 1) ? 1.0 : 0.0;
          f[a2] = (c & 2) ? 1.0 : 0.0;
          const Eigen::Vector3d p_B((f.x() - 0.5) * b.size_m.x(), (f.y() - 0.5) * b.size_m.y(),
                                    f.z() * b.size_m.z());
          const Eigen::Vector3d p = b.X_CB * p_B;
          if (p.z() > 1e-3) p_C.emplace_back(p.x(), p.y(), p.z());
        }
      }
    }
    if (p_C.size() < 3) continue;
    std::vector<cv::Point2d> uv;
    cv::projectPoints(p_C, cv::Vec3d::all(0), cv::Vec3d::all(0), K, dist, uv);
    std::vector<cv::Point> pts;
    for (const cv::Point2d& q : uv) {
      // Far outside the image the polygon is clipped anyway; keep the integers sane.
      pts.emplace_back(static_cast<int>(std::lround(std::clamp(q.x, -1e4, 1e4))),
                       static_cast<int>(std::lround(std::clamp(q.y, -1e4, 1e4))));
    }
    std::vector<cv::Point> hull;
    cv::convexHull(pts, hull);
    cv::fillConvexPoly(nominal_, hull, cv::Scalar(255));
  }
  if (cv::countNonZero(nominal_) == 0) {
    nominal_.release();  // the body is out of view
    return;
  }
  search_ = grow(nominal_, options_.search_margin_px);
  evidence_ = search_.clone();
  touching_ = grow(search_, 2);
}

void SelfMask::learn(const cv::Mat& bgr, const FloorModel& floor, const cv::Mat& classes) {
  if (search_.empty() || learnt_ || floor.empty()) return;
  CV_Assert(bgr.type() == CV_8UC3 && bgr.size() == search_.size());
  CV_Assert(classes.empty() || (classes.type() == CV_8UC1 && classes.size() == bgr.size()));
  const uint8_t* table = floor.table();
  not_floor_.create(bgr.size(), CV_8UC1);
  for (int v = 0; v < bgr.rows; ++v) {
    const uint8_t* px = bgr.ptr<uint8_t>(v);
    const uint8_t* c = classes.empty() ? nullptr : classes.ptr<uint8_t>(v);
    uint8_t* o = not_floor_.ptr<uint8_t>(v);
    for (int u = 0; u < bgr.cols; ++u) {
      const bool mark = c && (c[u] & kMarkPixel);
      o[u] = (table[FloorModel::cellOf(px + 3 * u)] == 0 && !mark) ? 255 : 0;
    }
  }
  learn(not_floor_);
}

void SelfMask::learn(const cv::Mat& not_floor) {
  if (search_.empty() || learnt_) return;
  CV_Assert(not_floor.type() == CV_8UC1 && not_floor.size() == search_.size());
  cv::Mat hit;
  cv::compare(not_floor, 0, hit, cv::CMP_NE);
  cv::bitwise_and(evidence_, hit, evidence_);
  ++frames_;
  // What stayed no floor from every place so far: the body, and only the regions that meet its
  // nominal outline (a thing that happened to stay in view elsewhere in the search region is
  // not it), opened first (a mark's edge followed along a line stays in place too, but thin).
  // One frame already gives the body and whatever is beside it; each further one takes off what
  // moved.
  cv::morphologyEx(evidence_, opened_, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)));
  const int n = cv::connectedComponents(opened_, labels_, 8, CV_32S);
  std::vector<uint8_t> keep(static_cast<std::size_t>(n), 0);
  for (int v = 0; v < labels_.rows; ++v) {
    const int* l = labels_.ptr<int>(v);
    const uint8_t* nom = nominal_.ptr<uint8_t>(v);
    for (int u = 0; u < labels_.cols; ++u) {
      if (l[u] > 0 && nom[u]) keep[static_cast<std::size_t>(l[u])] = 1;
    }
  }
  cv::Mat body = cv::Mat::zeros(evidence_.size(), CV_8UC1);
  for (int v = 0; v < labels_.rows; ++v) {
    const int* l = labels_.ptr<int>(v);
    uint8_t* o = body.ptr<uint8_t>(v);
    for (int u = 0; u < labels_.cols; ++u) o[u] = keep[static_cast<std::size_t>(l[u])] ? 255 : 0;
  }
  learnt_mask_ = grow(body, options_.margin_px);
  touching_ = grow(learnt_mask_, 2);
  learnt_ = frames_ >= options_.learn_frames;
  ++revision_;
}

}  // namespace mmh::perception
