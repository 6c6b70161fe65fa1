// `mmh perceive` end to end: a rendered PNG and a camera file in, detections.json out, compared
// with the simulator's ground truth.
#include "perceive.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "mmh/common/geometry.hpp"
#include "mmh/sim/renderer.hpp"

namespace mmh::app {
namespace {

TEST(Perceive, CameraFileImageAndJsonAgreeWithGroundTruth) {
  const std::string cfg = MMH_CONFIG_DIR;
  const auto dir = std::filesystem::temp_directory_path() / "mmh_perceive_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  // The shipped camera file: the navigation pose, 178.5 cm up, 62 deg down.
  const PosedCamera cam = loadPosedCamera(cfg + "/perceive_camera.yaml");
  // Independent of the file's body-to-optical convention: the optical axis must point forward
  // and 62 deg down, image x to the right.
  EXPECT_NEAR(cam.X_BC.translation().z(), 1.785, 1e-9);
  EXPECT_NEAR(cam.X_BC.linear().col(2).z(), -std::sin(deg2rad(62)), 1e-9);
  EXPECT_GT(cam.X_BC.linear().col(2).x(), 0.0);
  EXPECT_NEAR(cam.X_BC.linear().col(0).y(), -1.0, 1e-9);

  // (ahead, yaw) with the whole 0.30 m strip in view: the view ends 1.88 m ahead, so at 1.8 m the
  // strip lies across the view.
  const std::vector<std::pair<double, double>> cases = {
      {0.5, -30}, {0.5, 0}, {0.5, 25}, {1.0, -30}, {1.0, 0}, {1.0, 25},
      {1.5, -30}, {1.5, 0}, {1.5, 25}, {1.8, 90},  {1.8, 75}};
  for (const auto& [ahead, yaw_deg] : cases) {
    sim::World w;
    sim::FloorMark m;
    m.X_WK = {cam.X_BC.translation().x() + ahead, 0.05, deg2rad(yaw_deg)};
    m.length_m = 0.30;
    m.width_m = 0.05;
    w.marks.push_back(m);
    sim::Renderer r(w);
    cv::Mat img;
    r.render(cam.X_BC, cam.intrinsics, 2.0, 3, 0, img);  // B = W
    const std::string png = (dir / "frame.png").string();
    ASSERT_TRUE(cv::imwrite(png, img));
    const auto out = perceiveImage(png, cfg + "/perceive_camera.yaml", cfg + "/perception.yaml",
                                   (dir / "out").string());
    ASSERT_EQ(out["detections"].size(), 1u) << "ahead " << ahead << " yaw " << yaw_deg;
    const auto& d = out["detections"][0];
    EXPECT_EQ(d["type"], "strip");
    const double x = d["ground_xy_m"][0], y = d["ground_xy_m"][1];
    EXPECT_LT(std::hypot(x - m.X_WK.x, y - m.X_WK.y), 0.02) << "ahead " << ahead;
    const double err = std::abs(wrapAngle(d["orientation_rad"].get<double>() - m.X_WK.yaw));
    EXPECT_LT(rad2deg(std::min(err, kPi - err)), 1.0) << "ahead " << ahead << " yaw " << yaw_deg;
    // What the file says is what the command wrote.
    std::ifstream f(dir / "out" / "detections.json");
    const auto written = nlohmann::json::parse(f);
    EXPECT_EQ(written["detections"], out["detections"]);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace mmh::app
