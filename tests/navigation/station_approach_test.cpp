#include "mmh/navigation/station_approach.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace mmh::navigation {
namespace {

Site twoStations() {
  Site s;
  s.ring_code_tolerance_m = 0.02;
  s.stations = {{"station_a", 0.17}, {"station_b", 0.12}};
  return s;
}

StationApproachOptions opts() {
  StationApproachOptions o;
  o.front_edge_x_m = 0.4;
  o.stop_distance_m = 0.6;
  o.min_sightings = 2;
  return o;
}

MarkObservation ring(const Pose2& X_OB, Eigen::Vector2d p_OK, double radius) {
  MarkObservation m;
  m.type = MarkObservation::Type::kRing;
  m.p_BK = X_OB.inverse().apply(p_OK);
  m.outer_radius_m = radius;
  return m;
}

TEST(Site, RingsAreIdentifiedByTheirSizeWithinTheTolerance) {
  const Site s = twoStations();
  EXPECT_EQ(s.identify(0.118)->name, "station_b");
  EXPECT_EQ(s.identify(0.185)->name, "station_a");
  EXPECT_EQ(s.identify(0.145), nullptr);  // between the codes: no station
  EXPECT_FALSE(s.validate());
  Site close = s;
  close.stations[0].ring_outer_radius_m = 0.15;  // 3 cm from b: within two tolerances
  EXPECT_NE(close.validate().message.find("too close in size"), std::string::npos);
  EXPECT_EQ(close.validate().key, "stations");
}

TEST(StationApproach, StopsWithTheGoalRingSixtyCentimetresAheadOfTheFrontEdge) {
  StationApproach a(opts(), twoStations(), "station_b");
  Pose2 X{0, 0, 0};
  a.observe(X, {ring(X, {2.0, 0.0}, 0.118)});
  EXPECT_FALSE(a.update(X, 0.4).goal_known);  // one sighting is not an identification
  a.observe(X, {ring(X, {2.0, 0.0}, 0.121)});
  auto cmd = a.update(X, 0.4);
  ASSERT_TRUE(cmd.goal_known);
  EXPECT_NEAR(cmd.stop_remaining_m, 2.0 - 0.4 - 0.6, 1e-9);
  // Braking: v <= sqrt(2 a d).
  X = {0.9, 0, 0};
  cmd = a.update(X, 0.4);
  EXPECT_NEAR(cmd.v_mps, std::sqrt(2 * 0.25 * 0.1), 1e-9);
  X = {1.0, 0, 0};
  cmd = a.update(X, 0.4);
  EXPECT_TRUE(cmd.arrived);
  EXPECT_EQ(cmd.v_mps, 0.0);
}

TEST(StationApproach, TheRingOfAnotherStationIsDrivenPast) {
  StationApproach a(opts(), twoStations(), "station_b");
  const Pose2 X{0, 0, 0};
  for (int i = 0; i < 3; ++i) a.observe(X, {ring(X, {1.5, 0.0}, 0.168)});
  ASSERT_EQ(a.rings().size(), 1u);
  EXPECT_EQ(a.rings()[0].station, "station_a");
  EXPECT_EQ(a.goal(), nullptr);
  const auto cmd = a.update({1.2, 0, 0}, 0.4);  // past station_a's stop point
  EXPECT_FALSE(cmd.goal_known);
  EXPECT_FALSE(cmd.arrived);
  EXPECT_EQ(cmd.v_mps, 0.4);
}

TEST(StationApproach, AStripInsideARingIsAFragmentOfItNotAStrip) {
  // A ring of 0.12 m tracked at (4, 1) in O; the robot at (3, 0.5) turned 30 deg. A "strip" 0.08
  // m from the ring's centre (an arc a person's legs cut off) goes; strips 0.13 m and 0.6 m from
  // it stay, as does every mark when no ring is near. A ring seen in the same frame counts too.
  const Pose2 X_OB{3.0, 0.5, 30.0 * M_PI / 180.0};
  const auto strip = [&](Eigen::Vector2d p_O) {
    MarkObservation m;
    m.p_BK = X_OB.inverse().apply(p_O);
    return m;
  };
  const Eigen::Vector2d c(4.0, 1.0);
  const std::vector<MarkObservation> marks{strip(c + Eigen::Vector2d(0.08, 0.0)),
                                           strip(c + Eigen::Vector2d(0.0, -0.13)),
                                           strip(c + Eigen::Vector2d(-0.6, 0.0))};
  const std::vector<RingTrack> tracked{{c, 0.12, 5, "station_b"}};
  const auto kept = withoutRingFragments(marks, X_OB, tracked);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_NEAR((X_OB.apply(kept[0].p_BK) - (c + Eigen::Vector2d(0.0, -0.13))).norm(), 0.0, 1e-12);
  EXPECT_NEAR((X_OB.apply(kept[1].p_BK) - (c + Eigen::Vector2d(-0.6, 0.0))).norm(), 0.0, 1e-12);
  EXPECT_EQ(withoutRingFragments(marks, X_OB, {}).size(), 3u);
  std::vector<MarkObservation> with_ring = marks;
  with_ring.push_back(ring(X_OB, c, 0.12));
  const auto kept2 = withoutRingFragments(with_ring, X_OB, {});
  ASSERT_EQ(kept2.size(), 3u);
  EXPECT_EQ(kept2.back().type, MarkObservation::Type::kRing);
}

TEST(StationApproach, AGoalOutsideTheSiteIsAProgrammingError) {
  EXPECT_THROW(StationApproach(opts(), twoStations(), "station_z"), std::invalid_argument);
}

}  // namespace
}  // namespace mmh::navigation
