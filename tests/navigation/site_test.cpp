// The site graph (config/site.yaml's nodes and edges): shortest routes and the turns on them,
// checked against routes worked out by hand, and the graphs that are refused.
#include "mmh/navigation/site.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "mmh/common/error.hpp"

namespace mmh::navigation {
namespace {

/// A loop A -> J -> (left, 3 m) B -> C, J -> (right, 1 m) D -> C, C -> A: from J the short way
/// to C is right through D (1 + 1.5 = 2.5 m against 3 + 1 = 4 m).
Site loopSite() {
  Site s;
  s.stations = {{"a", 0.12}, {"b", 0.17}, {"c", 0.22}, {"d", 0.32}};
  s.junctions = {{"j", 0.27, NodeKind::kJunction}};
  s.edges = {{"a", "j", 1.0, std::nullopt}, {"j", "b", 3.0, Turn::kLeft},
             {"j", "d", 1.0, Turn::kRight}, {"b", "c", 1.0, std::nullopt},
             {"d", "c", 1.5, std::nullopt}, {"c", "a", 2.0, std::nullopt}};
  return s;
}

TEST(SiteGraph, TheRouteIsTheShortestWayWithTheTurnsAtItsJunctions) {
  const Site s = loopSite();
  ASSERT_FALSE(s.validate()) << s.validate().message;
  const auto r = s.route("a", "c");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->nodes, (std::vector<std::string>{"a", "j", "d", "c"}));
  EXPECT_DOUBLE_EQ(r->length_m, 1.0 + 1.0 + 1.5);
  ASSERT_EQ(r->turns.size(), 1u);
  EXPECT_EQ(r->turns[0].junction, "j");
  EXPECT_EQ(r->turns[0].turn, Turn::kRight);
  // To B the only way is left at the junction; from C on round the loop.
  const auto to_b = s.route("c", "b");
  ASSERT_TRUE(to_b);
  EXPECT_EQ(to_b->nodes, (std::vector<std::string>{"c", "a", "j", "b"}));
  EXPECT_EQ(to_b->turns[0].turn, Turn::kLeft);
  // Already there; and a junction is not a station one can be sent to.
  EXPECT_EQ(s.route("c", "c")->nodes, (std::vector<std::string>{"c"}));
  EXPECT_FALSE(s.route("a", "j"));
}

TEST(SiteGraph, AStationTheMarksDoNotLeadToHasNoRoute) {
  Site s = loopSite();
  s.edges.pop_back();  // no way from C back to A
  ASSERT_FALSE(s.validate());
  EXPECT_FALSE(s.route("c", "a"));
  EXPECT_TRUE(s.route("a", "c"));
}

TEST(SiteGraph, WithoutEdgesTheSiteHasOnePathAndEveryStationIsReached) {
  Site s;
  s.stations = {{"a", 0.12}, {"b", 0.17}};
  const auto r = s.route("a", "b");
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->turns.empty());
}

TEST(SiteGraph, BrokenGraphsAreRefusedWithTheirKey) {
  const auto problem = [](const std::function<void(Site*)>& edit) {
    Site s = loopSite();
    edit(&s);
    return s.validate();
  };
  // A junction's ring sized like a station's: the robot could not tell them apart.
  const SiteProblem codes = problem([](Site* s) { s->junctions[0].ring_outer_radius_m = 0.23; });
  EXPECT_EQ(codes.key, "stations");
  EXPECT_NE(codes.message.find("'c' and 'j' are too close"), std::string::npos) << codes.message;
  const SiteProblem unknown = problem([](Site* s) { s->edges[0].to = "q"; });
  EXPECT_EQ(unknown.key, "edges");
  EXPECT_NE(unknown.message.find("no node 'q'"), std::string::npos);
  const SiteProblem two_right = problem([](Site* s) { s->edges[1].turn = Turn::kRight; });
  EXPECT_NE(two_right.message.find("two right branches"), std::string::npos);
  const SiteProblem one_branch = problem([](Site* s) { s->edges.erase(s->edges.begin() + 1); });
  EXPECT_NE(one_branch.message.find("needs at least two edges"), std::string::npos);
  const SiteProblem no_turn = problem([](Site* s) { s->edges[2].turn.reset(); });
  EXPECT_NE(no_turn.message.find("needs turn"), std::string::npos);
  // A station's marks may not split: only a junction's ring tells the robot which way to go.
  const SiteProblem split = problem([](Site* s) {
    s->edges.push_back({"a", "b", 1.0, std::nullopt});
  });
  EXPECT_NE(split.message.find("'a' has two edges leaving it"), std::string::npos);
}

