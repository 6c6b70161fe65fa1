// The avoidance controller on hand-made maps and a hand-integrated unicycle, without the loop: a
// box on the path is passed on its open side with FCL's own distance above the safety margin and
// the path rejoined; a wall across the aisle stops the robot short of it and ends `blocked`; a
// detour whose tail rejoins the path beside a second obstacle is held to the path's own rule.
#include "mmh/navigation/avoidance_controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <optional>

#include "mmh/common/geometry.hpp"

namespace mmh::navigation {
namespace {

constexpr double kCell = 0.05;
constexpr double kDt = 0.05;

AvoidanceOptions options() {
  AvoidanceOptions o;
  o.poh.sectors = 72;
  o.poh.window_m = 3.0;
  o.poh.robot_radius_m = 0.30;
  o.poh.safety_m = 0.05;
  o.robot_half_width_m = 0.30;
  o.front_edge_x_m = 0.40;
  o.corridor_half_width_m = 0.32;
  o.max_detour_offset_m = 1.2;
  return o;
}

mapping::Footprint footprint() { return {0.80, 0.60, 0.80, 0.0}; }

/// A straight path along x through marks 0.6 m apart (frame O).
PathCurve straightPath() {
  std::vector<PathKnot> k;
  for (int i = 0; i < 16; ++i) k.push_back({{0.6 * i, 0.0}, 0.0});
  return PathCurve(k, 0.5, 2.0);
}

/// Maps the floor rectangle as obstacle feet seen twice (confirmed: log-odds above 1.5).
void addBox(mapping::ObstacleMap* map, double x0, double x1, double y0, double y1) {
  std::vector<mapping::FloorRay> rays;
  for (double x = x0 + 0.5 * kCell; x < x1; x += kCell) {
    for (double y = y0 + 0.5 * kCell; y < y1; y += kCell) {
      rays.push_back({{x, y}, {x, y}, true});
    }
  }
  map->insertFloorRays(rays);
  map->insertFloorRays(rays);
}

/// Drives a unicycle from X_OB by the controller's commands along the path until `stop` or
/// max_s; returns the last command.
struct Drive {
  std::vector<AvoidanceEvent> events;
  double min_fcl_distance_m = 1e9;  ///< FCL's distance from the footprint to the map, per pose
  double max_lateral_m = 0.0;
  Pose2 X_OB;
  AvoidanceCommand last;
};

/// The goal ring the path ends at, as the station approach knows it once the ring is identified.
struct Goal {
  Eigen::Vector2d p_O{0, 0};
  double stop_short_m = 0.0;  ///< the base's origin stops this far before it along the path
};

/// Called before each cycle (a map that changes as the robot drives).
using EachCycle = std::function<void(double t_s, const Pose2& X_OB)>;

Drive drive(AvoidanceController* c, const mapping::ObstacleMap& map, const PathCurve& path,
            Pose2 X_OB, double max_s, const std::optional<Goal>& goal = std::nullopt,
            const EachCycle& each = nullptr) {
  Drive d;
  double s_hint = -1.0;
  for (double t = 0.0; t < max_s; t += kDt) {
    if (each) each(t, X_OB);
    AvoidanceInput in;
    in.t_s = t;
    in.X_OB = X_OB;
    in.tracked = &path;
    in.track = followCurve(path, X_OB, &s_hint, PathTrackerOptions{});
    in.tracked_s_m = s_hint;
    in.map = &map;
    if (goal) {
      in.goal_known = true;
      in.goal_O = goal->p_O;
      in.stop_short_m = goal->stop_short_m;
      // The approach stops the base at the stop point (along its heading).
      if ((goal->p_O - Eigen::Vector2d(X_OB.x, X_OB.y))
              .dot(Eigen::Vector2d(std::cos(X_OB.yaw), std::sin(X_OB.yaw))) <= goal->stop_short_m) {
        break;
      }
    }
    d.last = c->update(in);
    if (d.last.event != AvoidanceEvent::kNone) d.events.push_back(d.last.event);
    if (d.last.event == AvoidanceEvent::kBlocked) break;
    const double v = d.last.track.v_mps, w = d.last.track.omega_radps;
    X_OB = {X_OB.x + v * kDt * std::cos(X_OB.yaw), X_OB.y + v * kDt * std::sin(X_OB.yaw),
            X_OB.yaw + w * kDt};
    const auto check = map.checkFootprint({{X_OB.x, X_OB.y, X_OB.yaw}}, footprint(), 0.05, true);
    d.min_fcl_distance_m =
        std::min(d.min_fcl_distance_m, check.collision ? 0.0 : check.min_distance_m);
    d.max_lateral_m = std::max(d.max_lateral_m, std::abs(X_OB.y));
  }
  d.X_OB = X_OB;
  return d;
}

TEST(AvoidanceController, AnEmptyMapLeavesTheTrackersCommandAndTheWholeWindowFree) {
  mapping::ObstacleMap map;
  AvoidanceController c(options(), PathTrackerOptions{}, footprint(), kCell);
  const PathCurve path = straightPath();
  AvoidanceInput in;
  in.X_OB = {1.0, 0.0, 0.0};
  in.tracked = &path;
  in.tracked_s_m = path.project({1.0, 0.0}).at.s_m;
  in.map = &map;
  in.track.v_mps = 0.3;
  in.track.omega_radps = 0.01;
  const AvoidanceCommand out = c.update(in);
  EXPECT_EQ(out.event, AvoidanceEvent::kNone);
  EXPECT_DOUBLE_EQ(out.track.v_mps, 0.3);
  EXPECT_DOUBLE_EQ(out.track.omega_radps, 0.01);
  EXPECT_DOUBLE_EQ(out.free_ahead_m, 3.0);
  EXPECT_FALSE(out.on_detour);
  EXPECT_TRUE(std::isnan(out.vfh_direction_B_rad));
}

TEST(AvoidanceController, ABoxOnThePathIsPassedOnItsOpenSideAndThePathRejoined) {
  // A 0.3 x 0.3 m box 2 m ahead, reaching 0.2 m right of the centreline and 0.1 m left: the left
  // side is the shorter way round.
  mapping::ObstacleMap map;
  addBox(&map, 3.0, 3.3, -0.20, 0.10);
  AvoidanceController c(options(), PathTrackerOptions{}, footprint(), kCell);
  const Drive d = drive(&c, map, straightPath(), {1.0, 0.0, 0.0}, 40.0);
  ASSERT_GE(d.events.size(), 2u);
  EXPECT_EQ(d.events.front(), AvoidanceEvent::kDetourPlanned);
  EXPECT_EQ(d.events.back(), AvoidanceEvent::kRejoined);
  ASSERT_EQ(c.detours().size(), 1u);
  EXPECT_GT(c.detours().front().direction_B_rad, 0.0);  // to the left
  // FCL's own distance from the footprint to the mapped box stayed above the safety distance
  // (less a cell's half diagonal for the poses between checks), and the robot passed it.
  EXPECT_GT(d.min_fcl_distance_m, 0.05 - 0.5 * kCell * std::sqrt(2.0));
  EXPECT_GT(d.X_OB.x, 4.0);
  EXPECT_LT(std::abs(d.X_OB.y), 0.03);  // back on the path
  // Out far enough to pass: half the width + the safety distance beside the box's left edge.
  EXPECT_GT(d.max_lateral_m, 0.10 + 0.30 + 0.05);
}

TEST(AvoidanceController, AWallAcrossTheAisleStopsTheRobotShortOfItThenBlocked) {
  mapping::ObstacleMap map;
  addBox(&map, 2.5, 2.6, -1.6, 1.6);
  AvoidanceOptions o = options();
  o.blocked_after_s = 2.0;
  AvoidanceController c(o, PathTrackerOptions{}, footprint(), kCell);
  const Drive d = drive(&c, map, straightPath(), {1.0, 0.0, 0.0}, 60.0);
  ASSERT_FALSE(d.events.empty());
  EXPECT_EQ(d.events.back(), AvoidanceEvent::kBlocked);
  EXPECT_TRUE(c.detours().empty());
  // The front edge (0.4 m ahead of B) stopped before the wall, at most the stop margin plus a
  // cell short of it.
  const double gap = 2.5 - (d.X_OB.x + 0.4);
  EXPECT_GT(gap, 0.0);
  EXPECT_LT(gap, o.stop_margin_m + 2 * kCell);
  EXPECT_NEAR(d.last.track.v_mps, 0.0, 1e-3);
}

TEST(AvoidanceController, TheMapPohIsTheControllersHistogram) {
  // A cell 0.6 m straight ahead: sector 0 is closed below tau, the choice turns off it; a cell
  // 2.9 m ahead is beyond tau_high and leaves it open.
  const AvoidanceOptions o = options();
  const PohDecision near = pohAt({{0.6, 0.0}}, kCell, o, 0.3);
  const PohDecision far = pohAt({{2.9, 0.0}}, kCell, o, 0.3);
  ASSERT_EQ(near.open.size(), 72u);
  EXPECT_EQ(near.open.front(), 0);
  EXPECT_EQ(far.open.front(), 1);
  ASSERT_TRUE(near.direction_B_rad);
  EXPECT_GT(std::abs(*near.direction_B_rad), deg2rad(10.0));
  ASSERT_TRUE(far.direction_B_rad);
  EXPECT_NEAR(*far.direction_B_rad, 0.0, 1e-9);
  // tau: the stopping distance at 0.3 m/s (0.18 m) plus the margin, from the front edge.
  EXPECT_NEAR(
      near.thresholds.tau_m,
      0.3 * 0.3 / (2 * o.decel_mps2) + o.tau_margin_m + o.front_edge_x_m - o.poh.robot_radius_m,
      0.02);
}

}  // namespace
}  // namespace mmh::navigation

