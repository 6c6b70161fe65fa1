#include "mmh/sim/observer.hpp"

#include <gtest/gtest.h>

#include "mmh/common/config.hpp"
#include "mmh/common/error.hpp"
#include "mmh/common/geometry.hpp"

namespace mmh::sim {
namespace {

World lPath() {
  // Strips at (1, 0) and (2, 0) along x, then (2, 1) along y; the goal ring at (2, 2).
  World w;
  for (const auto& [x, y, yaw] : {std::tuple{1.0, 0.0, 0.0}, {2.0, 0.0, 0.0}, {2.0, 1.0, 90.0}}) {
    FloorMark m;
    m.X_WK = {x, y, deg2rad(yaw)};
    w.marks.push_back(m);
  }
  FloorMark ring;
  ring.shape = FloorMark::Shape::kRing;
  ring.name = "goal";
  ring.X_WK = {2.0, 2.0, 0.0};
  w.marks.push_back(ring);
  return w;
}

TEST(TruePath, IsThePolylineOfTheStripsExtendedBackToTheGoalRing) {
  const TruePath p(lPath(), "goal", {0.0, 0.0}, 5.0);
  ASSERT_EQ(p.points().size(), 5u);
  EXPECT_TRUE(p.points().front().isApprox(Eigen::Vector2d(-4.0, 0.0)));
  EXPECT_TRUE(p.points().back().isApprox(Eigen::Vector2d(2.0, 2.0)));
  // Hand values: left of the first leg is positive, right of the second leg (x > 2) negative.
  EXPECT_NEAR(p.signedDistance({0.5, 0.1}), 0.1, 1e-12);
  EXPECT_NEAR(p.signedDistance({-3.0, -0.2}), -0.2, 1e-12);  // on the backward extension
  EXPECT_NEAR(p.signedDistance({2.3, 1.5}), -0.3, 1e-12);
  EXPECT_NEAR(p.signedDistance({1.9, 1.5}), 0.1, 1e-12);
  // Outside the corner (2, 0): the distance to the vertex.
  EXPECT_NEAR(std::abs(p.signedDistance({2.3, -0.4})), 0.5, 1e-12);
}

TEST(TruePath, WithoutStripsItIsTheLineFromTheStartToTheRing) {
  World w = lPath();
  EXPECT_THROW(TruePath(w, "other", {0.0, 0.0}), InputError);
  w.marks = {w.marks.back()};
  const TruePath p(w, "goal", {2.0, 0.0});
  EXPECT_NEAR(p.signedDistance({2.1, 1.0}), -0.1, 1e-12);
}

TEST(TruePath, AStatedPathIsTheCurveTheMarksWereLaidAlong) {
  // A line, a 90 deg left arc of radius 1 m, a line; strips every 0.5 m, the ring at its end.
  const ConfigNode n = ConfigNode::loadString(R"(
path:
  start: {xy: [1.0, 2.0], yaw_deg: 0.0}
  segments: [{line_m: 1.0}, {arc_deg: 90, radius_m: 1.0}, {line_m: 1.0}]
  strips: {from_m: 0.5, spacing_m: 0.5, to_m: 3.0}
  ring: {name: goal, at_m: 3.5, outer_radius_m: 0.12}
  station: {name: goal, at_m: 3.57, size_m: [0.5, 1.0, 0.9]}
)",
                                              "world.yaml");
  const World w = loadWorld(n);
  n.finish();
  ASSERT_FALSE(w.path.empty());
  const double len = 2.0 + kPi / 2;
  EXPECT_NEAR(w.path.length(), len, 1e-9);
  // The arc's end by hand: centre (2, 3), end (3, 3) heading +y; the path's end (3, 4).
  const Pose2 end = w.path.at(len);
  EXPECT_NEAR(end.x, 3.0, 1e-9);
  EXPECT_NEAR(end.y, 4.0, 1e-9);
  EXPECT_NEAR(end.yaw, kPi / 2, 1e-9);
  const Pose2 mid = w.path.at(1.0 + kPi / 4);
  EXPECT_NEAR(mid.x, 2.0 + std::sqrt(0.5), 1e-6);
  EXPECT_NEAR(mid.y, 3.0 - std::sqrt(0.5), 1e-6);
  EXPECT_NEAR(mid.yaw, kPi / 4, 1e-6);
  // Seven strips (0.5 .. 3.0 m), each on the path along its tangent, then the ring.
  ASSERT_EQ(w.marks.size(), 7u);
  EXPECT_NEAR(w.marks[2].X_WK.x, 2.0 + std::sin(0.5), 1e-6);
  EXPECT_NEAR(w.marks[2].X_WK.yaw, 0.5, 1e-6);
  ASSERT_NE(w.findMark("goal"), nullptr);
  EXPECT_EQ(w.solids.size(), 1u);
  // Graded against the curve, not the chords: a point on the arc is at 0 even between strips.
  const TruePath p(w, "goal", {1.0, 2.0});
  EXPECT_NEAR(p.signedDistance({mid.x, mid.y}), 0.0, 1e-5);
  EXPECT_NEAR(p.signedDistance({2.0 + 1.1 * std::sqrt(0.5), 3.0 - 1.1 * std::sqrt(0.5)}), -0.1,
              1e-5);
  EXPECT_NEAR(p.signedDistance({-2.0, 2.05}), 0.05, 1e-9);  // on the backward extension
}

TEST(TruePath, AStatedPathRefusesMarksBeyondItsEnd) {
  const ConfigNode n = ConfigNode::loadString(R"(
path:
  start: {xy: [0, 0]}
  segments: [{line_m: 1.0}]
  ring: {name: goal, at_m: 1.5, outer_radius_m: 0.12}
)",
                                              "world.yaml");
  try {
    loadWorld(n);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("path.ring.at_m: lies beyond the path's end"),
              std::string::npos)
        << e.what();
  }
}

TEST(Observer, ScoresEverySampleAndTheStopFromTruth) {
  drivers::BaseConfig base;  // front edge 0.4 m ahead of B
  Observer o(lPath(), "goal", {0.0, 0.03}, base, 0.6, 1.5);
  EXPECT_NEAR(o.record({0.0, 0.03, 0.0}), 0.03, 1e-12);
  EXPECT_NEAR(o.record({1.0, -0.04, 0.0}), -0.04, 1e-12);
  EXPECT_NEAR(o.record({2.0, 0.5, kPi / 2}), 0.0, 1e-12);  // after 1 m: settled
  o.recordClearance(0.7);
  o.recordClearance(0.3);
  const Scores s = o.finish({2.01, 1.0, kPi / 2});
  EXPECT_NEAR(s.rms_lateral_error_m, std::sqrt((0.03 * 0.03 + 0.04 * 0.04) / 3.0), 1e-12);
  EXPECT_NEAR(s.max_lateral_error_m, 0.04, 1e-12);
  EXPECT_NEAR(s.settled_rms_lateral_error_m, 0.0, 1e-12);
  EXPECT_NEAR(s.stop_distance_m, 1.0 - 0.4, 1e-12);
  EXPECT_NEAR(s.stop_error_m, 0.0, 1e-12);
  EXPECT_NEAR(s.stop_lateral_offset_m, 0.01, 1e-12);  // ring 1 cm left of the robot's x axis
  EXPECT_DOUBLE_EQ(s.min_clearance_m, 0.3);
}

}  // namespace
}  // namespace mmh::sim
