#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "mmh/common/error.hpp"
#include "mmh/drivers/camera.hpp"

namespace mmh::drivers {
namespace {

CameraConfig smallCamera() {
  CameraConfig c;
  c.wide.width = 64;
  c.wide.height = 48;
  c.wide.fx = c.wide.fy = 60;
  c.wide.cx = 32;
  c.wide.cy = 24;
  c.frame_rate_hz = 10;
  return c;
}

std::filesystem::path tempDir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

TEST(ReplayCamera, ReplaysAFolderInNameOrderAtTheFrameRate) {
  const auto dir = tempDir("mmh_replay_test");
  for (int i : {2, 0, 1}) {
    cv::Mat img(48, 64, CV_8UC3, cv::Scalar(10 * i, 20, 30));
    cv::imwrite((dir / ("f" + std::to_string(i) + ".png")).string(), img);
  }
  std::ofstream((dir / "notes.txt").string()) << "ignored";
  ReplayCamera cam(dir.string(), smallCamera());
  EXPECT_EQ(cam.size(), 3u);
  Frame f;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(cam.grab(f));
    EXPECT_EQ(f.bgr.at<cv::Vec3b>(0, 0)[0], 10 * i);
    EXPECT_DOUBLE_EQ(f.stamp_s, i / 10.0);
  }
  EXPECT_FALSE(cam.grab(f));
  cam.setZoom(50.0);
  EXPECT_DOUBLE_EQ(cam.zoom(), 10.0);  // clamped to the lens
  EXPECT_DOUBLE_EQ(cam.intrinsics().fx, 600.0);
  std::filesystem::remove_all(dir);
}

TEST(ReplayCamera, MissingOrEmptyFolderIsAnInputError) {
  EXPECT_THROW(ReplayCamera("/nonexistent/frames", smallCamera()), InputError);
  const auto dir = tempDir("mmh_replay_empty");
  EXPECT_THROW(ReplayCamera(dir.string(), smallCamera()), InputError);
}

TEST(VideoCaptureCamera, ReadsAVideoFileAndRejectsAMissingOne) {
  const auto dir = tempDir("mmh_video_test");
  const std::string file = (dir / "clip.avi").string();
  {
    cv::VideoWriter w(file, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(64, 48));
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 5; ++i) w.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(0, 40 * i, 200)));
  }
  VideoCaptureCamera cam(file, smallCamera());
  Frame f;
  int n = 0;
  while (cam.grab(f)) {
    EXPECT_EQ(f.bgr.cols, 64);
    EXPECT_NEAR(f.bgr.at<cv::Vec3b>(24, 32)[1], 40 * n, 8);  // JPEG is lossy
    ++n;
  }
  EXPECT_EQ(n, 5);
  EXPECT_THROW(VideoCaptureCamera((dir / "missing.avi").string(), smallCamera()), InputError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace mmh::drivers