namespace mmh::navigation {
namespace {

TEST(AvoidanceController, ADetourRejoiningThePathBesideASecondObstacleIsHeldToThePathsRule) {
  // The path runs at y = 0.02; a box on it at x 3.0-3.3, and past it a drum's mapped cells left
  // of the path (y 0.35-0.50, x 4.85-5.15): their centres lie outside the path's corridor (0.32 m
  // from the path), their edges 0.03 m from the footprint driving on it, within the 0.05 m safety
  // distance. The robot follows that path past them; the detour round the box rejoins it there.
  std::vector<PathKnot> k;
  for (int i = 0; i < 16; ++i) k.push_back({{0.6 * i, 0.02}, 0.0});
  const PathCurve path(k, 0.5, 2.0);
  mapping::ObstacleMap map;
  addBox(&map, 3.0, 3.3, -0.20, 0.10);
  addBox(&map, 4.85, 5.15, 0.35, 0.50);
  AvoidanceController c(options(), PathTrackerOptions{}, footprint(), kCell);
  const Drive d = drive(&c, map, path, {1.0, 0.02, 0.0}, 40.0);
  ASSERT_FALSE(d.events.empty());
  ASSERT_EQ(c.detours().size(), 1u);
  const Eigen::Vector2d rejoin = c.detours().front().points_O.back();
  const auto at_rejoin =
      map.checkFootprint({{rejoin.x(), rejoin.y(), 0.0}}, footprint(), 0.05, true);
  // The whole-curve safety test refused every detour here (the robot stood at the box until
  // `blocked`): its tail, driving on the path, comes 0.03 m from the drum's cells (FCL).
  EXPECT_GT(at_rejoin.min_distance_m, 0.0);
  EXPECT_LT(at_rejoin.min_distance_m, 0.05);
  EXPECT_EQ(d.events.front(), AvoidanceEvent::kDetourPlanned);
  EXPECT_EQ(d.events.back(), AvoidanceEvent::kRejoined);
  // Past both without touching either (FCL at every pose), back on the path.
  EXPECT_GT(d.min_fcl_distance_m, 0.02);
  EXPECT_GT(d.X_OB.x, 6.0);
  EXPECT_LT(std::abs(d.X_OB.y - 0.02), 0.03);
}

TEST(AvoidanceController, WithTheGoalKnownADetourRejoinsBeforeTheStopPointOrTheRobotWaitsShort) {
  // The goal's ring at x 5.0, the base's origin stopping 0.95 m before it (x 4.05, its front edge
  // at 4.45). A box at x 3.2-3.5: any detour round it rejoins past the stop point (0.3 m past the
  // box and at least 0.8 m on), where the approach would stop the robot beside the path; none is
  // planned and the robot stops short of the box (it waits for it to go, then `blocked`).
  const Goal goal{{5.0, 0.0}, 0.95};
  mapping::ObstacleMap late;
  addBox(&late, 3.2, 3.5, -0.20, 0.10);
  AvoidanceOptions o = options();
  o.blocked_after_s = 2.0;
  AvoidanceController c(o, PathTrackerOptions{}, footprint(), kCell);
  const Drive d = drive(&c, late, straightPath(), {1.0, 0.0, 0.0}, 40.0, goal);
  EXPECT_TRUE(c.detours().empty());
  ASSERT_FALSE(d.events.empty());
  EXPECT_EQ(d.events.back(), AvoidanceEvent::kBlocked);
  EXPECT_LT(d.max_lateral_m, 0.03);
  EXPECT_LT(d.X_OB.x + 0.40, 3.2);  // the front edge short of the box
  EXPECT_GT(d.min_fcl_distance_m, 0.05);
  // Not knowing the goal, the same box is passed on a detour.
  AvoidanceController unknown(o, PathTrackerOptions{}, footprint(), kCell);
  const Drive u = drive(&unknown, late, straightPath(), {1.0, 0.0, 0.0}, 40.0);
  ASSERT_FALSE(u.events.empty());
  EXPECT_EQ(u.events.front(), AvoidanceEvent::kDetourPlanned);
  // A box at x 1.9-2.2 leaves room: the detour rejoins before the stop point, and the robot
  // stands there on the path.
  mapping::ObstacleMap early;
  addBox(&early, 1.9, 2.2, -0.20, 0.10);
  AvoidanceController e(o, PathTrackerOptions{}, footprint(), kCell);
  const Drive r = drive(&e, early, straightPath(), {0.4, 0.0, 0.0}, 40.0, goal);
  ASSERT_EQ(e.detours().size(), 1u);
  EXPECT_LT(e.detours().front().points_O.back().x(), 4.05 - 0.1 + 0.03);
  EXPECT_EQ(r.events.back(), AvoidanceEvent::kRejoined);
  EXPECT_GT(r.X_OB.x, 4.0);
  EXPECT_LT(std::abs(r.X_OB.y), 0.01);
  EXPECT_GT(r.min_fcl_distance_m, 0.05 - 0.5 * kCell * std::sqrt(2.0));
}

TEST(AvoidanceController, CellsPastWhereTheFrontWillStandAtTheStopDoNotHoldTheRobot) {
  // Cells between the stopped robot's front edge (x 4.45, safety 0.05 m) and the ring (x 5.0):
  // a person's, on the ring. The robot drives on to its stop point at the tracker's speed.
  mapping::ObstacleMap map;
  addBox(&map, 4.55, 4.85, -0.20, 0.10);
  AvoidanceController c(options(), PathTrackerOptions{}, footprint(), kCell);
  const PathCurve path = straightPath();
  AvoidanceInput in;
  in.X_OB = {3.0, 0.0, 0.0};
  in.tracked = &path;
  in.tracked_s_m = path.project({3.0, 0.0}).at.s_m;
  in.map = &map;
  in.track.v_mps = 0.3;
  in.goal_known = true;
  in.goal_O = Eigen::Vector2d(5.0, 0.0);
  in.stop_short_m = 0.95;
  const AvoidanceCommand out = c.update(in);
  EXPECT_EQ(out.event, AvoidanceEvent::kNone);
  EXPECT_DOUBLE_EQ(out.track.v_mps, 0.3);
  EXPECT_FALSE(out.on_detour);
  // Without the goal the same cells are in the corridor: a detour.
  AvoidanceController free(options(), PathTrackerOptions{}, footprint(), kCell);
  in.goal_known = false;
  in.goal_O.reset();
  EXPECT_EQ(free.update(in).event, AvoidanceEvent::kDetourPlanned);
}

TEST(AvoidanceController, ADetourRoundCellsSeenFreeAgainGoesBackToThePathAtOnce) {
  // A person's cells on the path at x 3.0-3.3, the detour planned round them; once the robot is
  // out beside the path (0.2 m), the camera sees that floor free (the person walked on): the
  // robot goes back to the path at once, before it is past where the cells were (3.6 m, where a
  // detour round a box may start back); round cells that stay it rejoins past 4 m.
  const auto backOnThePathAtX = [](bool seen_free) {
    mapping::ObstacleMap map;
    addBox(&map, 3.0, 3.3, -0.20, 0.10);
    std::vector<mapping::FloorRay> free_rays;
    for (double y = -0.3; y <= 0.3; y += 0.5 * kCell)
      free_rays.push_back({{2.8, y}, {3.6, y}, false});
    bool out = false;
    double back_at_x = -1.0;
    AvoidanceController c(options(), PathTrackerOptions{}, footprint(), kCell);
    const auto each = [&](double, const Pose2& X_OB) {
      if (!out && X_OB.y > 0.2) {
        out = true;
        if (seen_free) {
          for (int i = 0; i < 12; ++i) map.insertFloorRays(free_rays);
          EXPECT_FALSE(map.checkFootprint({{3.15, 0.0, 0.0}}, footprint(), 0.0, false).collision);
        }
      }
      if (out && back_at_x < 0.0 && std::abs(X_OB.y) < 0.03) back_at_x = X_OB.x;
    };
    const Drive d = drive(&c, map, straightPath(), {1.0, 0.0, 0.0}, 40.0, std::nullopt, each);
    EXPECT_TRUE(out);
    EXPECT_EQ(d.events.front(), AvoidanceEvent::kDetourPlanned);
    EXPECT_EQ(d.events.back(), AvoidanceEvent::kRejoined);
    EXPECT_LT(std::abs(d.X_OB.y), 0.03);
    return back_at_x;
  };
  const double gone = backOnThePathAtX(true), stays = backOnThePathAtX(false);
  EXPECT_GT(gone, 0.0);
  EXPECT_LT(gone, 3.6);
  EXPECT_GT(stays, 4.0);
}

}  // namespace
}  // namespace mmh::navigation

