#include "mmh/common/config.hpp"

#include <gtest/gtest.h>

#include "mmh/common/camera_model.hpp"

namespace mmh {
namespace {

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigNode, ReadsTypedValues) {
  const auto n =
      ConfigNode::loadString("a: 1.5\nb: 3\nc: true\nd: hello\ne: [1, 2, 3]\n", "t.yaml");
  EXPECT_DOUBLE_EQ(n.number("a", 0, 2), 1.5);
  EXPECT_EQ(n.integer("b", 0, 5), 3);
  EXPECT_TRUE(n.boolean("c"));
  EXPECT_EQ(n.string("d"), "hello");
  EXPECT_EQ(n.numbers("e", 3, 0, 5), (std::vector<double>{1, 2, 3}));
  EXPECT_NO_THROW(n.finish());
}

TEST(ConfigNode, UnknownKeyNamesFileLineAndPath) {
  const auto n = ConfigNode::loadString("base:\n  width_m: 1\n  widht_m: 2\n", "robot.yaml");
  EXPECT_DOUBLE_EQ(n.child("base").number("width_m", 0, 2), 1.0);
  EXPECT_EQ(errorOf([&] { n.finish(); }), "robot.yaml:3: base.widht_m: unknown key");
}

TEST(ConfigNode, MissingKeyWrongTypeAndRange) {
  const auto n = ConfigNode::loadString("a: x\nb: 7\nsub:\n  c: 1\n", "f.yaml");
  EXPECT_EQ(errorOf([&] { n.number("a", 0, 1); }), "f.yaml:1: a: expected a number");
  EXPECT_EQ(errorOf([&] { n.number("b", 0, 5); }), "f.yaml:2: b: must be in [0, 5], got 7");
  EXPECT_EQ(errorOf([&] { n.child("sub").number("d", 0, 1); }),
            "f.yaml:4: sub.d: missing required key");
  EXPECT_EQ(errorOf([&] { n.child("a"); }), "f.yaml:1: a: must be a map of keys");
}

TEST(ConfigNode, MalformedYamlAndMissingFile) {
  EXPECT_NE(
      errorOf([] { ConfigNode::loadString("a: [1, 2\nb: 3\n", "bad.yaml"); }).find("bad.yaml:"),
      std::string::npos);
  EXPECT_EQ(errorOf([] { ConfigNode::loadFile("/nonexistent/x.yaml"); }),
            "/nonexistent/x.yaml: cannot open file");
}

TEST(ConfigNode, ListsReportTheirIndex) {
  const auto n = ConfigNode::loadString("items:\n  - {v: 1}\n  - {v: 1, w: 2}\n", "l.yaml");
  for (const auto& item : n.list("items")) item.number("v", 0, 2);
  EXPECT_EQ(errorOf([&] { n.finish(); }), "l.yaml:3: items[1].w: unknown key");
}

TEST(CameraConfig, FieldOfViewFromFocalLength) {
  // hfov 48 deg on 640 px: fx = 320 / tan(24 deg) = 718.7318 px; vfov = 2 atan(240 / fx).
  const auto c = loadCameraConfig(
      ConfigNode::loadString("width_px: 640\nheight_px: 480\nhfov_deg: 48\n", "c"));
  EXPECT_NEAR(c.wide.fx, 718.7318, 1e-3);
  EXPECT_NEAR(c.atZoom(2.0).fx, 2 * 718.7318, 2e-3);
  EXPECT_NEAR(c.wide.vfovRad() * 180 / 3.14159265358979, 36.9305, 1e-3);
}

TEST(CameraConfig, ImpossibleFieldOfViewIsRejected) {
  const auto n =
      ConfigNode::loadString("width_px: 640\nheight_px: 480\nhfov_deg: 190\n", "cam.yaml");
  EXPECT_EQ(errorOf([&] { loadCameraConfig(n); }),
            "cam.yaml:3: hfov_deg: impossible field of view, must be in (1, 170) degrees");
  const auto m = ConfigNode::loadString(
      "width_px: 640\nheight_px: 480\nfx: 1\nfy: 1\ncx: 320\ncy: 240\n", "cam2.yaml");
  EXPECT_NE(errorOf([&] { loadCameraConfig(m); }).find("impossible horizontal field of view"),
            std::string::npos);
}

}  // namespace
}  // namespace mmh
