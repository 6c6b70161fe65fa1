// Closed-loop scenario tests: every shipped scenario, judged by the simulator's ground truth.
#include "mmh/scenario/scenario.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>

#include "mmh/navigation/avoidance.hpp"
#include "mmh/navigation/polar_histogram.hpp"
#include "mmh/scenario/campaign.hpp"
#include "mmh/scenario/faults.hpp"
#include "mmh/scenario/run.hpp"

namespace mmh::sim {
namespace {

std::string scenarioPath(const std::string& name) {
  return std::string(MMH_CONFIG_DIR) + "/scenarios/" + name + ".yaml";
}

class ShippedScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedScenario, ArrivesWithoutCollisionOnThePathAndStopsAtTheRing) {
  const Scenario sc = loadScenario(scenarioPath(GetParam()));
  const RunResult r = runScenario(sc);
  EXPECT_TRUE(r.success) << r.outcome;
  EXPECT_EQ(r.collisions, 0);
  EXPECT_LE(std::abs(r.scores.stop_error_m), 0.05);
  EXPECT_LE(std::abs(r.scores.stop_lateral_offset_m), 0.05);
  // Lateral error of the true pose from the true path, every sample. offset_start begins 0.2 m off
  // the path, so its acquisition transient is judged separately (below) and its tracking after it.
  if (GetParam() == "offset_start") {
    EXPECT_LE(r.scores.settled_rms_lateral_error_m, 0.03);
  } else {
    EXPECT_LE(r.scores.rms_lateral_error_m, 0.03);
  }
  EXPECT_GT(r.marks_seen, 8);
  RecordProperty("rms_lateral_error_m", std::to_string(r.scores.rms_lateral_error_m));
  RecordProperty("stop_error_m", std::to_string(r.scores.stop_error_m));
}

const std::vector<std::string> kShipped = {"straight",     "turn90",           "offset_start",
                                           "two_stations", "obstacles_beside", "obstacles_light"};

INSTANTIATE_TEST_SUITE_P(All, ShippedScenario, ::testing::ValuesIn(kShipped));

/// The curve scenarios: marks laid along a designated curve (`world.path`), graded against it.
const std::vector<std::string> kCurves = {"curve_s",        "curve_s_tight",    "curve_s_sparse",
                                          "curve_left_r08", "curve_sparse_r08", "curve_right_r15",
                                          "curve_bend45"};

class CurveScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(CurveScenario, FollowsTheDesignatedCurveWithinACentimetreAndSeesEveryMark) {
  const Scenario sc = loadScenario(scenarioPath(GetParam()));
  ASSERT_FALSE(sc.world.path.empty());
  const RunResult r = runScenario(sc);
  EXPECT_TRUE(r.success) << r.outcome;
  EXPECT_EQ(r.collisions, 0);
  EXPECT_EQ(r.strips_unseen, 0);
  // The true base origin's distance from the designated curve, after the first metre: within
  // twice the README's curve table (this run, on config/plant.yaml's plant: RMS / max mm).
  const std::map<std::string, std::pair<double, double>> readme = {
      {"curve_s", {7.3, 16.0}},          {"curve_s_tight", {9.3, 16.2}},
      {"curve_s_sparse", {9.2, 16.0}},   {"curve_left_r08", {8.8, 14.8}},
      {"curve_sparse_r08", {6.8, 15.3}}, {"curve_right_r15", {6.3, 15.9}},
      {"curve_bend45", {8.3, 17.1}}};
  const auto [rms_mm, max_mm] = readme.at(GetParam());
  EXPECT_LE(r.scores.rms_lateral_error_after_1m_m, 2e-3 * rms_mm);
  EXPECT_LE(r.scores.max_lateral_error_after_1m_m, 2e-3 * max_mm);
  EXPECT_LE(std::abs(r.scores.stop_error_m), 0.05);
  RecordProperty("rms_after_1m_m", std::to_string(r.scores.rms_lateral_error_after_1m_m));
  RecordProperty("max_after_1m_m", std::to_string(r.scores.max_lateral_error_after_1m_m));
}

INSTANTIATE_TEST_SUITE_P(All, CurveScenario, ::testing::ValuesIn(kCurves));

TEST(CurveScenarios, ThePapersRaysAndAFixedCameraCutTheSCurveWhereTheCurveDoesNot) {
  const Scenario sc = loadScenario(scenarioPath("curve_s"));
  const RunResult curve = runScenario(sc);
  const RunResult rays =
      runScenario(withNavigationFile(sc, std::string(MMH_CONFIG_DIR) + "/navigation_paper.yaml"));
  EXPECT_EQ(rays.collisions, 0);
  // Following each mark's ray means following chords: several times the curve's error.
  EXPECT_GT(rays.scores.rms_lateral_error_after_1m_m,
            2.0 * curve.scores.rms_lateral_error_after_1m_m);
  EXPECT_GT(rays.scores.max_lateral_error_after_1m_m, 0.03);
}

/// Obstacles on the path (the vision VFH, §III.D): each is passed on a detour and the path
/// rejoined.
class ObstacleScenario : public ::testing::TestWithParam<std::string> {};

int detoursOf(const RunResult& r) {
  return static_cast<int>(
      std::count_if(r.mode_switches.begin(), r.mode_switches.end(),
                    [](const auto& s) { return s.to == mission::Mode::kAvoid; }));
}

TEST_P(ObstacleScenario, DetoursWithFiveCentimetresClearanceAndRejoinsThePath) {
  const RunResult r = runScenario(loadScenario(scenarioPath(GetParam())));
  EXPECT_TRUE(r.success) << r.outcome;
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GE(r.scores.min_clearance_m, 0.05);  // true clearance, FCL against the simulator's solids
  ASSERT_GE(r.scores.obstacles_on_path, 1);
  EXPECT_EQ(detoursOf(r), 1);       // one detour: the obstacle beside the path causes no switch
  EXPECT_GE(r.detours.size(), 1u);  // each planned detour is kept for the plots
  // Back on the path: true lateral error under 3 cm from 1.5 m past the last obstacle on it.
  EXPECT_LE(r.scores.max_lateral_error_past_obstacles_m, 0.03);
  EXPECT_LE(std::abs(r.scores.stop_error_m), 0.05);
  RecordProperty("min_clearance_m", std::to_string(r.scores.min_clearance_m));
  RecordProperty("max_lateral_error_past_m",
                 std::to_string(r.scores.max_lateral_error_past_obstacles_m));
}

const std::vector<std::string> kObstacles = {"obstacle_on_path", "obstacle_hides_marks"};
INSTANTIATE_TEST_SUITE_P(All, ObstacleScenario, ::testing::ValuesIn(kObstacles));

/// Flaps of the VFH's chosen opening: the side of `p_O` the chosen direction passes (left or
/// right) switching A -> B -> A within 2 s counts one.
int flaps(const RunResult& r, const Eigen::Vector2d& p_O, bool single_threshold) {
  std::vector<std::pair<double, int>> sides;  // a new entry at each change of side
  for (const RunSample& s : r.samples) {
    const double dir =
        single_threshold ? s.cycle.vfh_direction_single_B_rad : s.cycle.vfh_direction_B_rad;
    if (std::isnan(dir)) continue;
    const Pose2& X = s.cycle.X_OB;
    const Eigen::Vector2d u(std::cos(X.yaw + dir), std::sin(X.yaw + dir));
    const Eigen::Vector2d to_p = p_O - Eigen::Vector2d(X.x, X.y);
    if (to_p.norm() < 0.3 || X.x > p_O.x()) continue;                     // beside or past it
    const int side = u.x() * to_p.y() - u.y() * to_p.x() > 0.0 ? -1 : 1;  // +1: passes left
    if (sides.empty() || sides.back().second != side) sides.push_back({s.t_s, side});
  }
  int n = 0;
  for (std::size_t i = 2; i < sides.size(); ++i) {
    if (sides[i].second == sides[i - 2].second && sides[i].first - sides[i - 1].first <= 2.0) ++n;
  }
  return n;
}

TEST(ObstacleScenarios, TheNarrowOpeningIsPassedWithClearanceAndTheChoiceNeverFlaps) {
  const Scenario sc = loadScenario(scenarioPath("obstacle_narrow_opening"));
  const RunResult r = runScenario(sc);
  EXPECT_TRUE(r.success) << r.outcome;
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GE(r.scores.min_clearance_m, 0.05);
  EXPECT_LE(std::abs(r.scores.stop_error_m), 0.05);
  // The VFH's choice, every cycle, passes the left box on one side only (no A -> B -> A).
  const Solid* box = nullptr;
  for (const Solid& so : sc.world.solids) box = so.name == "box_left" ? &so : box;
  ASSERT_NE(box, nullptr);
  const Eigen::Vector2d p_O = r.X_WO.inverse().apply({box->X_WS.x, box->X_WS.y});
  EXPECT_EQ(flaps(r, p_O, false), 0);
  RecordProperty("flaps_single_threshold", flaps(r, p_O, true));
  RecordProperty("min_clearance_m", std::to_string(r.scores.min_clearance_m));
}

/// The same scene's obstacles as map cells, the robot driving up to the opening, the feet of every
/// frame jittered by 2 cm (the map's noise): the binary POH with one threshold flickers where the
/// opening's free distance crosses tau, and the choice flaps between the opening and the detour
/// round the left box; eq. (8)'s band holds it.
TEST(ObstacleScenarios, OnTheNarrowOpeningOneThresholdFlapsAndTheSchmittTriggerDoesNot) {
  const Scenario sc = loadScenario(scenarioPath("obstacle_narrow_opening"));
  std::vector<Eigen::Vector2d> cells;
  {
    std::set<std::pair<long, long>> keys;
    for (const Solid& so : sc.world.solids) {
      if (so.is_station) continue;
      const double hx = 0.5 * so.size_m.x(), hy = 0.5 * so.size_m.y();
      for (double t = -1.0; t <= 1.0; t += 0.005) {
        for (const Eigen::Vector2d& q :
             {Eigen::Vector2d(t * hx, hy), Eigen::Vector2d(t * hx, -hy),
              Eigen::Vector2d(hx, t * hy), Eigen::Vector2d(-hx, t * hy)}) {
          const Eigen::Vector2d w = so.X_WS.apply(q);
          keys.insert({static_cast<long>(std::floor(w.x() / 0.05)),
                       static_cast<long>(std::floor(w.y() / 0.05))});
        }
      }
    }
    for (const auto& k : keys)
      cells.push_back({(static_cast<double>(k.first) + 0.5) * 0.05,
                       (static_cast<double>(k.second) + 0.5) * 0.05});
  }
  const navigation::AvoidanceOptions& o = sc.robot.navigation.avoidance;
  const auto th =
      navigation::avoidanceThresholds(o, sc.robot.navigation.tracking.steering.v_max_mps);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.02);
  navigation::SchmittHistogram schmitt, single;
  std::optional<double> prev_schmitt, prev_single;
  // Through the opening (0) or round the left box (+1) or the right one (-1), per update.
  std::vector<std::pair<double, int>> seq_schmitt, seq_single;
  const auto sideOf = [&](double dir, double x) {
    const double inner = std::atan2(0.36, 3.5 - x);  // the boxes' inner edges
    return std::abs(dir) < inner ? 0 : (dir > 0 ? 1 : -1);
  };
  const auto push = [](std::vector<std::pair<double, int>>* seq, double t, int side) {
    if (seq->empty() || seq->back().second != side) seq->push_back({t, side});
  };
  for (int k = 0; k < 100; ++k) {  // 0.4 m/s at 30 Hz from 2.0 m to 3.3 m
    const double x = 2.0 + k * 0.4 / 30.0, t = k / 30.0;
    std::vector<Eigen::Vector2d> cells_B;
    for (const auto& c : cells) cells_B.push_back({c.x() - x + noise(rng), c.y() + noise(rng)});
    const auto free = navigation::polarFreeDistance(cells_B, 0.05, o.poh);
    const auto cs = navigation::chooseDirection(
        navigation::openSectors(schmitt.update(free, th.high_m, th.low_m)), o.poh.sectors, 0.0, 0.0,
        prev_schmitt, o.choice);
    const auto c1 = navigation::chooseDirection(
        navigation::openSectors(single.update(free, th.tau_m, th.tau_m)), o.poh.sectors, 0.0, 0.0,
        prev_single, o.choice);
    if (cs) push(&seq_schmitt, t, sideOf(*cs, x));
    if (c1) push(&seq_single, t, sideOf(*c1, x));
    prev_schmitt = cs;
    prev_single = c1;
  }
  const auto countFlaps = [](const std::vector<std::pair<double, int>>& seq) {
    int n = 0;
    for (std::size_t i = 2; i < seq.size(); ++i) {
      n += seq[i].second == seq[i - 2].second && seq[i].first - seq[i - 1].first <= 2.0;
    }
    return n;
  };
  std::printf("flaps over the approach: Schmitt trigger %d, single threshold %d\n",
              countFlaps(seq_schmitt), countFlaps(seq_single));
  EXPECT_EQ(countFlaps(seq_schmitt), 0);
  EXPECT_GE(countFlaps(seq_single), 1);
  ASSERT_FALSE(seq_schmitt.empty());
  EXPECT_EQ(seq_schmitt.front().second, 0);  // the opening first, while it looks open
}

