// The project's VDA 5050 v2.0 schemas: messages written by hand from the specification pass,
// and each kind of violation is named.
#include "mmh/fleet/messages.hpp"

#include <gtest/gtest.h>

#include <regex>

#include "mmh/common/error.hpp"
#include "vda_messages.hpp"

namespace mmh::fleet {
namespace {

const MessageValidator& validator() {
  static const MessageValidator v(MMH_CONFIG_DIR "/vda5050");
  return v;
}

TEST(VdaSchemas, TheSpecsExampleMessagesPass) {
  EXPECT_EQ(
      validator().check("order",
                        test::order("o", 0, {{"station_a", true, {{"pick", "p"}}}, {"station_b"}})),
      "");
  EXPECT_EQ(validator().check("instantActions", test::instantAction(3, "cancelOrder", "c1")), "");
  Json conn = test::header(0);
  conn["connectionState"] = "ONLINE";
  EXPECT_EQ(validator().check("connection", conn), "");
  Json state = test::header(1);
  state.update({{"orderId", ""},
                {"orderUpdateId", 0},
                {"lastNodeId", ""},
                {"lastNodeSequenceId", 0},
                {"driving", false},
                {"operatingMode", "AUTOMATIC"},
                {"nodeStates", Json::array()},
                {"edgeStates", Json::array()},
                {"actionStates", Json::array()},
                {"batteryState", {{"batteryCharge", 80.0}, {"charging", false}}},
                {"errors", Json::array()},
                {"safetyState", {{"eStop", "NONE"}, {"fieldViolation", false}}}});
  EXPECT_EQ(validator().check("state", state), "");
  state["operatingMode"] = "SLEEPY";
  EXPECT_NE(validator().check("state", state).find("operatingMode"), std::string::npos);
}

TEST(VdaSchemas, EachViolationIsNamed) {
  Json o = test::order("o", 0, {{"station_a"}, {"station_b"}});
  o.erase("orderUpdateId");
  EXPECT_NE(validator().check("order", o).find("orderUpdateId"), std::string::npos)
      << validator().check("order", o);
  o = test::order("o", 0, {{"station_a"}, {"station_b"}});
  o["nodes"][1]["released"] = "yes";
  EXPECT_NE(validator().check("order", o).find("released"), std::string::npos)
      << validator().check("order", o);
  o = test::order("o", 0, {{"station_a", true, {{"pick", "p"}}}});
  o["nodes"][0]["actions"][0]["blockingType"] = "SOMETIMES";
  EXPECT_NE(validator().check("order", o).find("blockingType"), std::string::npos);
  o = test::order("o", 0, {{"station_a"}});
  o["timestamp"] = "yesterday";
  EXPECT_NE(validator().check("order", o).find("timestamp"), std::string::npos);
  o["timestamp"] = "2026-12-17T12:00:00.000Z";
  o["headerId"] = -1;
  EXPECT_NE(validator().check("order", o).find("headerId"), std::string::npos);
  EXPECT_NE(validator().check("order", Json::array()), "");
  EXPECT_NE(validator().check("nonsense", o), "");
}

TEST(VdaSchemas, AMissingSchemaNamesItsFile) {
  try {
    MessageValidator v("/nonexistent");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/order.schema.json"), std::string::npos);
  }
}

TEST(VdaSchemas, TimestampsAreIsoUtcWithMilliseconds) {
  const std::string t = isoTimestamp();
  EXPECT_TRUE(std::regex_match(t, std::regex(R"(\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}\.\d{3}Z)")))
      << t;
  EXPECT_EQ(isoTimestamp(std::chrono::system_clock::time_point(std::chrono::milliseconds(1500))),
            "1970-01-01T00:00:01.500Z");
}

}  // namespace
}  // namespace mmh::fleet