namespace mmh::navigation {
namespace {

/// The distances the robot backed up, one per back-up, driving `c` at a wall 2.5 m ahead with the
/// floor `blind_m` before the front edge unseen (the wall's cells there count as unseen floor).
std::vector<double> backUps(AvoidanceController* c, const mapping::ObstacleMap& map) {
  const PathCurve path = straightPath();
  Pose2 X_OB{1.0, 0.0, 0.0};
  double s_hint = -1.0;
  std::vector<double> backed;
  std::optional<Pose2> from;
  for (double t = 0.0; t < 120.0; t += kDt) {
    AvoidanceInput in;
    in.t_s = t;
    in.X_OB = X_OB;
    in.tracked = &path;
    in.track = followCurve(path, X_OB, &s_hint, PathTrackerOptions{});
    in.tracked_s_m = s_hint;
    in.map = &map;
    in.blind_m = 0.5;
    const AvoidanceCommand out = c->update(in);
    if (out.event == AvoidanceEvent::kBlocked) break;
    if (out.event == AvoidanceEvent::kBackUp) from = X_OB;
    if (from && out.track.v_mps >= 0.0 && std::hypot(X_OB.x - from->x, X_OB.y - from->y) > 0.01) {
      backed.push_back(std::hypot(X_OB.x - from->x, X_OB.y - from->y));
      from.reset();
    }
    const double v = out.track.v_mps, w = out.track.omega_radps;
    X_OB = {X_OB.x + v * kDt * std::cos(X_OB.yaw), X_OB.y + v * kDt * std::sin(X_OB.yaw),
            X_OB.yaw + w * kDt};
  }
  return backed;
}

TEST(AvoidanceController, ABackUpOutOfAHoldEndsShortOfWhatTheMapHoldsBehindNotOfWhatIsAhead) {
  // The robot at the origin (rear edge at x = -0.4); a box 0.1 m ahead of its front edge and a
  // box beside it (0.1 m off its side) are not in the way back. A crate whose face is 0.7 m
  // behind the rear edge is: the back-up ends safety_m (0.05 m) short of it, within half a cell.
  const AvoidanceOptions o = options();
  AvoidanceController c(o, PathTrackerOptions{}, footprint(), kCell);
  const auto aheadAndBeside = [](mapping::ObstacleMap* m) {
    addBox(m, 0.5, 0.7, -0.5, 0.5);
    addBox(m, -0.2, 0.3, 0.4, 0.6);
  };
  mapping::ObstacleMap ahead;
  aheadAndBeside(&ahead);
  EXPECT_DOUBLE_EQ(c.backUp(ahead, {0.0, 0.0, 0.0}, 1.2, 0.1), 1.2);
  mapping::ObstacleMap behind;
  aheadAndBeside(&behind);
  addBox(&behind, -1.4, -1.1, -0.4, 0.4);
  const double backed = c.backUp(behind, {0.0, 0.0, 0.0}, 1.2, 0.1);
  EXPECT_NEAR(backed, 0.7 - o.poh.safety_m, 0.5 * kCell + 1e-9);
  // FCL: the footprint backed that far keeps the safety distance from the crate.
  const auto end = behind.checkFootprint({{-backed, 0.0, 0.0}}, footprint(), 0.0, true);
  EXPECT_FALSE(end.collision);
  // Turned 90 deg, the same crate is beside the way back; one 0.08 m behind leaves no room.
  EXPECT_DOUBLE_EQ(c.backUp(behind, {0.0, 0.0, 0.5 * M_PI}, 1.2, 0.1), 1.2);
  mapping::ObstacleMap close;
  aheadAndBeside(&close);
  addBox(&close, -0.6, -0.48, -0.4, 0.4);
  EXPECT_DOUBLE_EQ(c.backUp(close, {0.0, 0.0, 0.0}, 1.2, 0.1), 0.0);
}

TEST(AvoidanceController, TheSecondBackUpGoesFarEnoughForADetourWhereTheMapIsClearBehind) {
  // A wall across the aisle at x = 2.5: the robot stops with its front edge ~0.1 m short, on
  // floor the camera cannot see (0.5 m): the first back-up shows it (0.5 - 0.1 + two cells), the
  // second goes backup_room_m (1.5 m)...
  AvoidanceOptions o = options();
  o.blocked_after_s = 2.0;
  o.backups = 2;
  o.backup_room_m = 1.5;
  mapping::ObstacleMap open;
  addBox(&open, 2.5, 2.6, -1.6, 1.6);
  AvoidanceController c(o, PathTrackerOptions{}, footprint(), kCell);
  const std::vector<double> d = backUps(&c, open);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_NEAR(d[0], 0.5 - o.stop_margin_m + 2 * kCell, 0.06);
  EXPECT_NEAR(d[1], 1.5, 0.03);
  // ... unless the map holds something behind: a crate whose front face is 1.0 m behind the
  // stop's rear edge. The second back-up (from the stop again: the first one's floor seen, the
  // robot drove up to the wall once more) ends the safety distance short of it.
  mapping::ObstacleMap behind;
  addBox(&behind, 2.5, 2.6, -1.6, 1.6);
  const double stop_rear_x = 2.5 - o.stop_margin_m - 0.8;  // about where the rear edge stops
  addBox(&behind, stop_rear_x - 1.0 - 0.3, stop_rear_x - 1.0, -0.5, 0.5);
  AvoidanceController c2(o, PathTrackerOptions{}, footprint(), kCell);
  const std::vector<double> d2 = backUps(&c2, behind);
  ASSERT_EQ(d2.size(), 2u);
  EXPECT_NEAR(d2[1], 1.0 - o.poh.safety_m, 0.04);
  // The crate stays clear of the footprint by the safety distance (FCL) at the farthest pose.
  const auto at_end =
      behind.checkFootprint({{stop_rear_x + 0.4 - d2[1], 0.0, 0.0}}, footprint(), 0.0, true);
  EXPECT_GT(at_end.min_distance_m, o.poh.safety_m - 0.04);
}

}  // namespace
}  // namespace mmh::navigation
