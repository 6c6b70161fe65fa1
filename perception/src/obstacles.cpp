#include "mmh/perception/obstacles.hpp"

#include <algorithm>
#include <cmath>

#include "mmh/common/simd.hpp"
#include "mmh/perception/pixel_classes.hpp"

namespace mmh::perception {

cv::Rect ReferenceArea::rect(cv::Size image) const {
  const int u0 = static_cast<int>(std::floor(u_min * image.width));
  const int u1 = static_cast<int>(std::ceil(u_max * image.width));
  const int v0 = static_cast<int>(std::floor(v_min * image.height));
  const int v1 = static_cast<int>(std::ceil(v_max * image.height));
  return cv::Rect(u0, v0, std::max(0, u1 - u0), std::max(0, v1 - v0)) &
         cv::Rect(0, 0, image.width, image.height);
}

cv::Rect ReferenceArea::core(cv::Size image) const {
  const cv::Rect r = rect(image);
  const int u0 = static_cast<int>(std::floor(core_u_min * image.width));
  const int u1 = static_cast<int>(std::ceil(core_u_max * image.width));
  return cv::Rect(u0, r.y, std::max(0, u1 - u0), r.height) & r;
}

ObstacleOptions loadObstacleOptions(const ConfigNode& node) {
  ObstacleOptions o;
  o.floor = loadFloorModelOptions(node.child("floor_model"));
  if (const std::string e = o.floor.validate(); !e.empty()) node.fail("floor_model", e);
  const ConfigNode ref = node.child("reference_area");
  const std::vector<double> u = ref.numbers("u", 2, 0.0, 1.0);
  const std::vector<double> v = ref.numbers("v", 2, 0.0, 1.0);
  if (u[0] >= u[1]) ref.fail("u", "needs [min, max] with min < max (fractions of the width)");
  if (v[0] >= v[1]) ref.fail("v", "needs [min, max] with min < max (fractions of the height)");
  const std::vector<double> cu = ref.numbers("core_u", 2, 0.0, 1.0);
  if (cu[0] >= cu[1] || cu[0] < u[0] || cu[1] > u[1]) {
    ref.fail("core_u", "needs [min, max] with min < max inside u");
  }
  o.reference = {u[0], u[1], v[0], v[1], cu[0], cu[1]};
  o.reference_step_px = node.integer("reference_step_px", 1, 64);
  o.min_reference_px = node.integer("min_reference_px", 1, 10000000);
  o.adapt_every_frames = node.integer("adapt_every_frames", 0, 100000);
  o.relearn_below = node.number("relearn_below", 0.0, 1.0);
  o.adapt_below = node.number("adapt_below", 0.0, 1.0);
  o.adapt_gain_change = node.number("adapt_gain_change", 0.0, 1.0);
  o.min_run_px = node.integer("min_run_px", 1, 1000);
  o.mark_margin_px = node.integer("mark_margin_px", 0, 50);
  o.max_range_m = node.number("max_range_m", 0.1, 100.0);
  o.silhouette_angle_deg = node.number("silhouette_angle_deg", 0.0, 89.0);
  return o;
}

ObstacleDetector::ObstacleDetector(const ObstacleOptions& options)
    : options_(options), model_(options.floor) {}

int ObstacleDetector::learnFloor(const cv::Mat& bgr, const cv::Mat& marks) {
  return model_.learn(bgr, options_.reference.rect(bgr.size()), marks, options_.reference_step_px,
                      options_.min_reference_px, options_.reference.core(bgr.size()));
}

namespace {

/// One row of the bottom-up scan: the row's obstacle mask from its floor bits (`floor`, nonzero =
/// floor) and marks, each column's run of obstacle pixels, and its foot where the run first
/// reaches min_run pixels (at = the row the run started in).
MMH_SIMD_CLONES void scanRow(const uint8_t* __restrict floor, uint8_t floor_bit,
                             const uint8_t* __restrict mk, int mk_step, uint8_t* __restrict out,
                             int16_t* __restrict run, int16_t* __restrict foot, int16_t at,
                             int16_t min_run, int width) {
  for (int u = 0; u < width; ++u) {
    const bool obstacle = ((floor[u] & floor_bit) | mk[u * mk_step]) == 0;
    out[u] = obstacle ? 255 : 0;
    const auto r = static_cast<int16_t>(obstacle ? run[u] + 1 : 0);
    run[u] = std::min(r, min_run);
    foot[u] = (r == min_run && foot[u] < 0) ? at : foot[u];
  }
}

}  // namespace

void ObstacleDetector::segment(const cv::Mat& bgr, const cv::Mat& marks, const cv::Mat& classes) {
  const int W = bgr.cols, H = bgr.rows;
  mask_.create(bgr.size(), CV_8UC1);
  CV_Assert(H < 32000);
  run_.assign(static_cast<std::size_t>(W), 0);
  foot_row_.assign(static_cast<std::size_t>(W), -1);
  floor_row_.resize(static_cast<std::size_t>(W));
  const uint8_t* table = model_.table();
  const auto min_run = static_cast<int16_t>(std::clamp(options_.min_run_px, 1, 32000));
  // Bottom-up, so that each column's first run of min_run obstacle pixels starts at its foot.
  static const uint8_t kNoMarks[1] = {0};
  for (int v = H - 1; v >= 0; --v) {
    const uint8_t* mk = marks.empty() ? kNoMarks : marks.ptr<uint8_t>(v);
    const int mk_step = marks.empty() ? 0 : 1;
    const uint8_t* floor = nullptr;
    uint8_t floor_bit = 1;
    if (!classes.empty()) {
      floor = classes.ptr<uint8_t>(v);
      floor_bit = kFloorPixel;
    } else {
      const uint8_t* px = bgr.ptr<uint8_t>(v);
      for (int u = 0; u < W; ++u) {
        floor_row_[static_cast<std::size_t>(u)] = table[FloorModel::cellOf(px + 3 * u)];
      }
      floor = floor_row_.data();
    }
    scanRow(floor, floor_bit, mk, mk_step, mask_.ptr<uint8_t>(v), run_.data(), foot_row_.data(),
            static_cast<int16_t>(v + min_run - 1), min_run, W);
  }
  foot_.assign(foot_row_.begin(), foot_row_.end());
}

void ObstacleDetector::maintainModel(const cv::Mat& bgr, const cv::Mat& marks) {
  const cv::Rect ref = options_.reference.rect(bgr.size());
  const cv::Rect core = options_.reference.core(bgr.size());
  // How much of the lane just ahead (surely floor) the model calls floor.
  int floor = 0, total = 0;
  double intensity = 0.0;
  for (int v = core.y; v < core.y + core.height; v += options_.reference_step_px) {
    const uint8_t* m = mask_.ptr<uint8_t>(v);
    const uint8_t* mk = marks.empty() ? nullptr : marks.ptr<uint8_t>(v);
    const cv::Vec3b* px = bgr.ptr<cv::Vec3b>(v);
    for (int u = core.x; u < core.x + core.width; u += options_.reference_step_px) {
      if (mk && mk[u]) continue;
      ++total;
      floor += m[u] == 0;
      intensity += px[u][0] + px[u][1] + px[u][2];
    }
  }
  reference_floor_share_ = total > 0 ? static_cast<double>(floor) / total : 0.0;
  intensity = total > 0 ? intensity / (3.0 * total) : 0.0;
  if (model_intensity_ <= 0.0) model_intensity_ = intensity;
  const bool relearn = total > 0 && reference_floor_share_ < options_.relearn_below;
  const bool gain_moved = total > 0 && model_intensity_ > 0.0 &&
                          std::abs(intensity / model_intensity_ - 1.0) > options_.adapt_gain_change;
  const bool drifting = total > 0 && (reference_floor_share_ < options_.adapt_below || gain_moved);
  const bool due = options_.adapt_every_frames > 0 && frames_ % options_.adapt_every_frames == 0;
  if (!relearn && !drifting && !due) return;
  // Learnt from the lane, whether the model starts again (the hall's light changed) or adapts (the
  // exposure follows the scene): only the pixels that a change of light explains, those the model
  // calls floor once the lane's change of mean intensity is taken out. The map can take the lane
  // for free while something stands in it (a person who walked in before the stopped robot, an
  // obstacle on the floor before the view): its colours keep their hue and saturation under any
  // light and are not learnt as floor (learnt, the whole floor turned obstacle for good).
  const double gain =
      model_intensity_ > 0.0 && intensity > 0.0 ? intensity / model_intensity_ : 1.0;
  const double explained = excludeUnexplained(bgr, marks, ref, core, gain);
  if (explained < options_.relearn_below) return;  // not the floor under another light
  if (relearn) {
    model_.learn(bgr, ref, exclude_, options_.reference_step_px, options_.min_reference_px, core);
  } else {
    model_.adapt(bgr, ref, exclude_, options_.reference_step_px, options_.min_reference_px, core);
  }
  model_intensity_ = intensity;
}

double ObstacleDetector::excludeUnexplained(const cv::Mat& bgr, const cv::Mat& marks,
                                            const cv::Rect& ref, const cv::Rect& core,
                                            double gain) {
  exclude_.create(bgr.size(), CV_8UC1);
  exclude_.setTo(255);
  const float inv = static_cast<float>(1.0 / gain);
  const uint8_t* table = model_.table();
  const int step = options_.reference_step_px;
  // Only the pixels the histograms sample: every step-th of the area and of its core.
  const auto sampled = [step](int x, int area_x, int core_x, bool in_core) {
    return (x - area_x) % step == 0 || (in_core && (x - core_x) % step == 0);
  };
  int floor = 0, total = 0;
  for (int v = ref.y; v < ref.y + ref.height; ++v) {
    const bool core_v = v >= core.y && v < core.y + core.height;
    if (!sampled(v, ref.y, core.y, core_v)) continue;
    const bool core_row = core_v && (v - core.y) % step == 0;
    const uint8_t* px = bgr.ptr<uint8_t>(v);
    const uint8_t* mk = marks.empty() ? nullptr : marks.ptr<uint8_t>(v);
    uint8_t* ex = exclude_.ptr<uint8_t>(v);
    for (int u = ref.x; u < ref.x + ref.width; ++u) {
      const bool core_u = u >= core.x && u < core.x + core.width;
      if (!sampled(u, ref.x, core.x, core_u) || (mk && mk[u])) continue;
      uint8_t scaled[3];
      for (int k = 0; k < 3; ++k) {
        scaled[k] = static_cast<uint8_t>(std::min(255.0f, px[3 * u + k] * inv + 0.5f));
      }
      const bool is_floor = table[FloorModel::cellOf(scaled)] != 0;
      if (is_floor) ex[u] = 0;
      if (core_row && core_u && (u - core.x) % step == 0) {
        ++total;
        floor += is_floor;
      }
    }
  }
  return total > 0 ? static_cast<double>(floor) / total : 0.0;
}

void ObstacleDetector::setSelfMask(const cv::Mat& self, uint64_t revision) {
  if (self.empty()) {
    self_.release();
    self_near_.clear();
    self_limit_.clear();
    self_revision_ = ~0ULL;
    return;
  }
  CV_Assert(self.type() == CV_8UC1);
  if (revision == self_revision_ && !self_.empty() && self.size() == self_.size()) return;
  self_ = self;
  self_revision_ = revision;
  const int W = self.cols, H = self.rows;
  self_near_.assign(static_cast<std::size_t>(W), -1);
  self_limit_.assign(static_cast<std::size_t>(W), 0);
  for (int u = 0; u < W; ++u) {
    int v = H - 1;
    while (v >= 0 && self.at<uint8_t>(v, u)) --v;  // the body at the bottom hides the near floor
    self_near_[static_cast<std::size_t>(u)] = v;
    while (v >= 0 && !self.at<uint8_t>(v, u)) --v;  // ... and above, the body hides what is beyond
    self_limit_[static_cast<std::size_t>(u)] = v + 1;
  }
}

void ObstacleDetector::rejectSilhouettes(const GroundProjector& projector) {
  const int W = static_cast<int>(foot_.size());
  silhouette_.assign(foot_.size(), -1);
  if (options_.silhouette_angle_deg <= 0.0 || W < 3) return;
  // Vertical lines in the world meet at the nadir's vanishing point V = K R_CB (0, 0, -1).
  const CameraIntrinsics& k = projector.intrinsics();
  const Eigen::Vector3d d_C = projector.X_BC().linear().transpose() * Eigen::Vector3d(0, 0, -1);
  const Eigen::Vector3d V(k.fx * d_C.x() + k.cx * d_C.z(), k.fy * d_C.y() + k.cy * d_C.z(),
                          d_C.z());
  const double sin_max = std::sin(options_.silhouette_angle_deg * 3.14159265358979323846 / 180.0);
  // +1: the outline from column u to u + du runs towards the nadir; -1: it does not; 0: unknown
  // (no outline there, or the image border).
  const auto towardsNadir = [&](int u, int du) {
    if (u + du < 0 || u + du >= W) return 0;
    const int a = foot_[static_cast<std::size_t>(u)], b = foot_[static_cast<std::size_t>(u + du)];
    if (a < 0 || b < 0) return 0;
    const Eigen::Vector2d t(du, b - a);
    const Eigen::Vector2d to_v(V.x() - u * V.z(), V.y() - a * V.z());
    if (to_v.norm() < 1e-9) return 0;
    const double cross = t.x() * to_v.y() - t.y() * to_v.x();
    return std::abs(cross) <= sin_max * t.norm() * to_v.norm() ? 1 : -1;
  };
  // Outline tangents over a few columns: over one, a slanted outline is a staircase.
  constexpr int kBaseline = 4;
  for (int u = 0; u < W; ++u) {
    if (foot_[static_cast<std::size_t>(u)] < 0) continue;
    const int left = towardsNadir(u, -kBaseline), right = towardsNadir(u, kBaseline);
    if (left >= 0 && right >= 0 && left + right > 0) {
      silhouette_[static_cast<std::size_t>(u)] = foot_[static_cast<std::size_t>(u)];
    }
  }
  for (int u = 0; u < W; ++u) {
    if (silhouette_[static_cast<std::size_t>(u)] >= 0) foot_[static_cast<std::size_t>(u)] = -1;
  }
}

void ObstacleDetector::project(const cv::Size& size, const GroundProjector& projector) {
  const int W = size.width, H = size.height;
  rejectSilhouettes(projector);
  columns_.assign(static_cast<std::size_t>(W), ColumnFoot{});
  px_.clear();
  const bool self = !self_near_.empty() && static_cast<int>(self_near_.size()) == W;
  const auto nearRow = [&](int u) {
    return self ? self_near_[static_cast<std::size_t>(u)] : H - 1;
  };
  const auto limitRow = [&](int u) { return self ? self_limit_[static_cast<std::size_t>(u)] : 0; };
  if (self) {
    // A foot or silhouette beyond the body's upper part is not seen whole: the floor is known up
    // to the body, unknown beyond.
    for (int u = 0; u < W; ++u) {
      const auto i = static_cast<std::size_t>(u);
      if (foot_[i] >= 0 && foot_[i] < limitRow(u)) foot_[i] = -1;
      if (silhouette_[i] >= 0 && silhouette_[i] < limitRow(u)) silhouette_[i] = -1;
    }
  }
  for (int u = 0; u < W; ++u) px_.emplace_back(u, std::max(nearRow(u), 0));
  for (int u = 0; u < W; ++u) {
    const int f = foot_[static_cast<std::size_t>(u)];
    const int sil = silhouette_[static_cast<std::size_t>(u)];
    px_.emplace_back(u, f >= 0 ? f : (sil >= 0 ? std::min(H - 1, sil + 1) : limitRow(u)));
  }
  projector.pixelsToGroundEach(px_, &ground_);
  const Eigen::Vector2d p_BC = projector.X_BC().translation().head<2>();
  const double R = options_.max_range_m;
  for (int u = 0; u < W; ++u) {
    ColumnFoot& c = columns_[static_cast<std::size_t>(u)];
    c.u = u;
    c.near_v = nearRow(u);
    if (c.near_v < 0) continue;  // the body hides the whole column
    const auto& near = ground_[static_cast<std::size_t>(u)];
    if (!near || (*near - p_BC).norm() > R) continue;  // the column shows no usable floor
    c.has_floor = true;
    c.p_B_near = *near;
    int f = foot_[static_cast<std::size_t>(u)];
    Eigen::Vector2d far = *near;
    if (const auto& g = ground_[static_cast<std::size_t>(W + u)]) {
      far = *g;
    } else {
      // The foot or the top pixel lies above the horizon: the floor is seen up to the highest
      // pixel below it (the projection is monotonic along a column).
      f = -1;
      int lo = limitRow(u) - 1, hi = c.near_v;  // hi projects, lo does not
      while (hi - lo > 1) {
        const int mid = (lo + hi) / 2;
        (projector.pixelToGround(cv::Point2d(u, mid)) ? hi : lo) = mid;
      }
      if (const auto top = projector.pixelToGround(cv::Point2d(u, hi))) far = *top;
    }
    if ((far - p_BC).norm() > R) {
      // Beyond the trusted range: free up to it, and the foot (too far to place) is dropped.
      f = -1;
      const Eigen::Vector2d d = far - *near, w = *near - p_BC;
      const double a = d.squaredNorm(), b = 2.0 * w.dot(d), cc = w.squaredNorm() - R * R;
      const double t =
          a > 1e-12 ? (-b + std::sqrt(std::max(0.0, b * b - 4.0 * a * cc))) / (2.0 * a) : 0.0;
      far = *near + std::clamp(t, 0.0, 1.0) * d;
    }
    c.foot_v = f;
    c.silhouette_v = f < 0 ? silhouette_[static_cast<std::size_t>(u)] : -1;
    c.p_B_far = far;
  }
}

const cv::Mat& ObstacleDetector::withSelf(const cv::Mat& marks, cv::Size size) {
  if (self_.empty() || self_.size() != size) return marks;
  if (marks.empty()) return self_;
  cv::bitwise_or(marks, self_, excluded_);
  return excluded_;
}

const std::vector<ColumnFoot>& ObstacleDetector::detect(const cv::Mat& bgr, const cv::Mat& marks,
                                                        const GroundProjector& projector,
                                                        const cv::Mat& classes,
                                                        uint64_t classes_revision) {
  CV_Assert(bgr.type() == CV_8UC3);
  CV_Assert(marks.empty() || (marks.type() == CV_8UC1 && marks.size() == bgr.size()));
  const cv::Mat& excluded = withSelf(marks, bgr.size());
  if (model_.empty()) learnFloor(bgr, excluded);
  if (model_.empty()) {
    mask_ = cv::Mat::zeros(bgr.size(), CV_8UC1);
    columns_.assign(static_cast<std::size_t>(bgr.cols), ColumnFoot{});
    for (int u = 0; u < bgr.cols; ++u) columns_[static_cast<std::size_t>(u)].u = u;
    reference_floor_share_ = 0.0;
    return columns_;
  }
  const bool use_classes = !classes.empty() && classes_revision == model_.revision();
  CV_Assert(!use_classes || (classes.type() == CV_8UC1 && classes.size() == bgr.size()));
  segment(bgr, excluded, use_classes ? classes : cv::Mat());
  project(bgr.size(), projector);
  ++frames_;
  if (lane_known_free_) maintainModel(bgr, excluded);
  return columns_;
}

}  // namespace mmh::perception