TEST(ObstacleScenarios, ACylinderInATurnIsPassedOutsideAndTheTurnRejoined) {
  const RunResult r = runScenario(loadScenario(scenarioPath("obstacle_in_turn")));
  EXPECT_TRUE(r.success) << r.outcome;
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GE(r.scores.min_clearance_m, 0.05);
  ASSERT_GE(r.scores.obstacles_on_path, 1);
  EXPECT_GE(detoursOf(r), 1);
  // The drum hides the turn's next marks: the detour is planned on the turn as extrapolated and
  // the path is rejoined on the straight after it, later than 1.5 m past the drum (README); by the
  // stop the robot is on the path.
  EXPECT_LE(std::abs(r.scores.stop_error_m), 0.05);
  EXPECT_LE(std::abs(r.scores.stop_lateral_offset_m), 0.03);
  RecordProperty("max_lateral_error_past_m",
                 std::to_string(r.scores.max_lateral_error_past_obstacles_m));
}

TEST(ObstacleScenarios, ObstaclesBesideThePathCauseNoDetour) {
  const RunResult r = runScenario(loadScenario(scenarioPath("obstacles_beside")));
  EXPECT_TRUE(r.success) << r.outcome;
  EXPECT_EQ(r.scores.obstacles_on_path, 0);
  EXPECT_EQ(detoursOf(r), 0);
}

