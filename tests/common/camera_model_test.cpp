#include "mmh/common/camera_model.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "mmh/common/error.hpp"

namespace mmh {
namespace {

namespace fs = std::filesystem;

/// A camera_info file as ROS camera_calibration writes it (ost.yaml).
constexpr const char* kOst = R"(image_width: 640
image_height: 480
camera_name: narrow_stereo
camera_matrix:
  rows: 3
  cols: 3
  data: [712.5, 0.0, 318.2, 0.0, 710.9, 241.7, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.12, 0.031, 0.0004, -0.0007, 0.0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
projection_matrix:
  rows: 3
  cols: 4
  data: [700.1, 0.0, 317.9, 0.0, 0.0, 705.3, 241.0, 0.0, 0.0, 0.0, 1.0, 0.0]
)";

class CameraInfo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("mmh_caminfo_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  std::string errorOf(const std::string& path) {
    try {
      loadCameraFile(path);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(CameraInfo, ARosCameraInfoFileGivesTheIntrinsicsAndDistortion) {
  write("ost.yaml", kOst);
  const std::string cam =
      write("camera.yaml", "camera:\n  camera_info: ost.yaml\n  zoom_range: [1, 10]\n");
  const CameraConfig c = loadCameraFile(cam);
  EXPECT_EQ(c.wide.width, 640);
  EXPECT_EQ(c.wide.height, 480);
  // K, not P: mmh undistorts with K and the distortion coefficients, as OpenCV's model.
  EXPECT_DOUBLE_EQ(c.wide.fx, 712.5);
  EXPECT_DOUBLE_EQ(c.wide.fy, 710.9);
  EXPECT_DOUBLE_EQ(c.wide.cx, 318.2);
  EXPECT_DOUBLE_EQ(c.wide.cy, 241.7);
  EXPECT_DOUBLE_EQ(c.wide.distortion[0], -0.12);
  EXPECT_DOUBLE_EQ(c.wide.distortion[3], -0.0007);
  EXPECT_DOUBLE_EQ(c.zoom_max, 10.0);
  // Same as the inline form of the same numbers.
  const CameraConfig inl = loadCameraFile(write(
      "inline.yaml",
      "camera:\n  width_px: 640\n  height_px: 480\n  fx: 712.5\n  fy: 710.9\n  cx: 318.2\n"
      "  cy: 241.7\n  distortion: [-0.12, 0.031, 0.0004, -0.0007, 0.0]\n  zoom_range: [1, 10]\n"));
  EXPECT_EQ(inl.wide.fx, c.wide.fx);
  EXPECT_EQ(inl.wide.distortion, c.wide.distortion);
}

TEST_F(CameraInfo, BadCameraInfoFilesNameTheFileAndTheKey) {
  const std::string cam = write("camera.yaml", "camera:\n  camera_info: ost.yaml\n");
  EXPECT_NE(errorOf(cam).find("ost.yaml: cannot open file"), std::string::npos) << errorOf(cam);

  std::string fisheye = kOst;
  fisheye.replace(fisheye.find("plumb_bob"), 9, "equidistant");
  write("ost.yaml", fisheye);
  EXPECT_NE(errorOf(cam).find("ost.yaml:8: distortion_model: must be plumb_bob"), std::string::npos)
      << errorOf(cam);

  std::string short_k = kOst;
  short_k.replace(short_k.find("0.0, 0.0, 1.0]\ndistortion_model"), 14, "0.0, 0.0]");
  write("ost.yaml", short_k);
  EXPECT_NE(errorOf(cam).find("camera_matrix.data: expected 9 numbers"), std::string::npos)
      << errorOf(cam);

  write("ost.yaml", std::string(kOst) + "extra_key: 1\n");
  EXPECT_NE(errorOf(cam).find("extra_key: unknown key"), std::string::npos) << errorOf(cam);

  write("ost.yaml", kOst);
  const std::string both = write("both.yaml", "camera:\n  camera_info: ost.yaml\n  hfov_deg: 48\n");
  EXPECT_NE(errorOf(both).find("camera.hfov_deg: give either camera_info"), std::string::npos)
      << errorOf(both);
}

}  // namespace
}  // namespace mmh
