// The mission plan of a task, against the order written out by hand.
#include "mmh/mission/plan.hpp"

#include <gtest/gtest.h>

namespace mmh::mission {
namespace {

TEST(Plan, AJobIsRouteDockPickLeaveRouteDockPlaceAndJobsAreJoinedByALeave) {
  Task t;
  t.jobs = {{"station_a", "station_c"}, {"station_c", "station_b"}};
  EXPECT_EQ(describe(planOf(t)),
            "navigate(station_a), dock(station_a), pick(station_a), leave(station_a), "
            "navigate(station_c), dock(station_c), place(station_c), leave(station_c), "
            "navigate(station_c), dock(station_c), pick(station_c), leave(station_c), "
            "navigate(station_b), dock(station_b), place(station_b)");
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