TEST(ObstacleScenarios, AWallAcrossTheAisleStopsTheRobotShortOfItBlocked) {
  const RunResult r = runScenario(loadScenario(scenarioPath("obstacle_wall")));
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.outcome, "blocked");
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GE(r.scores.min_clearance_m, 0.05);  // stopped at least 5 cm before contact
  ASSERT_FALSE(r.mode_switches.empty());
  EXPECT_EQ(r.mode_switches.back().to, mission::Mode::kBlocked);
}

TEST(ShippedScenarios, EveryScenarioFileIsUnderTest) {
  std::vector<std::string> found;
  for (const auto& e :
       std::filesystem::directory_iterator(std::string(MMH_CONFIG_DIR) + "/scenarios")) {
    if (e.path().extension() == ".yaml") found.push_back(e.path().stem().string());
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> tested = kShipped;
  tested.insert(tested.end(), kCurves.begin(), kCurves.end());
  tested.insert(tested.end(), kObstacles.begin(), kObstacles.end());
  tested.push_back("obstacle_wall");
  tested.push_back("obstacle_narrow_opening");
  tested.push_back("obstacle_in_turn");
  for (const char* d : {"dock_straight", "dock_offset_approach", "dock_retry", "dock_turn90"}) {
    tested.push_back(d);  // dock_test.cpp
  }
  for (const char* p : {"pick_workpiece", "pick_workpiece_fuzzy_fixed", "pick_workpiece_ibvs",
                        "mission_turn90_pick"}) {
    tested.push_back(p);  // pick_test.cpp
  }
  for (const char* t :
       {"transfer_turn90", "transfer_line", "transfer_junction", "transfer_two_jobs",
        "transfer_loop", "transfer_merge", "transfer_loop_west"}) {
    tested.push_back(t);  // transfer_test
  }
  tested.push_back("serve_ring");       // tests/fleet/serve_test.cpp (mmh serve's world)
  tested.push_back("people_crossing");  // below
  std::sort(tested.begin(), tested.end());
  EXPECT_EQ(found, tested);
}

// Worn tape (sim::wornMarks): the default route's strips and rings scuffed through on a tenth
// and a fifth of their area. The robot arrives as on new tape; the README's max lateral errors
// (20.9 and 31.4 mm) held at twice. At 0.3 it runs past its goal's ring (README).
TEST(WornMarks, TheRouteIsDrivenAndTheGoalsRingFoundOnMarksScuffedOnAFifthOfTheirArea) {
  for (const auto& [wear, max_lateral_m] : {std::pair{0.1, 0.042}, std::pair{0.2, 0.063}}) {
    Scenario sc = loadScenario(scenarioPath("turn90"));
    sc.world.mark_wear = wear;
    const RunResult r = runScenario(sc);
    EXPECT_TRUE(r.success) << wear << ": " << r.outcome << " " << r.out_of_tolerance;
    EXPECT_EQ(r.collisions, 0);
    EXPECT_LT(r.scores.max_lateral_error_m, max_lateral_m) << wear;
  }
}

// A glossy floor under a hall's ceiling lights (3 m apart at 4.5 m, highlights of 80 grey levels
// at shininess 300): without a glare tolerance the floor model takes the highlights for obstacles
// and the robot is blocked on an empty floor; with perception's glare_white 0.35 (floor plus up
// to that much white light is floor) it drives the route as on a matte floor (21 mm at most from
// the path, measured: twice that asserted).
TEST(GlossyFloor, TheCeilingLightsHighlightsAreFloorWithTheFloorModelsGlareTolerance) {
  Scenario sc = loadScenario(scenarioPath("turn90"));
  sc.world.floor.glare = 80.0;
  sc.world.floor.glare_shininess = 300.0;
  sc.world.floor.light_spacing_m = 3.0;
  sc.world.floor.light_height_m = 4.5;
  const RunResult matte_model = runScenario(sc);
  EXPECT_EQ(matte_model.outcome, "blocked");  // the highlights mapped as obstacles
  EXPECT_EQ(matte_model.collisions, 0);
  sc.robot.perception.obstacles.floor.glare_white = 0.35;
  const RunResult r = runScenario(sc);
  EXPECT_TRUE(r.success) << r.outcome << " " << r.out_of_tolerance;
  EXPECT_EQ(r.collisions, 0);
  EXPECT_LT(r.scores.max_lateral_error_m, 0.043);
  EXPECT_LT(std::abs(r.scores.stop_error_m), 0.05);
}

// A person steps out 1.5 m ahead at 1.2 m/s: the protective field stops the robot before them
// (no contact: the ground truth's FCL check), the cells their feet left before the camera's view
// are backed away from and seen free, and the robot drives on; a second person who reaches the
// path as the robot's front arrives walks into its side (counted apart: the person closed the
// gap, not the robot). The robot arrives at the ring as the plain straight run does.
TEST(PeopleCrossing, TheRobotStopsForAPersonSteppingOutAndArrivesWithoutHittingAnyone) {
  const Scenario sc = loadScenario(scenarioPath("people_crossing"));
  ASSERT_EQ(sc.world.walkers.size(), 2u);
  const RunResult r = runScenario(sc);
  EXPECT_TRUE(r.success) << r.outcome << " " << r.out_of_tolerance;
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GE(r.protective_stops, 1);
  double stopped_at_s = -1.0;
  for (const mission::ModeSwitch& m : r.mode_switches) {
    if (m.to == mission::Mode::kProtectiveStop && stopped_at_s < 0) stopped_at_s = m.t_s;
  }
  ASSERT_GT(stopped_at_s, 0.0);
  for (const Contact& c : r.contacts) {
    EXPECT_FALSE(c.by_robot) << c.solid << " at " << c.t_s << " s";
    EXPECT_NE(c.solid, "person_1");  // stopped before the one who stepped out ahead
    EXPECT_GT(c.walker_closing_mps, c.robot_closing_mps);
  }
  EXPECT_LE(r.walked_into, 1);
  EXPECT_LT(std::abs(r.scores.stop_error_m), 0.05);
}

// The fault campaign's curve_s seed 13: a person walks in from the outside of the S's second
// bend (0.53 m/s) while the camera looks into the bend, and reaches the route just past it as the
// robot's front-left corner does. They stand in the view only cut off by its bottom corner, where
// the column's line of sight runs slanted across the floor before the robot: put straight ahead
// of the outline's front edge at the column's near point (0.4 m left), they were beside the field
// and the robot drove into them at 0.36 m/s. Anywhere on that line of sight, they trip the field
// and the robot stops before they arrive; what contact follows is theirs.
TEST(PeopleCrossing, APersonEnteringTheOutsideOfABendIsStoppedForNotDrivenInto) {
  // As `mmh campaign --faults config/faults.yaml` draws the seed: plant, light, frame drops, a
  // stuck wheel, and the person (from (3.86, 4.32) to (3.86, -0.32) at 0.53 m/s).
  const Scenario sc =
      withFaults(varied(loadScenario(scenarioPath("curve_s")), 13),
                 loadFaultProfile(std::string(MMH_CONFIG_DIR) + "/faults.yaml"), 13);
  ASSERT_EQ(sc.world.walkers.size(), 1u);
  EXPECT_NEAR(sc.world.walkers[0].from_W.x(), 3.858, 0.001);
  const RunResult r = runScenario(sc);
  EXPECT_EQ(r.collisions, 0);
  for (const Contact& c : r.contacts) {
    EXPECT_FALSE(c.by_robot) << c.solid << " at " << c.t_s << " s, the robot closing at "
                             << c.robot_closing_mps << " m/s";
  }
  EXPECT_GE(r.protective_stops, 1);
  // Stopped before the moment the old rule drove into them (12.8 s; the stop is at 12.0 s).
  const auto stop = std::find_if(r.mode_switches.begin(), r.mode_switches.end(), [](const auto& m) {
    return m.to == mission::Mode::kProtectiveStop;
  });
  ASSERT_NE(stop, r.mode_switches.end());
  EXPECT_LT(stop->t_s, 12.8);
  EXPECT_TRUE(r.success) << r.outcome << " " << r.out_of_tolerance;
}

// The fault campaign's seed 17 of curve_bend45: a person crosses over the goal's ring as the
// robot approaches it. Their legs cut an arc off the ring, taken for a strip at the ring's centre;
// the path bent onto it and the robot stopped 0.24 m beside the stop point, reporting success.
// A strip within a ring's radius is a fragment of the ring: the robot stops within tolerance.
TEST(PeopleCrossing, APersonStandingOnTheGoalsRingDoesNotBendThePathOntoItsFragments) {
  const Scenario sc =
      withFaults(varied(loadScenario(scenarioPath("curve_bend45")), 17),
                 loadFaultProfile(std::string(MMH_CONFIG_DIR) + "/faults.yaml"), 17);
  ASSERT_EQ(sc.world.walkers.size(), 1u);
  const RunResult r = runScenario(sc);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_EQ(r.outcome, "arrived");
  EXPECT_LT(std::abs(r.scores.stop_lateral_offset_m), 0.05);
  EXPECT_TRUE(r.success) << r.out_of_tolerance;
}

// A drawn seed of the narrow opening whose box corner lies in the field of the first crawl
// forward but not in the field at rest: stopped, clear at rest, on again, stopped again at once.
// Each re-trip within the clear time is the same hold, so the robot ends blocked after the
// field's 10 s instead of stopping and resuming until its time runs out (98 stops and a 120 s
// timeout before).
TEST(ProtectiveField, StoppingAgainAtOnceAfterDrivingOnIsTheSameHoldAndEndsBlocked) {
  const RunResult r = runScenario(varied(loadScenario(scenarioPath("obstacle_narrow_opening")), 2));
  EXPECT_EQ(r.collisions, 0);
  ASSERT_FALSE(r.mode_switches.empty());
  if (r.outcome == "blocked") {
    EXPECT_NE(r.mode_switches.back().cause.find("held by the protective field"), std::string::npos)
        << r.mode_switches.back().cause;
  } else {
    EXPECT_TRUE(r.success) << r.outcome;  // a plant or perception change may let it through
  }
  EXPECT_LT(r.sim_time_s, 60.0);
}

// The narrow opening's own seed: the corridor check takes the opening for open (its boxes'
// measured feet 2 cm clear of the corridor), the robot drives in a few centimetres off the path
// and turned 5 deg, and the protective field holds it at the right box's corner. Held 3 s with
// the foot still there, it backs up 1.2 m and plans again from there: the wide detour round the
// left box, and it arrives (before, it stood there until the field's 10 s ended it `blocked`).
TEST(ProtectiveField, StoppedShortOfTheNarrowOpeningTheRobotBacksUpPlansAgainAndArrives) {
  // The opening is 6 cm wider than the robot on each side: the robot stops short of the boxes,
  // backs up and goes round. The boxes' corners beside the robot's outline (cut off by the
  // image's bottom, explained by their mapped faces) do not hold it in the protective field.
  const RunResult r = runScenario(loadScenario(scenarioPath("obstacle_narrow_opening")));
  EXPECT_EQ(r.collisions, 0);
  EXPECT_FALSE(r.back_ups.empty());
  EXPECT_EQ(r.protective_stops, 0);
  EXPECT_TRUE(r.success) << r.outcome;
  // It went round the left box (y > 0.9 m in the world at the boxes' x), not through the gap.
  double y_at_boxes = -1.0;
  for (const RunSample& s : r.samples) {
    if (std::abs(s.X_WB_true.x - 3.7) < 0.05) y_at_boxes = std::max(y_at_boxes, s.X_WB_true.y);
  }
  EXPECT_GT(y_at_boxes, 0.9);
}

TEST(OffsetStart, ConvergesOntoThePathWithinTwoAndAHalfMetres) {
  const RunResult r = runScenario(loadScenario(scenarioPath("offset_start")));
  ASSERT_TRUE(r.success);
  // From 0.2 m and 15 deg off: within 3 cm of the path after at most 2.5 m of travel.
  double travelled = 0;
  bool converged = false;
  for (std::size_t i = 1; i < r.samples.size(); ++i) {
    const auto& a = r.samples[i - 1].X_WB_true;
    const auto& b = r.samples[i].X_WB_true;
    travelled += std::hypot(b.x - a.x, b.y - a.y);
    if (std::abs(r.samples[i].d_true_m) < 0.03) {
      converged = true;
      break;
    }
  }
  EXPECT_TRUE(converged);
  EXPECT_LT(travelled, 2.5);
}

TEST(Grading, ARunOutsideTheTasksToleranceFailsWhileTheRobotsOwnVerdictIsKept) {
  Scenario sc = loadScenario(scenarioPath("straight"));
  const RunResult ok = runScenario(sc);
  ASSERT_TRUE(ok.success) << ok.outcome << " " << ok.out_of_tolerance;
  EXPECT_TRUE(ok.robot_success);
  EXPECT_TRUE(ok.out_of_tolerance.empty());
  // The same run graded against a stop tolerance no real stop meets.
  sc.tolerances.stop_m = 1e-4;
  const RunResult strict = runScenario(sc);
  EXPECT_EQ(strict.outcome, "arrived");
  EXPECT_TRUE(strict.robot_success);
  EXPECT_FALSE(strict.success);
  EXPECT_NE(strict.out_of_tolerance.find("stop"), std::string::npos) << strict.out_of_tolerance;
}

TEST(Scenario, LoadingIsStrict) { EXPECT_THROW(loadScenario("/nonexistent.yaml"), InputError); }

TEST(TwoStations, PassesTheRingOfAnotherStationAndStopsAtTheNamedOne) {
  const Scenario sc = loadScenario(scenarioPath("two_stations"));
  const RunResult r = runScenario(sc);
  ASSERT_TRUE(r.success) << r.outcome;
  const FloorMark* a = sc.world.findMark("station_a");
  const FloorMark* b = sc.world.findMark("station_b");
  // Ground truth: the robot drove over station A's ring and stopped 60 cm before station B's.
  EXPECT_GT(r.final_pose.x, a->X_WK.x + 1.0);
  EXPECT_NEAR(b->X_WK.x - r.final_pose.x - sc.robot.base.frontEdgeX(), 0.60, 0.05);
  // Both rings were seen and told apart by their size.
  ASSERT_EQ(r.rings.size(), 2u);
  EXPECT_EQ(r.rings[0].station, "station_a");
  EXPECT_NEAR(r.rings[0].outer_radius_m, a->outer_radius_m, 0.01);
  EXPECT_EQ(r.rings[1].station, "station_b");
  EXPECT_NEAR(r.rings[1].outer_radius_m, b->outer_radius_m, 0.01);
}

TEST(TwoStations, SentToTheFirstStationItStopsThere) {
  Scenario sc = loadScenario(scenarioPath("two_stations"));
  sc.task.goal_station = "station_a";
  const RunResult r = runScenario(sc);
  ASSERT_TRUE(r.success) << r.outcome;
  EXPECT_EQ(r.collisions, 0);
  EXPECT_LE(std::abs(r.scores.stop_error_m), 0.05);
  EXPECT_LT(r.final_pose.x, sc.world.findMark("station_a")->X_WK.x);
}

TEST(CameraStall, TriggersTheProtectiveStopThenTheMissionGoesOn) {
  Scenario sc = loadScenario(scenarioPath("straight"));
  sc.sim.sensor.stalls = {{6.0, 1.5}};
  const RunResult r = runScenario(sc);
  EXPECT_TRUE(r.success) << r.outcome;
  bool stalled = false, resumed = false;
  for (const auto& m : r.mode_switches) {
    if (m.to == mission::Mode::kCameraStall) {
      stalled = true;
      EXPECT_NEAR(m.t_s, 6.0 + sc.robot.supervisor.max_blind_s, 0.05);
      EXPECT_NE(m.cause.find("no camera frame"), std::string::npos);
    }
    if (stalled && m.from == mission::Mode::kCameraStall) resumed = true;
  }
  EXPECT_TRUE(stalled);
  EXPECT_TRUE(resumed);
  // Blind driving is bounded: from the stall's start plus max_blind_s, no speed is commanded
  // until frames return, and the true base comes to rest.
  for (const RunSample& s : r.samples) {
    if (s.t_s > 6.0 + sc.robot.supervisor.max_blind_s + 0.04 && s.t_s < 7.45) {
      EXPECT_EQ(s.cycle.v_mps, 0.0) << s.t_s;
    }
  }
}

TEST(Scenario, AGoalRingDrawnWithTheWrongCodeIsRefused) {
  const std::string dir = ::testing::TempDir() + "/mmh_scenario_code";
  std::filesystem::create_directories(dir);
  for (const char* f : {"robot", "camera", "perception", "navigation", "site", "mission", "mapping",
                        "manipulation"}) {
    std::filesystem::copy_file(std::string(MMH_CONFIG_DIR) + "/" + f + ".yaml",
                               dir + "/" + f + ".yaml",
                               std::filesystem::copy_options::overwrite_existing);
  }
  std::filesystem::copy_file(std::string(MMH_CONFIG_DIR) + "/robot.urdf", dir + "/robot.urdf",
                             std::filesystem::copy_options::overwrite_existing);
  std::filesystem::create_directories(dir + "/scenarios");
  std::ifstream in(scenarioPath("straight"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find("outer_radius_m: 0.12"), 20, "outer_radius_m: 0.17");
  std::ofstream(dir + "/scenarios/wrong_code.yaml") << text;
  try {
    loadScenario(dir + "/scenarios/wrong_code.yaml");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(
        std::string(e.what()).find("task.goal_station: the world's ring 'station_b' has outer "
                                   "radius 0.17"),
        std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace mmh::sim

namespace mmh::sim {
namespace {

TEST(LensDistortion, RenderedAndUndistortedConsistentlyInTheClosedLoop) {
  // The renderer distorts with OpenCV's model, perception undistorts: the mission is unchanged.
  Scenario sc = loadScenario(scenarioPath("turn90"));
  sc.robot.camera.wide.distortion = {-0.15, 0.04, 0.0005, -0.0008, 0.0};
  const RunResult r = runScenario(sc);
  EXPECT_TRUE(r.success) << r.outcome;
  EXPECT_LE(r.scores.rms_lateral_error_m, 0.03);
  EXPECT_LE(std::abs(r.scores.stop_error_m), 0.05);
}

}  // namespace
}  // namespace mmh::sim
