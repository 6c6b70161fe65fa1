// Obstacle segmentation with the HSI floor model and obstacle feet, checked against the ground
// truth of two renderers: the project's ray caster (its per-pixel surface labels) and an
// independent one written here with OpenCV's projectPoints and polygon fills.
#include "mmh/perception/obstacles.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "mmh/common/error.hpp"
#include "mmh/common/geometry.hpp"
#include "mmh/perception/landmarks.hpp"
#include "mmh/sim/renderer.hpp"
#include "scene_helpers.hpp"

namespace mmh::perception {
namespace {

using sim::FloorMark;
using sim::Solid;

// ---------------------------------------------------------------------------------------------
// Floor model

cv::Mat noisyImage(cv::Size size, const cv::Vec3b& bgr, double sigma, uint64_t seed) {
  cv::Mat img(size, CV_8UC3, cv::Scalar(bgr[0], bgr[1], bgr[2]));
  cv::Mat noise(size, CV_16SC3);
  cv::theRNG().state = seed;
  cv::randn(noise, 0, sigma);
  cv::Mat out;
  img.convertTo(out, CV_16SC3);
  out += noise;
  out.convertTo(img, CV_8UC3);
  return img;
}

TEST(FloorModel, GreyFloorIsOneAchromaticClassAtItsIntensity) {
  const cv::Mat img = noisyImage({200, 100}, {124, 128, 128}, 2.0, 7);
  FloorModel m;
  EXPECT_EQ(m.learn(img, cv::Rect(0, 0, 200, 100), cv::Mat()), 20000);
  ASSERT_EQ(m.classes().size(), 1u);
  const FloorClass& c = m.classes()[0];
  EXPECT_FALSE(c.chromatic);
  // I = (128 + 128 + 124) / 765 by hand.
  EXPECT_NEAR(c.int_mean, 380.0 / 765.0, 0.01);
  EXPECT_LT(c.sat_mean, 0.07);
  EXPECT_NEAR(c.weight, 1.0, 1e-3);
  const auto floor = [&](double r, double g, double b) {
    const uint8_t px[3] = {static_cast<uint8_t>(b), static_cast<uint8_t>(g),
                           static_cast<uint8_t>(r)};
    return m.isFloor(rgbToHsi(r, g, b)) && m.isFloorBgr(px);
  };
  EXPECT_TRUE(floor(128, 128, 124));
  EXPECT_TRUE(floor(133, 131, 127));
  EXPECT_FALSE(floor(40, 40, 45));     // dark
  EXPECT_FALSE(floor(190, 190, 192));  // light grey
  EXPECT_FALSE(floor(150, 110, 80));   // brown of the same intensity: saturation differs
  EXPECT_FALSE(floor(40, 70, 160));    // blue
}

TEST(FloorModel, ColouredFloorIsAChromaticClassAtItsHue) {
  const cv::Mat img = noisyImage({200, 100}, {80, 140, 60}, 2.0, 3);  // green epoxy, BGR
  FloorModel m;
  m.learn(img, cv::Rect(0, 0, 200, 100), cv::Mat());
  ASSERT_EQ(m.classes().size(), 1u);
  const FloorClass& c = m.classes()[0];
  EXPECT_TRUE(c.chromatic);
  const Hsi truth = rgbToHsi(60, 140, 80);
  EXPECT_NEAR(c.hue_mean_deg, truth.h_deg, 4.0);
  EXPECT_NEAR(c.sat_mean, truth.s, 0.05);
  EXPECT_NEAR(c.int_mean, truth.i, 0.01);
  EXPECT_TRUE(m.isFloor(rgbToHsi(62, 138, 82)));
  EXPECT_FALSE(m.isFloor(rgbToHsi(60, 120, 140)));  // teal: same intensity, other hue
  EXPECT_FALSE(m.isFloor(rgbToHsi(93, 93, 93)));    // grey of the same intensity: no valid hue
}

TEST(FloorModel, TwoFloorColoursAreTwoClassesAndTheMaskIsTheirUnion) {
  cv::Mat img = noisyImage({200, 100}, {100, 100, 100}, 1.5, 1);
  noisyImage({100, 100}, {170, 170, 170}, 1.5, 2).copyTo(img(cv::Rect(100, 0, 100, 100)));
  FloorModel m;
  m.learn(img, cv::Rect(0, 0, 200, 100), cv::Mat());
  ASSERT_EQ(m.classes().size(), 2u);
  EXPECT_NEAR(m.classes()[0].weight, 0.5, 0.01);
  EXPECT_TRUE(m.isFloor(rgbToHsi(100, 100, 100)));
  EXPECT_TRUE(m.isFloor(rgbToHsi(170, 170, 170)));
  EXPECT_FALSE(m.isFloor(rgbToHsi(135, 135, 135)));  // between the two peaks
}

TEST(FloorModel, ExcludedPixelsAreNotLearntAndTooFewLeaveTheModelEmpty) {
  cv::Mat img = noisyImage({100, 100}, {120, 120, 120}, 1.0, 5);
  cv::Mat exclude(img.size(), CV_8UC1, cv::Scalar(255));
  FloorModel m;
  EXPECT_EQ(m.learn(img, cv::Rect(0, 0, 100, 100), exclude), 0);
  EXPECT_TRUE(m.empty());
  // Orange pixels under the exclusion mask do not become a floor class.
  img(cv::Rect(0, 0, 50, 100)).setTo(cv::Scalar(30, 120, 235));
  exclude.setTo(0);
  exclude(cv::Rect(0, 0, 50, 100)).setTo(255);
  m.learn(img, cv::Rect(0, 0, 100, 100), exclude);
  ASSERT_EQ(m.classes().size(), 1u);
  EXPECT_FALSE(m.isFloor(rgbToHsi(235, 120, 30)));
}

TEST(FloorModel, AdaptsTowardsANewFloorColour) {
  FloorModelOptions o;
  o.adapt_rate = 0.5;
  FloorModel m(o);
  const cv::Rect all(0, 0, 100, 100);
  m.learn(noisyImage({100, 100}, {120, 120, 120}, 1.0, 1), all, cv::Mat());
  for (int i = 0; i < 8; ++i) m.adapt(noisyImage({100, 100}, {150, 150, 150}, 1.0, 2), all, {});
  EXPECT_TRUE(m.isFloor(rgbToHsi(150, 150, 150)));
  EXPECT_FALSE(m.isFloor(rgbToHsi(120, 120, 120)));
}

TEST(FloorModel, SavesAndLoadsAndRefusesAnotherVersion) {
  const auto dir = std::filesystem::temp_directory_path() / "mmh_floor_model_test";
  std::filesystem::create_directories(dir);
  FloorModel m;
  m.learn(noisyImage({100, 100}, {80, 140, 60}, 2.0, 3), cv::Rect(0, 0, 100, 100), {});
  const std::string path = (dir / "floor.yaml").string();
  m.save(path);
  const FloorModel back = FloorModel::load(path);
  ASSERT_EQ(back.classes().size(), m.classes().size());
  EXPECT_NEAR(back.classes()[0].hue_mean_deg, m.classes()[0].hue_mean_deg, 1e-6);
  EXPECT_NEAR(back.classes()[0].int_sigma, m.classes()[0].int_sigma, 1e-6);
  EXPECT_TRUE(back.isFloor(rgbToHsi(62, 138, 82)));
  // A loaded model adapts from its own classes, not from nothing: one adaptation to a grey floor
  // (weight 0.2) keeps the green one.
  FloorModel adapted = back;
  adapted.adapt(noisyImage({100, 100}, {120, 120, 120}, 1.0, 4), cv::Rect(0, 0, 100, 100), {});
  EXPECT_TRUE(adapted.isFloor(rgbToHsi(62, 138, 82)));
  EXPECT_TRUE(adapted.isFloor(rgbToHsi(120, 120, 120)));

  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find("version: 1"), 10, "version: 7");
  const std::string bad = (dir / "floor_v7.yaml").string();
  std::ofstream(bad) << text;
  try {
    FloorModel::load(bad);
    FAIL() << "version 7 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("floor_v7.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("version"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// Scenes

using Rig = test::NavigationRig;
using test::box;
using test::cylinder;
using test::ring;
using test::strip;

/// Scenes of boxes and cylinders in the colours of a hall (grey-ish, dark, light, coloured) beyond
/// the reference strip, with marks on the floor between them.
std::vector<sim::World> scenes() {
  const sim::Rgb dark{30, 30, 35}, greyish{85, 85, 92}, light{245, 245, 248}, blue{40, 70, 160},
      brown{150, 85, 45}, yellow{205, 185, 40}, green{50, 120, 60}, red{170, 40, 40};
  std::vector<sim::World> out;
  sim::World a;
  a.solids = {box(1.45, -0.45, 10, {0.30, 0.30, 0.50}, dark),
              cylinder(1.60, 0.40, 0.12, 0.60, greyish),
              box(2.00, 0.00, 30, {0.25, 0.40, 0.4}, blue)};
  a.marks = {strip(1.10, 0.0, 0.0), strip(1.50, 0.05, 10.0)};
  out.push_back(a);
  sim::World b;
  b.solids = {box(1.30, 0.35, -20, {0.25, 0.25, 0.35}, light),
              cylinder(1.70, -0.35, 0.15, 0.8, brown), box(2.10, 0.45, 0, {0.3, 0.3, 0.6}, yellow)};
  b.marks = {strip(1.20, -0.05, 5.0), ring(1.75, 0.05, 0.12)};
  out.push_back(b);
  sim::World c;
  c.solids = {box(1.35, -0.05, 45, {0.22, 0.22, 0.3}, green), cylinder(1.80, 0.50, 0.1, 0.5, red),
              box(1.90, -0.55, 15, {0.35, 0.2, 0.7}, greyish)};
  c.marks = {strip(1.05, 0.25, 60.0)};
  out.push_back(c);
  for (auto& w : out) {
    w.floor.texture_amplitude = 10.0;
    w.floor.color = {128, 128, 124};
  }
  return out;
}

/// Distance on the floor from p to the outline of the solid's footprint, m.
double distanceToFootprint(const Solid& s, const Eigen::Vector2d& p) {
  const Eigen::Vector2d local = s.X_WS.inverse().apply(p);
  if (s.shape == Solid::Shape::kCylinder) return std::abs(local.norm() - s.radius_m);
  const double hx = 0.5 * s.size_m.x(), hy = 0.5 * s.size_m.y();
  const double dx = std::abs(local.x()) - hx, dy = std::abs(local.y()) - hy;
  if (dx <= 0 && dy <= 0) return std::min(-dx, -dy);  // inside: to the nearest side
  return std::hypot(std::max(dx, 0.0), std::max(dy, 0.0));
}

struct Truth {
  cv::Mat labels;  ///< sim::Renderer::Surface values
};

struct Score {
  int obstacle_px = 0, obstacle_found = 0, floor_px = 0, floor_wrong = 0, mark_px = 0,
      mark_wrong = 0;
  int foot_columns = 0, foot_close = 0, empty_columns = 0, empty_ok = 0;
  int silhouette_columns = 0, silhouette_ok = 0;  ///< columns that show a solid but not its foot
  double worst_foot_m = 0.0;
  void add(const Score& o) {
    obstacle_px += o.obstacle_px;
    obstacle_found += o.obstacle_found;
    floor_px += o.floor_px;
    floor_wrong += o.floor_wrong;
    mark_px += o.mark_px;
    mark_wrong += o.mark_wrong;
    foot_columns += o.foot_columns;
    foot_close += o.foot_close;
    empty_columns += o.empty_columns;
    empty_ok += o.empty_ok;
    silhouette_columns += o.silhouette_columns;
    silhouette_ok += o.silhouette_ok;
    worst_foot_m = std::max(worst_foot_m, o.worst_foot_m);
  }
  void expectMeetsTargets(const std::string& what) const {
    const double found = static_cast<double>(obstacle_found) / obstacle_px;
    const double wrong = static_cast<double>(floor_wrong) / floor_px;
    const double close = static_cast<double>(foot_close) / foot_columns;
    const double empty = static_cast<double>(empty_ok) / empty_columns;
    const double sil = static_cast<double>(silhouette_ok) / silhouette_columns;
    std::printf(
        "%s: obstacle px found %.2f%% of %d, floor px called obstacle %.3f%% of %d, mark px "
        "called obstacle %d of %d; feet within 3 cm %.1f%% of %d columns (worst %.1f cm), "
        "no foot %.1f%% of %d columns without a solid and %.1f%% of %d that show only a solid's "
        "silhouette\n",
        what.c_str(), 100 * found, obstacle_px, 100 * wrong, floor_px, mark_wrong, mark_px,
        100 * close, foot_columns, 100 * worst_foot_m, 100 * empty, empty_columns, 100 * sil,
        silhouette_columns);
    EXPECT_GE(found, 0.98) << what;
    EXPECT_LE(wrong, 0.01) << what;
    EXPECT_EQ(mark_wrong, 0) << what;
    EXPECT_GT(mark_px, 0) << what;
    EXPECT_GE(close, 0.95) << what;
    EXPECT_GE(empty, 0.99) << what;
    // Where a silhouette meets the foot's outline a few columns go either way.
    EXPECT_GE(sil, 0.90) << what;
  }
};

/// Runs landmark and obstacle detection on `img` and scores it against the labels.
Score score(const Rig& rig, const sim::World& world, const cv::Mat& img, const cv::Mat& labels) {
  LandmarkDetector marks(rig.pc.landmarks);
  ObstacleDetector obstacles(rig.pc.obstacles);
  const GroundProjector proj(rig.k, rig.X_BC);
  marks.detect(img, proj);
  const auto& cols =
      obstacles.detect(marks.filtered(), marks.markMask(rig.pc.obstacles.mark_margin_px), proj);
  const cv::Mat& mask = obstacles.mask();
  Score s;
  for (int v = 0; v < img.rows; ++v) {
    for (int u = 0; u < img.cols; ++u) {
      const uint8_t l = labels.at<uint8_t>(v, u);
      const bool obstacle = mask.at<uint8_t>(v, u) != 0;
      if (l == sim::Renderer::kSolid) {
        ++s.obstacle_px;
        s.obstacle_found += obstacle;
      } else if (l == sim::Renderer::kFloor) {
        ++s.floor_px;
        s.floor_wrong += obstacle;
      } else if (l == sim::Renderer::kMark) {
        ++s.mark_px;
        s.mark_wrong += obstacle;
      }
    }
  }
  const int min_run = rig.pc.obstacles.min_run_px;
  for (int u = 0; u < img.cols; ++u) {
    int lowest = -1;
    for (int v = img.rows - 1; v >= 0 && lowest < 0; --v) {
      if (labels.at<uint8_t>(v, u) == sim::Renderer::kSolid) lowest = v;
    }
    const ColumnFoot& c = cols[static_cast<std::size_t>(u)];
    EXPECT_TRUE(c.has_floor);
    // The column shows a foot when its lowest solid pixel touches the floor at the solid's
    // footprint; else it shows a silhouette (a vertical edge or a cylinder's side seen from
    // above), whose floor point lies behind the solid.
    bool touches = false;
    if (lowest >= 0) {
      const auto g = proj.pixelToGround(cv::Point2d(u, lowest));
      for (const Solid& so : world.solids) {
        touches = touches || (g && distanceToFootprint(so, *g) <= 0.03);
      }
    }
    if (lowest < 0) {
      ++s.empty_columns;
      s.empty_ok += !c.hasFoot();
      continue;
    }
    if (!touches) {
      ++s.silhouette_columns;
      s.silhouette_ok += !c.hasFoot();
      continue;
    }
    if (lowest >= img.rows - min_run) continue;  // the solid leaves the view: no foot to see
    ++s.foot_columns;
    if (!c.hasFoot()) continue;
    double d = 1e9;
    for (const Solid& so : world.solids) d = std::min(d, distanceToFootprint(so, c.p_B_far));
    s.foot_close += d <= 0.03;
    s.worst_foot_m = std::max(s.worst_foot_m, std::min(d, 1.0));
  }
  return s;
}

TEST(ObstacleSegmentation, OwnRendererMeetsTheTargets) {
  Rig rig;
  Score ideal, real;
  int n = 0;
  for (const sim::World& w : scenes()) {
    sim::Renderer r(w);
    cv::Mat img, labels;
    r.render(rig.X_BC, rig.k, 2.0, 3, static_cast<uint64_t>(n), img);
    r.surfaces(labels);
    ideal.add(score(rig, w, img, labels));
    // The realistic camera: edge supersampling, vignetting, more noise, dimmer light.
    sim::RenderEffects fx;
    fx.supersampling = 2;
    fx.vignetting = 0.15;
    sim::Renderer rr(w, fx);
    sim::RenderRequest q;
    q.X_WC = rig.X_BC;
    q.k = rig.k;
    q.gain = 0.8;
    q.noise_sigma = 3.0;
    q.seed = 11;
    q.frame_index = static_cast<uint64_t>(n);
    rr.render(q, img);
    rr.surfaces(labels);
    real.add(score(rig, w, img, labels));
    ++n;
  }
  ideal.expectMeetsTargets("own renderer, ideal camera");
  real.expectMeetsTargets("own renderer, realistic camera");
}

// ---------------------------------------------------------------------------------------------
// An independent renderer: OpenCV's projectPoints and convex polygon fills, painter's algorithm.

class PolygonRenderer {
 public:
  PolygonRenderer(const Rig& rig, uint64_t seed) : rig_(rig), rng_(seed) {
    const Eigen::Isometry3d X_CB = rig.X_BC.inverse();
    cv::Mat R(3, 3, CV_64F);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) R.at<double>(i, j) = X_CB.linear()(i, j);
    }
    cv::Rodrigues(R, rvec_);
    tvec_ = (cv::Mat_<double>(3, 1) << X_CB.translation().x(), X_CB.translation().y(),
             X_CB.translation().z());
    K_ = (cv::Mat_<double>(3, 3) << rig.k.fx, 0, rig.k.cx, 0, rig.k.fy, rig.k.cy, 0, 0, 1);
  }

  /// Floor with a smooth light gradient and speckle, marks, then solids far to near.
  void render(const sim::World& w, cv::Mat& img, cv::Mat& labels) {
    const int W = rig_.k.width, H = rig_.k.height;
    img.create(H, W, CV_8UC3);
    labels = cv::Mat(H, W, CV_8UC1, cv::Scalar(sim::Renderer::kFloor));
    std::normal_distribution<double> speck(0.0, 4.0);
    for (int v = 0; v < H; ++v) {
      for (int u = 0; u < W; ++u) {
        const double light =
            0.92 + 0.08 * (v / static_cast<double>(H)) - 0.04 * std::abs(u - W / 2.0) / W;
        const double n = speck(rng_);
        img.at<cv::Vec3b>(v, u) =
            cv::Vec3b(cv::saturate_cast<uint8_t>(w.floor.color.z() * light + n),
                      cv::saturate_cast<uint8_t>(w.floor.color.y() * light + n),
                      cv::saturate_cast<uint8_t>(w.floor.color.x() * light + n));
      }
    }
    for (const FloorMark& m : w.marks) {
      std::vector<Eigen::Vector3d> outline;
      if (m.shape == FloorMark::Shape::kStrip) {
        for (const auto& c : {Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(0.5, -0.5),
                              Eigen::Vector2d(0.5, 0.5), Eigen::Vector2d(-0.5, 0.5)}) {
          const Eigen::Vector2d p = m.X_WK.apply({c.x() * m.length_m, c.y() * m.width_m});
          outline.emplace_back(p.x(), p.y(), 0.0);
        }
        fill(outline, colour(m.color, 0.95), sim::Renderer::kMark, img, labels);
      } else {
        fill(circle(m.X_WK, m.outer_radius_m, 0.0), colour(m.color, 0.95), sim::Renderer::kMark,
             img, labels);
        fill(circle(m.X_WK, m.inner_radius_m, 0.0), colour(w.floor.color, 0.95),
             sim::Renderer::kFloor, img, labels);
      }
    }
    std::vector<const Solid*> order;
    for (const Solid& s : w.solids) order.push_back(&s);
    const Eigen::Vector2d cam = rig_.X_BC.translation().head<2>();
    std::sort(order.begin(), order.end(), [&](const Solid* a, const Solid* b) {
      return (Eigen::Vector2d(a->X_WS.x, a->X_WS.y) - cam).norm() >
             (Eigen::Vector2d(b->X_WS.x, b->X_WS.y) - cam).norm();
    });
    for (const Solid* s : order) drawSolid(*s, img, labels);
    cv::GaussianBlur(img, img, cv::Size(3, 3), 0.6);
  }

 private:
  static cv::Scalar colour(const sim::Rgb& rgb, double shade) {
    return cv::Scalar(rgb.z() * shade, rgb.y() * shade, rgb.x() * shade);
  }
  std::vector<Eigen::Vector3d> circle(const Pose2& X, double r, double z) const {
    std::vector<Eigen::Vector3d> out;
    for (int i = 0; i < 96; ++i) {
      const double a = 2 * kPi * i / 96;
      out.emplace_back(X.x + r * std::cos(a), X.y + r * std::sin(a), z);
    }
    return out;
  }
  void fill(const std::vector<Eigen::Vector3d>& poly, const cv::Scalar& c, uint8_t label,
            cv::Mat& img, cv::Mat& labels) const {
    std::vector<cv::Point3d> in;
    for (const auto& p : poly) in.emplace_back(p.x(), p.y(), p.z());
    std::vector<cv::Point2d> px;
    cv::projectPoints(in, rvec_, tvec_, K_, cv::noArray(), px);
    std::vector<cv::Point> ipx;
    constexpr int kShift = 4;  // sub-pixel vertices
    for (const auto& p : px) {
      ipx.emplace_back(static_cast<int>(std::lround(p.x * (1 << kShift))),
                       static_cast<int>(std::lround(p.y * (1 << kShift))));
    }
    cv::fillConvexPoly(img, ipx, c, cv::LINE_8, kShift);
    cv::fillConvexPoly(labels, ipx, cv::Scalar(label), cv::LINE_8, kShift);
  }
  void drawSolid(const Solid& s, cv::Mat& img, cv::Mat& labels) const {
    const Eigen::Vector3d eye = rig_.X_BC.translation();
    const Eigen::Vector3d light = Eigen::Vector3d(0.3, 0.2, 1.0).normalized();
    const auto face = [&](const std::vector<Eigen::Vector3d>& poly, const Eigen::Vector3d& n) {
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      for (const auto& p : poly) centre += p;
      centre /= static_cast<double>(poly.size());
      if (n.dot(eye - centre) <= 0) return;  // back face
      fill(poly, colour(s.color, 0.7 + 0.3 * std::max(0.0, n.dot(light))), sim::Renderer::kSolid,
           img, labels);
    };
    const double h = s.shape == Solid::Shape::kBox ? s.size_m.z() : s.height_m;
    if (s.shape == Solid::Shape::kBox) {
      const double hx = 0.5 * s.size_m.x(), hy = 0.5 * s.size_m.y();
      const Eigen::Vector2d c[4] = {s.X_WS.apply({-hx, -hy}), s.X_WS.apply({hx, -hy}),
                                    s.X_WS.apply({hx, hy}), s.X_WS.apply({-hx, hy})};
      for (int i = 0; i < 4; ++i) {
        const Eigen::Vector2d& a = c[i];
        const Eigen::Vector2d& b = c[(i + 1) % 4];
        const Eigen::Vector2d e = b - a;
        face({{a.x(), a.y(), 0}, {b.x(), b.y(), 0}, {b.x(), b.y(), h}, {a.x(), a.y(), h}},
             Eigen::Vector3d(e.y(), -e.x(), 0).normalized());
      }
      face({{c[0].x(), c[0].y(), h},
            {c[1].x(), c[1].y(), h},
            {c[2].x(), c[2].y(), h},
            {c[3].x(), c[3].y(), h}},
           Eigen::Vector3d::UnitZ());
    } else {
      const auto bottom = circle(s.X_WS, s.radius_m, 0.0);
      for (std::size_t i = 0; i < bottom.size(); ++i) {
        const Eigen::Vector3d& a = bottom[i];
        const Eigen::Vector3d& b = bottom[(i + 1) % bottom.size()];
        const Eigen::Vector3d mid = 0.5 * (a + b) - Eigen::Vector3d(s.X_WS.x, s.X_WS.y, 0);
        face({a, b, b + Eigen::Vector3d(0, 0, h), a + Eigen::Vector3d(0, 0, h)}, mid.normalized());
      }
      face(circle(s.X_WS, s.radius_m, h), Eigen::Vector3d::UnitZ());
    }
  }

  const Rig& rig_;
  std::mt19937_64 rng_;
  cv::Mat rvec_, tvec_, K_;
};

TEST(ObstacleSegmentation, IndependentRendererMeetsTheTargets) {
  Rig rig;
  Score total;
  uint64_t seed = 1;
  for (const sim::World& w : scenes()) {
    PolygonRenderer r(rig, seed++);
    cv::Mat img, labels;
    r.render(w, img, labels);
    total.add(score(rig, w, img, labels));
  }
  total.expectMeetsTargets("independent polygon renderer");
}

TEST(ObstacleSegmentation, NoFloorModelWithoutReferenceFloorMeansEveryColumnUnknown) {
  Rig rig;
  ObstacleDetector det(rig.pc.obstacles);
  const cv::Mat img(rig.k.height, rig.k.width, CV_8UC3, cv::Scalar(120, 120, 120));
  const cv::Mat all_marks(img.size(), CV_8UC1, cv::Scalar(255));  // the reference area is all mark
  const auto& cols = det.detect(img, all_marks, GroundProjector(rig.k, rig.X_BC));
  EXPECT_TRUE(det.floorModel().empty());
  ASSERT_EQ(cols.size(), static_cast<std::size_t>(img.cols));
  for (const auto& c : cols) {
    EXPECT_FALSE(c.has_floor);
    EXPECT_FALSE(c.hasFoot());
  }
  EXPECT_EQ(cv::countNonZero(det.mask()), 0);
}

TEST(ObstacleSegmentation, RelearnsTheFloorAfterTheLightChanges) {
  Rig rig;
  sim::World w = scenes()[0];
  sim::Renderer r(w);
  ObstacleDetector det(rig.pc.obstacles);
  LandmarkDetector marks(rig.pc.landmarks);
  const GroundProjector proj(rig.k, rig.X_BC);
  cv::Mat img, labels;
  r.render(rig.X_BC, rig.k, 2.0, 3, 0, img);
  marks.detect(img, proj);
  det.detect(marks.filtered(), marks.markMask(2), proj);
  w.illumination = 0.55;  // a lamp fails
  r.render(rig.X_BC, rig.k, 2.0, 3, 1, img);
  r.surfaces(labels);
  marks.detect(img, proj);
  det.detect(marks.filtered(), marks.markMask(2), proj);
  EXPECT_LT(det.referenceFloorShare(), 0.5);   // the old model calls the dim floor obstacle
  const Score s = score(rig, w, img, labels);  // a fresh detector's view of the same frame
  marks.detect(img, proj);
  det.detect(marks.filtered(), marks.markMask(2), proj);
  EXPECT_GT(det.referenceFloorShare(), 0.95);
  EXPECT_LE(static_cast<double>(s.floor_wrong) / s.floor_px, 0.01);
}

TEST(ObstacleSegmentation, APersonStandingInTheLaneIsNotLearntAsFloorWhateverTheMapSays) {
  // A person steps into the lane before a stopped robot (the lane the floor model learns from,
  // which the map still takes for free: the detector is told it is free throughout). Their
  // colours are no change of light: the model keeps the floor's, the person stays obstacle, and
  // once they have gone the floor is floor again (learnt from the person, the floor turned
  // obstacle for good: the fault campaign's seed 16).
  Rig rig;
  sim::World w = scenes()[0];
  const GroundProjector proj(rig.k, rig.X_BC);
  ObstacleDetector det(rig.pc.obstacles);
  LandmarkDetector marks(rig.pc.landmarks);
  cv::Mat img, labels;
  const auto frame = [&](const sim::World& world, uint64_t seed) {
    sim::Renderer r(world);
    r.render(rig.X_BC, rig.k, 2.0, 3, seed, img);
    r.surfaces(labels);
    marks.detect(img, proj);
    det.detect(marks.filtered(), marks.markMask(rig.pc.obstacles.mark_margin_px), proj);
  };
  frame(w, 0);
  ASSERT_FALSE(det.floorModel().empty());
  // Standing where the lane's middle row meets the floor, 0.5 m wide: the lane's core is theirs.
  const cv::Rect lane = rig.pc.obstacles.reference.rect(img.size());
  const auto p_B = proj.pixelToGround({0.5 * img.cols, lane.y + 0.5 * lane.height});
  ASSERT_TRUE(p_B);
  sim::World with_person = w;
  with_person.solids.push_back(box(p_B->x() + 0.1, p_B->y(), 0, {0.35, 0.5, 1.7}, {40, 60, 150}));
  for (uint64_t i = 1; i <= 45; ++i) frame(with_person, i);  // 1.5 s: three adaptations due
  EXPECT_LT(det.referenceFloorShare(), 0.5);
  // The share of the pixels of one surface the detector calls obstacle.
  const auto obstacleShare = [&](uint8_t surface) {
    int px = 0, obstacle = 0;
    for (int v = 0; v < img.rows; ++v) {
      for (int u = 0; u < img.cols; ++u) {
        if (labels.at<uint8_t>(v, u) != surface) continue;
        ++px;
        obstacle += det.mask().at<uint8_t>(v, u) != 0;
      }
    }
    EXPECT_GT(px, 0);
    return px > 0 ? static_cast<double>(obstacle) / px : 0.0;
  };
  EXPECT_GE(obstacleShare(sim::Renderer::kSolid), 0.99);
  frame(w, 100);  // they have gone
  EXPECT_GT(det.referenceFloorShare(), 0.95);
  EXPECT_LE(obstacleShare(sim::Renderer::kFloor), 0.01);
}

}  // namespace
}  // namespace mmh::perception
