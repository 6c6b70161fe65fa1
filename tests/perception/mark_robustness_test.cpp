// Marks under what a real camera does to them (exposure from 50% to 160% with clipping, Gaussian
// and motion blur, JPEG, vignetting, half the image in shadow), and worn marks, are still found
// where they are;
// orange-brown and yellow objects standing beside them never become marks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mmh/common/geometry.hpp"
#include "mmh/perception/landmarks.hpp"
#include "mmh/sim/renderer.hpp"
#include "scene_helpers.hpp"

namespace mmh::perception {
namespace {

using sim::FloorMark;
using sim::Solid;

/// The navigation rig with the shipped landmark options.
struct Rig : test::NavigationRig {
  LandmarkOptions options = pc.landmarks;
};
using test::box;
using test::cylinder;
using test::ring;
using test::strip;

/// Scenes of marks (0.8 to 1.9 m ahead, several angles) with orange-brown and yellow objects
/// standing among them.
std::vector<sim::World> scenes() {
  const sim::Rgb cardboard{190, 105, 45}, brown{150, 80, 35}, yellow{215, 185, 35};
  std::vector<sim::World> out;
  sim::World a;
  a.marks = {strip(1.25, -0.15, 0), strip(1.80, 0.10, 30), ring(2.05, -0.35, 0.12),
             strip(1.50, 0.40, -45)};
  a.solids = {box(1.55, -0.55, 10, {0.30, 0.30, 0.35}, cardboard),
              cylinder(2.10, 0.45, 0.08, 0.5, yellow)};
  out.push_back(a);
  sim::World b;
  b.marks = {strip(1.20, 0.20, 90), strip(1.65, -0.30, 15), ring(1.95, 0.25, 0.17),
             strip(2.20, -0.05, -20)};
  b.solids = {box(1.40, -0.05, 0, {0.30, 0.06, 0.25}, brown),
              box(2.00, -0.55, 30, {0.25, 0.25, 0.50}, yellow)};
  out.push_back(b);
  sim::World c;
  c.marks = {strip(1.15, 0.0, 0), strip(1.60, 0.0, 0), ring(2.10, 0.0, 0.22),
             strip(1.45, -0.45, 60)};
  c.solids = {cylinder(1.55, 0.45, 0.10, 0.45, cardboard),
              box(1.95, 0.50, -10, {0.32, 0.05, 0.30}, yellow)};
  out.push_back(c);
  return out;
}

/// What a real camera does to a frame.
struct Degradation {
  std::string name;
  std::function<void(cv::Mat&)> apply;
};

std::vector<Degradation> degradations() {
  std::vector<Degradation> d;
  for (const double e : {0.5, 0.7, 1.0, 1.3, 1.6}) {
    d.push_back({"exposure " + std::to_string(static_cast<int>(e * 100)) + "%",
                 [e](cv::Mat& img) { img.convertTo(img, -1, e); }});  // clipped at 255
  }
  d.push_back({"gaussian blur 1.5 px",
               [](cv::Mat& img) { cv::GaussianBlur(img, img, cv::Size(0, 0), 1.5); }});
  d.push_back({"motion blur 9 px", [](cv::Mat& img) {
                 const cv::Mat kernel = cv::Mat::ones(1, 9, CV_32F) / 9.0f;
                 cv::filter2D(img, img, -1, kernel);
               }});
  d.push_back({"jpeg 40", [](cv::Mat& img) {
                 std::vector<uchar> buf;
                 cv::imencode(".jpg", img, buf, {cv::IMWRITE_JPEG_QUALITY, 40});
                 img = cv::imdecode(buf, cv::IMREAD_COLOR);
               }});
  d.push_back({"vignetting 0.3", [](cv::Mat& img) {
                 const double cx = 0.5 * img.cols, cy = 0.5 * img.rows;
                 const double r2max = cx * cx + cy * cy;
                 for (int v = 0; v < img.rows; ++v) {
                   for (int u = 0; u < img.cols; ++u) {
                     const double f =
                         1.0 - 0.3 * ((u - cx) * (u - cx) + (v - cy) * (v - cy)) / r2max;
                     cv::Vec3b& p = img.at<cv::Vec3b>(v, u);
                     for (int c = 0; c < 3; ++c) p[c] = cv::saturate_cast<uchar>(p[c] * f);
                   }
                 }
               }});
  d.push_back({"half in shadow", [](cv::Mat& img) {
                 cv::Mat left = img(cv::Rect(0, 0, img.cols / 2, img.rows));
                 left.convertTo(left, -1, 0.5);
               }});
  return d;
}

bool inView(const Rig& rig, const FloorMark& m) {
  const GroundProjector proj(rig.k, rig.X_BC);
  const double r = m.boundingRadius() + 0.03;
  for (const double a : {0.0, 1.57, 3.14, 4.71}) {
    const auto px =
        proj.pointToPixel({m.X_WK.x + r * std::cos(a), m.X_WK.y + r * std::sin(a), 0.0});
    if (!px || px->x < 4 || px->y < 4 || px->x > rig.k.width - 5 || px->y > rig.k.height - 5) {
      return false;
    }
  }
  return true;
}

/// The suite's outcome for one set of options: marks in view, found (type right, within 2 cm and
/// 1 deg), marks reported where none lies, and the found marks' errors.
struct Robustness {
  int marks = 0, found = 0, false_marks = 0;
  double worst_pos = 0, worst_ang = 0, sum_pos = 0, sum_ang = 0;
  int strips = 0;
};

/// Runs every scene under every degradation; `expect`: a missed or false mark is a test failure.
Robustness runRobustness(const Rig& rig, const LandmarkOptions& options, bool expect,
                         const std::vector<sim::World>& worlds = scenes(),
                         const std::vector<Degradation>& degraded = degradations()) {
  const GroundProjector proj(rig.k, rig.X_BC);
  Robustness out;
  uint64_t frame = 0;
  for (const sim::World& w : worlds) {
    sim::Renderer r(w);
    cv::Mat base;
    r.render(rig.X_BC, rig.k, 2.0, 7, frame++, base);
    for (const Degradation& d : degraded) {
      cv::Mat img = base.clone();
      d.apply(img);
      LandmarkDetector det(options);
      const auto lms = det.detect(img, proj);
      std::vector<bool> used(lms.size(), false);
      for (const FloorMark& m : w.marks) {
        if (!inView(rig, m)) continue;
        ++out.marks;
        const LandmarkType want =
            m.shape == FloorMark::Shape::kRing ? LandmarkType::kRing : LandmarkType::kStrip;
        bool ok = false;
        for (std::size_t i = 0; i < lms.size() && !ok; ++i) {
          const double pos = (lms[i].p_BK - Eigen::Vector2d(m.X_WK.x, m.X_WK.y)).norm();
          if (lms[i].type != want || pos > 0.02) continue;
          double ang = 0.0;
          if (want == LandmarkType::kStrip) {
            ang = std::abs(wrapAngle(lms[i].orientation_B_rad - m.X_WK.yaw));
            ang = rad2deg(std::min(ang, kPi - ang));
            if (ang > 1.0) continue;
            out.sum_ang += ang;
            ++out.strips;
          }
          ok = true;
          used[i] = true;
          out.worst_pos = std::max(out.worst_pos, pos);
          out.worst_ang = std::max(out.worst_ang, ang);
          out.sum_pos += pos;
        }
        out.found += ok;
        if (expect) {
          EXPECT_TRUE(ok) << d.name << ": " << toString(want) << " at (" << m.X_WK.x << ", "
                          << m.X_WK.y << ") not found within 2 cm / 1 deg";
        }
      }
      for (std::size_t i = 0; i < lms.size(); ++i) {
        if (used[i]) continue;
        ++out.false_marks;
        if (expect) {
          ADD_FAILURE() << d.name << ": a " << toString(lms[i].type) << " at "
                        << lms[i].p_BK.transpose() << " where no mark lies";
        }
      }
    }
  }
  std::printf(
      "%s: %d of %d marks found (mean %.2f mm, worst %.1f mm; strips mean %.3f, worst %.2f "
      "deg), %d false marks\n",
      options.weighted_average ? "with the weighted average filter" : "without it", out.found,
      out.marks, 1e3 * out.sum_pos / std::max(1, out.found), 1e3 * out.worst_pos,
      out.sum_ang / std::max(1, out.strips), out.worst_ang, out.false_marks);
  return out;
}

TEST(MarkRobustness, FoundUnderExposureBlurJpegVignettingAndShadowNeverOnObjects) {
  Rig rig;
  const Robustness r = runRobustness(rig, rig.options, true);
  EXPECT_GE(r.marks, 90);
}

TEST(MarkRobustness, WornMarksAreFoundWithATenthOfTheirAreaScuffedThrough) {
  // Every scene's strips and rings worn (sim::wornMarks): faded 5% towards the floor and scuffed
  // through on a tenth of their area (4-10 mm bites, holes and notches), four draws each, under
  // the exposures and the blur. Every mark is found, of its type, within 2 cm and 1 deg; the
  // scuffs move the centroid (the README's mean 4.0 mm, held at twice; 0.58 mm unworn). At a
  // fifth of the area scuffed 134 of the 240 are found in single frames (strips cut across by a
  // scuff are two short pieces; the README).
  Rig rig;
  std::vector<sim::World> worn;
  for (sim::World w : scenes()) {
    w.mark_wear = 0.1;
    for (const uint64_t seed : {1u, 2u, 3u, 4u}) worn.push_back(sim::wornMarks(w, seed));
  }
  std::vector<Degradation> some;
  for (const Degradation& d : degradations()) {
    if (d.name.rfind("exposure", 0) == 0 || d.name.rfind("gaussian", 0) == 0) some.push_back(d);
  }
  const Robustness r = runRobustness(rig, rig.options, true, worn, some);
  EXPECT_GE(r.marks, 4 * 6 * 10);
  EXPECT_EQ(r.false_marks, 0);
  EXPECT_LE(1e3 * r.sum_pos / std::max(1, r.found), 2 * 4.02);
  // At twice the wear: the README's 134 of 240, held within a factor of two.
  std::vector<sim::World> worse;
  for (sim::World w : scenes()) {
    w.mark_wear = 0.2;
    for (const uint64_t seed : {1u, 2u, 3u, 4u}) worse.push_back(sim::wornMarks(w, seed));
  }
  const Robustness r2 = runRobustness(rig, rig.options, false, worse, some);
  EXPECT_EQ(r2.marks, r.marks);
  EXPECT_GE(r2.found, 134 / 2);
}

TEST(MarkRobustness, FoundWhenTheSensorsResponseIsNotTheOneTunedOn) {
  // A camera whose response curve differs from the renderer's (gamma 0.8 darkens the mid-tones,
  // 1.25 brightens them and pulls the colours towards grey): every mark found, no false one,
  // under each exposure.
  Rig rig;
  std::vector<Degradation> curves;
  for (const double g : {0.8, 1.25}) {
    for (const double e : {0.7, 1.0, 1.3}) {
      curves.push_back(
          {"gamma " + std::to_string(g) + " exposure " + std::to_string(e), [g, e](cv::Mat& img) {
             img.convertTo(img, -1, e);
             cv::Mat lut(1, 256, CV_8U);
             for (int i = 0; i < 256; ++i) {
               lut.at<uint8_t>(i) =
                   cv::saturate_cast<uint8_t>(255.0 * std::pow(i / 255.0, 1.0 / g));
             }
             cv::LUT(img, lut, img);
           }});
    }
  }
  const Robustness r = runRobustness(rig, rig.options, true, scenes(), curves);
  EXPECT_GE(r.marks, 6 * 10);
  EXPECT_EQ(r.found, r.marks);
  EXPECT_EQ(r.false_marks, 0);
  // The README's mean 0.59 mm (0.58 with the tuned response), held at twice.
  EXPECT_LE(1e3 * r.sum_pos / std::max(1, r.found), 2 * 0.59);
}

TEST(MarkRobustness, WhatThePapersWeightedAverageFilterChanges) {
  // The same suite with the filter and without it (the raw frame classified): what the paper's
  // filter buys on these renders, measured (README, the fused pass).
  Rig rig;
  LandmarkOptions raw = rig.options;
  raw.weighted_average = false;
  const Robustness with = runRobustness(rig, rig.options, false);
  const Robustness without = runRobustness(rig, raw, false);
  EXPECT_EQ(with.marks, without.marks);
  EXPECT_EQ(with.found, with.marks);
  EXPECT_EQ(with.false_marks, 0);
  // The filter never loses a mark the raw frame finds.
  EXPECT_GE(with.found, without.found);
  // The README's figures, within twice: mean position error 0.58 mm with the filter, 0.61 mm
  // without; 99 of 100 marks found without it.
  EXPECT_LE(1e3 * with.sum_pos / with.found, 2 * 0.58);
  EXPECT_LE(1e3 * without.sum_pos / std::max(1, without.found), 2 * 0.61);
  EXPECT_GE(without.found, without.marks - 2);
}

TEST(MarkValidation, MarksOfAnotherSizeAreRejectedWithTheReasonAndTheirMeasures) {
  Rig rig;
  const GroundProjector proj(rig.k, rig.X_BC);
  sim::World w;
  FloorMark long_strip = strip(1.30, -0.40, 10);
  long_strip.length_m = 0.60;  // twice the site's strips
  FloorMark wide_strip = strip(1.70, 0.30, -20);
  wide_strip.width_m = 0.09;  // +80%
  w.marks = {long_strip, wide_strip, ring(1.95, -0.10, 0.07), strip(1.25, 0.25, 0)};
  sim::Renderer r(w);
  cv::Mat img;
  r.render(rig.X_BC, rig.k, 2.0, 3, 0, img);
  LandmarkDetector det(rig.options);
  const auto lms = det.detect(img, proj);
  // Only the true strip is a mark, with its size on the floor measured.
  ASSERT_EQ(lms.size(), 1u);
  EXPECT_NEAR(lms[0].p_BK.x(), 1.25, 0.02);
  EXPECT_NEAR(lms[0].length_m, 0.30, 0.03);
  EXPECT_NEAR(lms[0].width_m, 0.05, 0.01);
  int size_rejects = 0;
  for (const auto& c : det.rejected()) {
    if (c.reason != "size") continue;
    ++size_rejects;
    if (c.blob.holes == 1) {
      EXPECT_NEAR(c.outer_radius_m, 0.07, 0.01);  // no station has a 0.07 m ring
    } else if (std::abs(c.p_BK.x() - 1.30) < 0.05) {
      EXPECT_NEAR(c.length_m, 0.60, 0.04);
    } else {
      EXPECT_NEAR(c.width_m, 0.09, 0.015);
    }
  }
  EXPECT_EQ(size_rejects, 3);
  // The paper's recogniser (validation off) takes all four.
  LandmarkOptions off = rig.options;
  off.validation.enabled = false;
  LandmarkDetector paper(off);
  EXPECT_EQ(paper.detect(img, proj).size(), 4u);
}

}  // namespace
}  // namespace mmh::perception
