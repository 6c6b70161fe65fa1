// The mission plan of a task, against the order written out by hand.
#include "mmh/mission/plan.hpp"

#include <gtest/gtest.h>

#include "mmh/navigation/site.hpp"

namespace mmh::mission {
namespace {

TEST(Plan, AJobIsRouteDockPickLeaveRouteDockPlaceAndJobsAreJoinedByALeave) {
  Task t;
  t.jobs = {{"station_a", "station_c"}, {"station_b", "station_d"}};
  EXPECT_EQ(describe(planOf(t)),
            "navigate(station_a), dock(station_a), pick(station_a), leave(station_a), "
            "navigate(station_c), dock(station_c), place(station_c), leave(station_c), "
            "navigate(station_b), dock(station_b), pick(station_b), leave(station_b), "
            "navigate(station_d), dock(station_d), place(station_d)");
}

TEST(Plan, AJobThatPicksWhereTheLastPlacedPicksThereAtOnce) {
  Task t;
  t.jobs = {{"station_a", "station_c"}, {"station_c", "station_b"}};
  EXPECT_EQ(describe(planOf(t)),
            "navigate(station_a), dock(station_a), pick(station_a), leave(station_a), "
            "navigate(station_c), dock(station_c), place(station_c), pick(station_c), "
            "leave(station_c), navigate(station_b), dock(station_b), place(station_b)");
}

TEST(Plan, OnASiteGraphEachNavigateCarriesItsRoutesTurns) {
  navigation::Site site;
  site.stations = {{"a", 0.12}, {"b", 0.17}, {"c", 0.22}};
  site.junctions = {{"j", 0.27, navigation::NodeKind::kJunction}};
  site.edges = {{"a", "j", 1.0, std::nullopt},
                {"j", "b", 2.0, navigation::Turn::kLeft},
                {"j", "c", 2.0, navigation::Turn::kRight},
                {"b", "a", 3.0, std::nullopt},
                {"c", "a", 3.0, std::nullopt}};
  Task t;
  t.start_before = "a";
  t.jobs = {{"a", "c"}, {"c", "b"}};
  // Hand: a -> j right -> c; then c -> a -> j left -> b.
  EXPECT_EQ(describe(planOf(t, site)),
            "navigate(a), dock(a), pick(a), leave(a), navigate(c via j right), dock(c), "
            "place(c), pick(c), leave(c), navigate(b via j left), dock(b), place(b)");
}

TEST(Plan, TheSingleStationTasksKeepTheirMeaning) {
  Task go;
  go.goal_station = "station_b";
  EXPECT_EQ(describe(planOf(go)), "navigate(station_b)");
  Task dock = go;
  dock.dock = true;
  EXPECT_EQ(describe(planOf(dock)), "navigate(station_b), dock(station_b)");
  Task pick = dock;
  pick.pick = true;
  EXPECT_EQ(describe(planOf(pick)), "navigate(station_b), dock(station_b), pick(station_b)");
  Task docked = pick;
  docked.start_docked = true;
  EXPECT_EQ(describe(planOf(docked)), "pick(station_b)");
}

}  // namespace
}  // namespace mmh::mission