TEST(SiteGraph, TheShippedJunctionSiteLoadsAndABadEdgeNamesItsKey) {
  const Site s = loadSiteFile(std::string(MMH_CONFIG_DIR) + "/sites/junction.yaml");
  ASSERT_EQ(s.junctions.size(), 1u);
  EXPECT_EQ(s.identify(0.268)->name, "junction_1");
  EXPECT_EQ(s.identify(0.268)->kind, NodeKind::kJunction);
  EXPECT_EQ(s.route("station_a", "station_b")->turns[0].turn, Turn::kStraight);
  // The same file with the right branch's turn misspelt.
  std::ifstream in(std::string(MMH_CONFIG_DIR) + "/sites/junction.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find("turn: right"), 11, "turn: rihgt");
  const auto path = std::filesystem::temp_directory_path() / "mmh_site_bad_turn.yaml";
  std::ofstream(path) << text;
  try {
    loadSiteFile(path.string());
    ADD_FAILURE() << "loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("edges[2].turn"), std::string::npos) << e.what();
  }
}

TEST(SiteGraph, OnTheShippedLoopSiteEveryStationIsReachedFromEveryOtherByDrivingOn) {
  const Site s = loadSiteFile(std::string(MMH_CONFIG_DIR) + "/sites/loop.yaml");
  EXPECT_FALSE(s.validate());
  const std::vector<std::string> names = {"station_a", "station_b", "station_c", "station_d"};
  for (const auto& from : names) {
    for (const auto& to : names) {
      if (from != to) {
        EXPECT_TRUE(s.route(from, to)) << from << " -> " << to;
      }
    }
  }
  // By hand from the file's edges: A -> B -> C on the loop, no junction on the way.
  const auto ac = s.route("station_a", "station_c");
  ASSERT_TRUE(ac);
  EXPECT_EQ(ac->nodes, (std::vector<std::string>{"station_a", "station_b", "station_c"}));
  EXPECT_NEAR(ac->length_m, 7.857 + 8.457, 1e-9);
  EXPECT_TRUE(ac->turns.empty());
  // C -> D: to the junction, right onto the spur (4.857 + 3.893); C -> A: straight on there.
  const auto cd = s.route("station_c", "station_d");
  ASSERT_TRUE(cd);
  EXPECT_NEAR(cd->length_m, 4.857 + 3.893, 1e-9);
  ASSERT_EQ(cd->turns.size(), 1u);
  EXPECT_EQ(cd->turns[0].turn, Turn::kRight);
  const auto ca = s.route("station_c", "station_a");
  ASSERT_TRUE(ca);
  EXPECT_NEAR(ca->length_m, 4.857 + 10.657, 1e-9);
  EXPECT_EQ(ca->turns[0].turn, Turn::kStraight);
  // D -> B: out of the spur back onto the loop (a merge: no junction, no turn), then past A.
  const auto db = s.route("station_d", "station_b");
  ASSERT_TRUE(db);
  EXPECT_EQ(db->nodes, (std::vector<std::string>{"station_d", "station_a", "station_b"}));
  EXPECT_NEAR(db->length_m, 7.350 + 7.857, 1e-9);
  EXPECT_TRUE(db->turns.empty());
  // Only the spur's way out merges (its edge says `merge: true`); C -> A passes the merge.
  EXPECT_TRUE(db->merges);
  EXPECT_FALSE(ca->merges);
  EXPECT_FALSE(cd->merges);
  EXPECT_FALSE(ac->merges);
}

}  // namespace
}  // namespace mmh::navigation
