// The whole transfer job, closed loop on the plant: to station A, dock, pick the workpiece onto
// the deck, leave, on to station C, dock, pick it from the deck, place it on C's fixture. Judged
// in the simulator's ground truth: where the workpiece came to rest, what it rested on between
// the stations, the docking at C, zero collisions. And the task loader's refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <string>
#include <vector>

#include "mmh/mission/plan.hpp"
#include "mmh/mission/task_file.hpp"
#include "mmh/navigation/site.hpp"
#include "mmh/scenario/run.hpp"
#include "mmh/scenario/scenario.hpp"
#include "scenario_files.hpp"

namespace mmh::sim {
namespace {

using testing::loadError;
using testing::scenarioPath;
using testing::variantOf;

/// The README's single runs on the shipped seeds (stop 28): placed 0.99 mm / 0.13 deg
/// (transfer_turn90), 1.01 mm / 0.15 deg (transfer_line), 0.74 mm / 0.12 deg (transfer_junction),
/// 0.29 mm / 0.19 deg (transfer_loop) from the fixture's designated pose; held here at no more
/// than twice that (the task's goal is 2 mm and 1 deg).
constexpr double kPlacePositionM = 0.0018;

/// The modes the run passed through, without repeats.
std::vector<std::string> modes(const RunResult& r) {
  std::vector<std::string> m;
  for (const auto& s : r.mode_switches) m.push_back(mission::toString(s.to));
  return m;
}

/// How close the true base centre came to p_W over the run.
double nearestApproach(const RunResult& r, const Eigen::Vector2d& p_W) {
  double best = 1e9;
  for (const auto& s : r.samples) {
    best = std::min(best, std::hypot(s.X_WB_true.x - p_W.x(), s.X_WB_true.y - p_W.y()));
  }
  return best;
}

void expectTransferred(const Scenario& sc, const RunResult& r, double place_angle_deg,
                       double place_position_m = kPlacePositionM,
                       const std::string& place_station = "station_c") {
  EXPECT_TRUE(r.success) << r.outcome << ": " << r.out_of_tolerance << r.place.failure;
  EXPECT_EQ(r.outcome, "completed");
  EXPECT_TRUE(r.robot_success);
  EXPECT_EQ(r.collisions, 0);
  // The plan the loop ran, in the order.
  ASSERT_EQ(r.plan.size(), 7u);
  const std::vector<mission::StepKind> kinds = {
      mission::StepKind::kNavigate, mission::StepKind::kDock,     mission::StepKind::kPick,
      mission::StepKind::kLeave,    mission::StepKind::kNavigate, mission::StepKind::kDock,
      mission::StepKind::kPlace};
  for (std::size_t i = 0; i < kinds.size(); ++i) EXPECT_EQ(r.plan[i].kind, kinds[i]) << i;
  // The modes in that order: docked and manipulating at A, leaving, docked and placing at C.
  const auto m = modes(r);
  const auto at = [&](const std::string& name, std::size_t from) {
    return static_cast<std::size_t>(std::find(m.begin() + static_cast<long>(from), m.end(), name) -
                                    m.begin());
  };
  const std::size_t pick = at("manipulate", 0), leave = at("leave", pick),
                    dock_c = at("dock", leave), place = at("manipulate", dock_c);
  EXPECT_LT(pick, m.size());
  EXPECT_LT(leave, m.size());
  EXPECT_LT(dock_c, m.size());
  EXPECT_LT(place, m.size());
  EXPECT_EQ(m.back(), "completed");
  // Ground truth: the workpiece rode on the deck between the stations and came to rest on C's
  // fixture, within the task's goal of its designated pose.
  ASSERT_EQ(r.place.rested_on.size(), 2u);
  EXPECT_EQ(r.place.rested_on[0], "deck");
  EXPECT_EQ(r.place.rested_on[1], sc.world.findFixture(place_station)->name);
  EXPECT_TRUE(r.place.success);
  EXPECT_LT(r.place.position_error_m, place_position_m);
  EXPECT_LT(std::abs(r.place.yaw_error_deg), place_angle_deg);
  EXPECT_LT(std::abs(r.place.drop_m), 0.005);  // let go resting, not dropped
  // The pick at A and the dock at C within twice the README's transfer campaign max of stop 28
  // (pick 1.32 mm / 0.37 deg; dock at C longitudinal 2.18 mm, lateral 4.20-5.38 mm, yaw 0.144
  // deg).
  EXPECT_TRUE(r.grasp.success);
  EXPECT_LT(r.grasp.position_error_m, 0.002);
  EXPECT_LT(r.grasp.angle_error_deg, 0.7);
  EXPECT_TRUE(r.dock.success);
  EXPECT_LT(std::abs(r.dock.lateral_error_m), 0.0084);
  EXPECT_LT(std::abs(r.dock.longitudinal_error_m), 0.0043);
  EXPECT_LT(std::abs(r.dock.yaw_error_deg), 0.28);
}

TEST(TransferScenario, TheDefaultJobCarriesTheWorkpieceFromAThroughTheTurnToC) {
  const Scenario sc = loadScenario(scenarioPath("transfer_turn90"));
  const RunResult r = runScenario(sc);
  expectTransferred(sc, r, 0.26);
  EXPECT_TRUE(r.back_ups.empty());  // no obstacle in the scene, the fingers masked out
  RecordProperty("place_position_error_mm", std::to_string(1e3 * r.place.position_error_m));
  RecordProperty("place_yaw_error_deg", std::to_string(r.place.yaw_error_deg));
}

TEST(TransferScenario, TheFingersInViewStopTheRobotUnlessItMasksThemOut) {
  // The plant draws the gripper's fingers at the top and bottom of the view (config/plant.yaml):
  // unmasked, the bottom one stands in the lane the floor model learns from and is taken for an
  // obstacle at the outline's front the moment the model adapts, in a scene with no obstacle:
  // the robot stops and backs up (stop 38: it then stood there `blocked`; since stop 39's second
  // back-up of 1.5 m it gets going again and completes the job, ~30 s late). The default job
  // with the self mask, no back-up: TheDefaultJobCarriesTheWorkpieceFromAThroughTheTurnToC.
  Scenario sc = loadScenario(scenarioPath("transfer_turn90"));
  ASSERT_TRUE(sc.sim.plant.gripper.fingers_in_view);
  sc.robot.perception.self_mask.enabled = false;
  const RunResult r = runScenario(sc);
  ASSERT_FALSE(r.back_ups.empty());
  EXPECT_LT(r.back_ups.front().t_s, 10.0);
  EXPECT_NE(r.back_ups.front().cause.find("0.00 m ahead"), std::string::npos)
      << r.back_ups.front().cause;
  EXPECT_EQ(r.collisions, 0);
  RecordProperty("outcome", r.outcome);
  RecordProperty("back_ups", static_cast<int>(r.back_ups.size()));
}

TEST(TransferScenario, OnALineTheRobotLeavesAPastItsRingAndPlacesAtC) {
  const Scenario sc = loadScenario(scenarioPath("transfer_line"));
  const RunResult r = runScenario(sc);
  expectTransferred(sc, r, 0.24);
  // It drove over A's ring on its way to C: the final pose is C's dock, past A's ring.
  EXPECT_GT(r.final_pose.x, sc.world.findMark("station_a")->X_WK.x + 3.0);
}

TEST(TransferScenario, AtTheJunctionTheRobotTakesTheBranchItsRouteNamesAndKeepsToTheTape) {
  const Scenario sc = loadScenario(scenarioPath("transfer_junction"));
  // The route through the site graph: A -> junction_1 -> C, right at the junction.
  const auto route = sc.robot.site.route("station_a", "station_c");
  ASSERT_TRUE(route);
  ASSERT_EQ(route->turns.size(), 1u);
  EXPECT_EQ(route->turns[0].junction, "junction_1");
  EXPECT_EQ(route->turns[0].turn, navigation::Turn::kRight);
  const RunResult r = runScenario(sc);
  expectTransferred(sc, r, 0.22, 0.00145);
  ASSERT_EQ(r.branches.size(), 1u);
  EXPECT_EQ(r.branches[0].turn.junction, "junction_1");
  EXPECT_EQ(r.branches[0].turn.turn, navigation::Turn::kRight);
  // Ground truth along the route driven (a robot that went straight on would be metres off it):
  // the README's 28.3 mm at most, through the 45 deg corner where the branch leaves; the issue's
  // goal is 3 cm.
  EXPECT_LT(r.scores.max_lateral_error_m, 0.035);
  RecordProperty("max_lateral_error_mm", std::to_string(1e3 * r.scores.max_lateral_error_m));
}

TEST(TransferScenario, OnTheLoopSiteTheRobotPassesBOnItsWayFromAToC) {
  const Scenario sc = loadScenario(scenarioPath("transfer_loop"));
  const auto route = sc.robot.site.route("station_a", "station_c");
  ASSERT_TRUE(route);
  EXPECT_EQ(route->nodes, (std::vector<std::string>{"station_a", "station_b", "station_c"}));
  const RunResult r = runScenario(sc);
  // The README's single run: placed 0.29 mm / 0.19 deg.
  expectTransferred(sc, r, 0.34, 0.00055);
  EXPECT_TRUE(r.branches.empty());  // no junction on this route
  // Ground truth: it drove past B's ring on the loop's east side (within 3 cm of it) and through
  // both corners within twice the README's 19.6 mm of the tape.
  const FloorMark* ring_b = sc.world.findMark("station_b");
  ASSERT_NE(ring_b, nullptr);
  EXPECT_LT(nearestApproach(r, {ring_b->X_WK.x, ring_b->X_WK.y}), 0.03);
  EXPECT_LT(r.scores.max_lateral_error_m, 0.039);
  ASSERT_EQ(r.legs.size(), 2u);
  EXPECT_EQ(r.legs[1].from, "station_a");
  EXPECT_EQ(r.legs[1].to, "station_c");
}

TEST(TransferScenario, OutOfTheSpurTheRobotKinksOntoTheLoopWhereItMergesAndPlacesAtA) {
  const Scenario sc = loadScenario(scenarioPath("transfer_merge"));
  // The routes: right at the junction onto the spur to D, then out of the spur through its merge
  // (the site graph's edge says so) to A.
  const auto to_d = sc.robot.site.route("junction_1", "station_d");
  const auto to_a = sc.robot.site.route("station_d", "station_a");
  ASSERT_TRUE(to_d && to_a);
  ASSERT_EQ(to_d->turns.size(), 1u);
  EXPECT_EQ(to_d->turns[0].turn, navigation::Turn::kRight);
  EXPECT_FALSE(to_d->merges);
  EXPECT_TRUE(to_a->merges);
  const RunResult r = runScenario(sc);
  // The single run (stop 34): placed 0.43 mm / 0.07 deg.
  expectTransferred(sc, r, 0.2, kPlacePositionM, "station_a");
  ASSERT_EQ(r.branches.size(), 1u);
  EXPECT_EQ(r.branches[0].turn.turn, navigation::Turn::kRight);
  // Ground truth: it drove over D's ring and out past the spur's last strip (the way on), not
  // along the loop's strips beside the spur (0.71 m to its side).
  EXPECT_LT(nearestApproach(r, {-3.507, 2.0}), 0.05);    // D's ring
  EXPECT_LT(nearestApproach(r, {-3.118, 1.211}), 0.05);  // the spur's last strip, before the merge
  // Along the whole route (the junction's kink, the spur's two kinks, the merge's), within the
  // README's 45 mm of the tape held at 1.5x.
  EXPECT_LT(r.scores.max_lateral_error_m, 0.068);
  RecordProperty("max_lateral_error_mm", std::to_string(1e3 * r.scores.max_lateral_error_m));
}

TEST(TransferScenario, PassingTheSpursMergeOnTheLoopTheRobotKeepsToTheLoopAndPlacesAtB) {
  const Scenario sc = loadScenario(scenarioPath("transfer_loop_west"));
  const auto to_a = sc.robot.site.route("junction_1", "station_a");
  ASSERT_TRUE(to_a);
  ASSERT_EQ(to_a->turns.size(), 1u);
  EXPECT_EQ(to_a->turns[0].turn, navigation::Turn::kStraight);
  EXPECT_FALSE(to_a->merges);
  const RunResult r = runScenario(sc);
  // The single run (stop 34): placed 0.70 mm / 0.04 deg.
  expectTransferred(sc, r, 0.2, kPlacePositionM, "station_b");
  ASSERT_EQ(r.branches.size(), 1u);
  EXPECT_EQ(r.branches[0].turn.turn, navigation::Turn::kStraight);
  // Ground truth: the spur's last strip (pointing onto the loop from beside it, 0.32 m off the
  // loop's line) was never followed: the robot kept to the loop's line past it.
  EXPECT_GT(nearestApproach(r, {-3.118, 1.211}), 0.25);
  // The README's 20.3 mm at most, held at twice that.
  EXPECT_LT(r.scores.max_lateral_error_m, 0.041);
  RecordProperty("max_lateral_error_mm", std::to_string(1e3 * r.scores.max_lateral_error_m));
}

TEST(TransferScenario, AJobRunsOnViewsTaughtOnceAndReadFromTheirFiles) {
  // Taught once (what `mmh teach --view pick|deck|place` writes), then named by the task.
  const Scenario taught = loadScenario(scenarioPath("transfer_line"));
  const std::string dir = ::testing::TempDir();
  std::ofstream(dir + "mmh_pick_a.yaml") << mission::referenceYaml(teachReference(taught));
  std::ofstream(dir + "mmh_deck.yaml") << mission::referenceYaml(teachDeckView(taught));
  const manipulation::ServoReference place = teachPlaceView(taught, "station_c");
  std::ofstream(dir + "mmh_place_c.yaml") << mission::referenceYaml(place);
  const std::string path =
      variantOf("transfer_line", "  max_time_s: 400",
                "  max_time_s: 400\n  taught_views: {pick: {station_a: " + dir +
                    "mmh_pick_a.yaml}, deck: " + dir + "mmh_deck.yaml, place: {station_c: " + dir +
                    "mmh_place_c.yaml}}");
  const Scenario sc = loadScenario(path);
  ASSERT_EQ(sc.pick_views.count("station_a"), 1u);
  ASSERT_TRUE(sc.deck_view);
  ASSERT_EQ(sc.place_views.count("station_c"), 1u);
  // The files hold the corners to 1e-4 px: the features read back are the taught ones.
  EXPECT_LT((sc.place_views.at("station_c").features - place.features).cwiseAbs().maxCoeff(), 1e-4);
  const RunResult r = runScenario(sc);
  EXPECT_FALSE(r.grasp.taught_in_run);
  expectTransferred(sc, r, 0.34);
}

TEST(TransferScenario, TwoJobsPlaceAtCThenTakeTheWorkpieceFromCsFixtureOnToB) {
  const Scenario sc = loadScenario(scenarioPath("transfer_two_jobs"));
  const RunResult r = runScenario(sc);
  EXPECT_TRUE(r.success) << r.outcome << ": " << r.out_of_tolerance << r.place.failure;
  EXPECT_EQ(r.outcome, "completed");
  EXPECT_EQ(r.collisions, 0);
  // The second job picks where the first placed: no leave, drive or dock between.
  EXPECT_EQ(mission::describe(r.plan),
            "navigate(station_a), dock(station_a), pick(station_a), leave(station_a), "
            "navigate(station_c), dock(station_c), place(station_c), pick(station_c), "
            "leave(station_c), navigate(station_b), dock(station_b), place(station_b)");
  // Ground truth: deck, C's fixture, deck, B's fixture; each place within twice the README's
  // single run (1.18 mm / 0.10 deg at C, 0.87 mm / 0.17 deg at B).
  EXPECT_EQ(r.place.rested_on,
            (std::vector<std::string>{"deck", "fixture_c", "deck", "fixture_b"}));
  ASSERT_EQ(r.jobs.size(), 2u);
  EXPECT_TRUE(r.jobs[0].placed);
  EXPECT_TRUE(r.jobs[1].placed);
  EXPECT_LT(r.jobs[0].position_error_m, 0.0020);
  EXPECT_LT(std::abs(r.jobs[0].yaw_error_deg), 0.20);
  EXPECT_LT(r.jobs[1].position_error_m, 0.0010);
  EXPECT_LT(std::abs(r.jobs[1].yaw_error_deg), 0.22);
  // The legs: start -> A, A -> C, C -> B, in time order, each docked; the last one's dock is the
  // run's (computed apart, from the final pose).
  ASSERT_EQ(r.legs.size(), 3u);
  const std::vector<std::pair<std::string, std::string>> ways = {
      {"start", "station_a"}, {"station_a", "station_c"}, {"station_c", "station_b"}};
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(r.legs[i].from, ways[i].first);
    EXPECT_EQ(r.legs[i].to, ways[i].second);
    EXPECT_TRUE(r.legs[i].docked) << i;
    EXPECT_LT(std::abs(r.legs[i].dock_lateral_error_m), 0.009) << i;
    EXPECT_LT(r.legs[i].max_lateral_error_m, 0.04) << i;
    if (i > 0) {
      EXPECT_GT(r.legs[i].t_start_s, r.legs[i - 1].t_arrived_s);
    }
  }
  EXPECT_NEAR(r.legs[2].dock_lateral_error_m, r.dock.lateral_error_m, 1e-4);
  EXPECT_NEAR(r.legs[2].dock_yaw_error_deg, r.dock.yaw_error_deg, 1e-3);
}

TEST(TransferScenario, ALaterJobPickingWhereTheWorkpieceIsNotIsRefused) {
  const std::string e = loadError(
      variantOf("transfer_two_jobs", "{pick: {station: station_c}, place: {station: station_b}}",
                "{pick: {station: station_a}, place: {station: station_b}}"));
  EXPECT_NE(e.find("task.jobs[1].pick"), std::string::npos) << e;
  EXPECT_NE(e.find("lies on 'station_c'"), std::string::npos) << e;
}

TEST(TransferScenario, AJunctionBranchTheSiteGraphDoesNotListIsRefused) {
  // A strip turning left after the junction's ring: a left branch the graph has no edge for.
  const std::string e = loadError(variantOf(
      "transfer_junction", "    # The right branch,",
      "    - {type: strip, xy: [4.400, 0.380], yaw_deg: 45.0, length_m: 0.30, width_m: 0.05}\n"
      "    # The right branch,"));
  EXPECT_NE(e.find("world.branches"), std::string::npos) << e;
  EXPECT_NE(e.find("branch left after the junction ring 'junction_1'"), std::string::npos) << e;
}

TEST(TransferScenario, ALegWithoutARouteInTheSiteGraphIsRefusedNamingTheKey) {
  // From C the marks lead nowhere: no route back to A.
  const std::string e = loadError(
      variantOf("transfer_junction", "start_before: station_a", "start_before: station_c"));
  EXPECT_NE(e.find("task.jobs"), std::string::npos) << e;
  EXPECT_NE(e.find("no route from 'station_c' to 'station_a'"), std::string::npos) << e;
  const std::string unknown = loadError(
      variantOf("transfer_junction", "start_before: station_a", "start_before: station_z"));
  EXPECT_NE(unknown.find("task.start_before"), std::string::npos) << unknown;
}

TEST(TransferScenario, AnOccupiedFixtureIsSeenAndNotPlacedOnTheWorkpieceStaysOnTheDeck) {
  // Something already lies on C's fixture (a red box of 8 x 6 x 3 cm).
  const Scenario sc = loadScenario(variantOf(
      "transfer_line", "  fixtures:\n",
      "    - {name: blocker, xyz: [7.560, -0.860, 0.904], rpy_deg: [0.0, 0.0, 20.0],\n"
      "       size_m: [0.08, 0.06, 0.03], color_rgb: [170, 60, 50], top_color_rgb: [170, 60, 50]}\n"
      "  fixtures:\n"));
  const RunResult r = runScenario(sc);
  EXPECT_EQ(r.outcome, "place_blocked");
  EXPECT_EQ(r.collisions, 0);
  EXPECT_NE(r.place.failure.find("the place fixture is occupied"), std::string::npos)
      << r.place.failure;
  // Ground truth: let go once, onto the deck; never over the occupied fixture.
  EXPECT_EQ(r.place.rested_on, (std::vector<std::string>{"deck"}));
  EXPECT_FALSE(r.place.success);
}

TEST(TransferScenario, AWorkpieceThatFallsOffTheDeckInTransitIsWorkpieceLostNotAPlace) {
  // 75 s in, on the way from A to C, the workpiece slides off the deck onto the floor.
  const Scenario sc = loadScenario(variantOf("transfer_line", "  camera_noise_sigma: 2.0\n",
                                             "  camera_noise_sigma: 2.0\n"
                                             "  workpiece_falls_off_at_s: 75.0\n"));
  const RunResult r = runScenario(sc);
  EXPECT_EQ(r.outcome, "workpiece_lost");
  EXPECT_EQ(r.collisions, 0);
  EXPECT_NE(r.place.failure.find("the workpiece's face on the deck is not in view"),
            std::string::npos)
      << r.place.failure;
  // Ground truth: set on the deck, then on the floor; never let go over C's fixture.
  EXPECT_EQ(r.place.rested_on, (std::vector<std::string>{"deck", "floor"}));
  EXPECT_FALSE(r.place.success);
}

TEST(TransferScenario, ACameraKnockedInTransitIsRefusedAtTheDeckBeforeThePlace) {
  // 75 s in, on the way from A to C, the camera is turned 0.5 deg on its mount (a bump): the
  // pick at A passed its camera check, the place at C must not servo on the moved camera.
  const Scenario sc = loadScenario(
      variantOf("transfer_line", "  camera_noise_sigma: 2.0\n",
                "  camera_noise_sigma: 2.0\n"
                "  camera_knock: {at_s: 75.0, xyz: [0, 0, 0], rpy_deg: [0.5, 0, 0]}\n"));
  const RunResult r = runScenario(sc);
  EXPECT_EQ(r.outcome, "camera_moved");
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_TRUE(r.grasp.success);
  ASSERT_TRUE(r.grasp.camera_check_px);
  EXPECT_LT(*r.grasp.camera_check_px, 2.5);
  ASSERT_TRUE(r.place.camera_check_px);
  EXPECT_GT(*r.place.camera_check_px, 2.5);
  EXPECT_NE(r.place.failure.find("the camera has moved on its mount"), std::string::npos)
      << r.place.failure;
  // Ground truth: the workpiece was let go once, onto the deck, and stays there.
  EXPECT_EQ(r.place.rested_on, (std::vector<std::string>{"deck"}));
  EXPECT_FALSE(r.place.success);
}

TEST(TransferScenario, AJobNamingAnUnknownStationIsRefusedNamingTheKey) {
  const std::string e = loadError(
      variantOf("transfer_line", "place: {station: station_c}", "place: {station: station_q}"));
  EXPECT_NE(e.find("task.jobs[0].place"), std::string::npos) << e;
  EXPECT_NE(e.find("station_q"), std::string::npos) << e;
}

TEST(TransferScenario, APlaceStationWithoutAFixtureIsRefusedNamingTheKey) {
  const std::string e =
      loadError(variantOf("transfer_line", "station: station_c, xyz", "station: station_a, xyz"));
  EXPECT_NE(e.find("task.jobs[0].place"), std::string::npos) << e;
  EXPECT_NE(e.find("no fixture"), std::string::npos) << e;
}

TEST(TransferScenario, AWorkpieceNotOnThePickStationIsRefused) {
  const std::string e = loadError(
      variantOf("transfer_line", "xyz: [2.950, -0.850, 0.9021]", "xyz: [5.950, -0.850, 0.9021]"));
  EXPECT_NE(e.find("task.jobs"), std::string::npos) << e;
  EXPECT_NE(e.find("does not lie on the first job's pick station"), std::string::npos) << e;
}

}  // namespace
}  // namespace mmh::sim
