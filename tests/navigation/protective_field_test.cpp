// The protective field on hand-made feet: its reach is the stopping distance computed by hand,
// a foot just inside it (ahead, or on the arc the robot turns along) stops the robot, one just
// outside or beside it does not, and a robot that stands or backs up has no field ahead.
#include "mmh/navigation/protective_field.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "mmh/common/error.hpp"

namespace mmh::navigation {
namespace {

ProtectiveFieldOptions options() {
  ProtectiveFieldOptions o;
  o.brake_decel_mps2 = 0.8;
  o.reaction_s = 0.15;
  o.margin_m = 0.05;
  o.side_margin_m = 0.02;
  o.min_feet = 1;
  return o;
}

/// An outline from x = -0.40 to +0.50 (the tool 10 cm before the base), 0.60 wide.
mapping::Footprint outline() { return {0.90, 0.60, 0.80, 0.05}; }

TEST(ProtectiveField, ReachIsTheDistanceDrivenBeforeBrakingPlusTheBrakingDistanceAndTheMargin) {
  const ProtectiveField f(options(), outline());
  // 0.4 m/s: 0.4 * 0.15 + 0.16 / 1.6 + 0.05 = 0.06 + 0.10 + 0.05.
  EXPECT_NEAR(f.reachM(0.4), 0.21, 1e-12);
  EXPECT_NEAR(f.reachM(0.0), 0.05, 1e-12);
  EXPECT_NEAR(f.reachM(-0.2), 0.05, 1e-12);  // backing up: no speed ahead
}

TEST(ProtectiveField, AFootJustInsideTheReachAheadStopsTheRobotAndOneJustBeyondDoesNot) {
  const ProtectiveField f(options(), outline());
  const double front = 0.50, reach = f.reachM(0.4);
  // The outline is swept in 2 cm steps: the last pose is the reach itself.
  EXPECT_TRUE(f.intrusion({{front + reach - 0.005, 0.0}}, 0.4, 0.0));
  EXPECT_FALSE(f.intrusion({{front + reach + 0.005, 0.0}}, 0.4, 0.0));
  // Beside the field: the half width 0.30 plus the 0.02 side margin.
  EXPECT_TRUE(f.intrusion({{front + 0.1, 0.315}}, 0.4, 0.0));
  EXPECT_FALSE(f.intrusion({{front + 0.1, 0.325}}, 0.4, 0.0));
  EXPECT_FALSE(f.intrusion({{front + 0.1, -0.325}}, 0.4, 0.0));
}

TEST(ProtectiveField, ARobotThatStandsOrBacksUpHasNoFieldAhead) {
  const ProtectiveField f(options(), outline());
  EXPECT_FALSE(f.intrusion({{0.52, 0.0}}, 0.0, 0.0));
  EXPECT_FALSE(f.intrusion({{0.52, 0.0}}, -0.3, 0.0));
  ProtectiveFieldOptions off = options();
  off.enabled = false;
  EXPECT_FALSE(ProtectiveField(off, outline()).intrusion({{0.52, 0.0}}, 0.4, 0.0));
}

TEST(ProtectiveField, OnAnArcTheFieldFollowsTheTurn) {
  const ProtectiveField f(options(), outline());
  // Turning left at 0.4 m/s and 0.8 rad/s (curvature 2/m): after the reach s the base stands at
  // (sin(2s)/2, (1 - cos(2s))/2), turned by 2s. A point 1 cm inside that pose's front-left corner
  // (0.50, 0.32) is in the arc's field and, 0.53 m to the left, not in the straight one.
  const double s = f.reachM(0.4), th = 2.0 * s;
  const Eigen::Vector2d pose(std::sin(th) / 2.0, (1.0 - std::cos(th)) / 2.0);
  const Eigen::Vector2d corner(0.49, 0.31);
  const Eigen::Vector2d p =
      pose + Eigen::Vector2d(std::cos(th) * corner.x() - std::sin(th) * corner.y(),
                             std::sin(th) * corner.x() + std::cos(th) * corner.y());
  EXPECT_GT(p.y(), 0.5);
  EXPECT_TRUE(f.intrusion({p}, 0.4, 0.8));
  EXPECT_FALSE(f.intrusion({p}, 0.4, 0.0));
  // Straight ahead of the front's right corner within the reach: the straight field holds it;
  // the left turn takes the right edge away from it (worked through by hand: where the swept
  // front passes x = 0.70 its right edge is left of y = -0.31).
  const Eigen::Vector2d ahead_right(0.50 + s - 0.01, -0.31);
  EXPECT_TRUE(f.intrusion({ahead_right}, 0.4, 0.0));
  EXPECT_FALSE(f.intrusion({ahead_right}, 0.4, 0.8));
}

TEST(ProtectiveField, ItTripsOnMinFeetInsideNotOnASpeck) {
  ProtectiveFieldOptions o = options();
  o.min_feet = 3;
  const ProtectiveField f(o, outline());
  const std::vector<Eigen::Vector2d> two = {{0.55, 0.0}, {0.56, 0.01}, {0.9, 0.0}};
  EXPECT_FALSE(f.intrusion(two, 0.4, 0.0));  // two inside, one beyond the reach
  std::vector<Eigen::Vector2d> three = two;
  three.emplace_back(0.60, -0.1);
  const auto hit = f.intrusion(three, 0.4, 0.0);
  ASSERT_TRUE(hit);
  EXPECT_DOUBLE_EQ(hit->x(), 0.55);  // the nearest of them
}

TEST(ProtectiveField, AFootUnderTheOutlineNowIsNotAhead) {
  const ProtectiveField f(options(), outline());
  EXPECT_FALSE(f.intrusion({{0.3, 0.0}, {-0.2, 0.1}}, 0.4, 0.0));
}

// A column cut off by the image's bottom with the camera turned: its obstacle stands somewhere on
// the line of sight from the view's near edge (1.0, 0.45) back to the camera's floor point
// (0.1, 0), y = 0.5 (x - 0.1) by hand. At x = 0.6 that line is at y = 0.25, inside the field at
// 0.4 m/s (x to 0.71, |y| to 0.32); neither its near end nor the same y put ahead of the front
// edge (0.51, 0.45) is.
TEST(ProtectiveField, ACutColumnsLineOfSightSlantingIntoTheFieldTripsItWhereItsEndsDoNot) {
  const ProtectiveField f(options(), outline());
  const FootSpan sight{{1.0, 0.45}, {0.1, 0.0}, std::nullopt};
  const auto hit = f.intrusion(std::vector<FootSpan>{sight}, 0.4, 0.0);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->y(), 0.5 * (hit->x() - 0.1), 1e-9);  // a point of the line
  EXPECT_GT(hit->x(), 0.50);
  EXPECT_LE(hit->x(), 0.71 + 1e-9);
  EXPECT_FALSE(f.intrusion({{1.0, 0.45}}, 0.4, 0.0));
  EXPECT_FALSE(f.intrusion({{0.51, 0.45}}, 0.4, 0.0));
  // One span is one column: with min_feet 2 it takes two.
  ProtectiveFieldOptions o = options();
  o.min_feet = 2;
  const ProtectiveField two(o, outline());
  EXPECT_FALSE(two.intrusion(std::vector<FootSpan>{sight}, 0.4, 0.0));
  EXPECT_TRUE(two.intrusion(std::vector<FootSpan>{sight, sight}, 0.4, 0.0));
  // Explained short of the field, the column still trips it at its point straight ahead when that
  // lies in the field: both are where the obstacle may be.
  const FootSpan explained{{1.0, 0.45}, {0.8, 0.35}, Eigen::Vector2d(0.51, 0.30)};
  EXPECT_TRUE(f.intrusion(std::vector<FootSpan>{explained}, 0.4, 0.0));
  EXPECT_FALSE(
      f.intrusion(std::vector<FootSpan>{{explained.a_B, explained.b_B, std::nullopt}}, 0.4, 0.0));
}

// The span ends where a mapped cell explains the column: the first point from the near edge
// within explain_m of a cell on the line of sight (by hand: the cell (0.7, 0.3) lies on it, the
// span ends 0.0375 m before it towards the near edge), and the obstacle may stand at that cell:
// in the field, it trips it; beside the field, the column does not. A cell 0.045 m off the line,
// or one past the camera, explains nothing: the span runs to the camera.
TEST(ProtectiveField, ACutColumnsSpanEndsAtTheFirstMappedCellOnItsLineOfSight) {
  const Eigen::Vector2d near(1.0, 0.45), camera(0.1, 0.0);
  const Eigen::Vector2d u = (camera - near).normalized();
  const FootSpan s = cutColumnSpan(near, camera, {{0.7, 0.3}}, 0.0375);
  EXPECT_NEAR((s.a_B - near).norm(), 0.0, 1e-12);
  EXPECT_NEAR((s.b_B - (Eigen::Vector2d(0.7, 0.3) - 0.0375 * u)).norm(), 0.0, 1e-9);
  ASSERT_TRUE(s.ahead_B);
  EXPECT_NEAR((*s.ahead_B - Eigen::Vector2d(0.7, 0.3)).norm(), 0.0, 1e-12);
  const ProtectiveField field(options(), outline());
  EXPECT_FALSE(field.intrusion(std::vector<FootSpan>{{s.a_B, s.b_B, std::nullopt}}, 0.4, 0.0));
  EXPECT_TRUE(field.intrusion(std::vector<FootSpan>{s}, 0.4, 0.0));  // the cell is in the field
  // A cell 0.031 m off the line just inside the near edge, 0.46 m aside: the span ends at once
  // and the obstacle stands beside the field (a drum the robot passes).
  const FootSpan beside = cutColumnSpan(near, camera, {{0.95, 0.46}}, 0.0375);
  ASSERT_TRUE(beside.ahead_B);
  EXPECT_LT((beside.b_B - near).norm(), 0.02);
  EXPECT_FALSE(field.intrusion(std::vector<FootSpan>{beside}, 0.4, 0.0));
  const FootSpan off = cutColumnSpan(near, camera, {{0.7, 0.35}, {-0.2, -0.15}}, 0.0375);
  EXPECT_NEAR((off.b_B - camera).norm(), 0.0, 1e-12);
  EXPECT_FALSE(off.ahead_B);
  EXPECT_NEAR((cutColumnSpan(near, camera, {}, 0.0375).b_B - camera).norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace mmh::navigation

namespace mmh::navigation {
namespace {

TEST(ProtectiveField, TheBackUpOutOfAHoldIsReadAndMustComeBeforeTheHoldEndsIt) {
  const std::string base =
      "enabled: true\nbrake_decel_mps2: 0.8\nreaction_s: 0.15\nmargin_m: 0.05\n"
      "side_margin_m: 0.02\nmin_feet: 6\nclear_s: 1.0\nblocked_after_s: 10.0\n";
  const ProtectiveFieldOptions shipped =
      loadProtectiveFieldOptions(ConfigNode::loadString(base, "navigation.yaml"));
  EXPECT_EQ(shipped.back_ups, 1);  // absent: the defaults
  EXPECT_DOUBLE_EQ(shipped.back_up_after_s, 3.0);
  EXPECT_DOUBLE_EQ(shipped.back_up_m, 1.2);
  const ProtectiveFieldOptions set = loadProtectiveFieldOptions(ConfigNode::loadString(
      base + "back_ups: 2\nback_up_after_s: 4.0\nback_up_m: 0.8\n", "navigation.yaml"));
  EXPECT_EQ(set.back_ups, 2);
  EXPECT_DOUBLE_EQ(set.back_up_after_s, 4.0);
  EXPECT_DOUBLE_EQ(set.back_up_m, 0.8);
  try {
    loadProtectiveFieldOptions(
        ConfigNode::loadString(base + "back_up_after_s: 12.0\n", "navigation.yaml"));
    ADD_FAILURE() << "a back-up after the hold has ended it was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("back_up_after_s: must be shorter than blocked_after_s"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace mmh::navigation
