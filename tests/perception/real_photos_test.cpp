// Real photographs without any floor mark (OpenCV's sample images, Debian package opencv-doc,
// installed by scripts/install_deps.sh: fruit, an orange, buildings, faces, a fish, graffiti,
// wood, street scenes), each resized to 640x480 and seen from the navigation pose: no landmark
// may come out of them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mmh/common/geometry.hpp"
#include "mmh/perception/landmarks.hpp"

namespace mmh::perception {
namespace {

constexpr const char* kImages = "/usr/share/doc/opencv-doc/examples/data";

TEST(RealPhotos, NoMarksInPhotographsWithoutMarks) {
  namespace fs = std::filesystem;
  ASSERT_TRUE(fs::is_directory(kImages)) << kImages << " missing: install opencv-doc";
  const CameraIntrinsics k =
      loadCameraFile(std::string(MMH_CONFIG_DIR) + "/camera.yaml").atZoom(1.0);
  const Eigen::Isometry3d X_BC =
      makePose({0.3979, 0.0, 1.785}, 0, deg2rad(62), 0) * opticalInBody();
  const PerceptionConfig pc = loadPerceptionFile(std::string(MMH_CONFIG_DIR) + "/perception.yaml");
  const GroundProjector proj(k, X_BC);
  LandmarkDetector det(pc.landmarks);
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(kImages)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  int images = 0, candidates = 0;
  std::map<std::string, int> reasons;
  for (const auto& f : files) {
    const cv::Mat raw = cv::imread(f.string(), cv::IMREAD_COLOR);
    if (raw.empty()) continue;
    cv::Mat img;
    cv::resize(raw, img, cv::Size(k.width, k.height), 0, 0, cv::INTER_AREA);
    ++images;
    const auto lms = det.detect(img, proj);
    EXPECT_TRUE(lms.empty()) << f.filename() << ": " << lms.size() << " mark(s), the first a "
                             << toString(lms.front().type) << " at " << lms.front().p_BK.transpose()
                             << " (" << lms.front().length_m << " x " << lms.front().width_m
                             << " m, area " << lms.front().blob.area_px << " px, aspect "
                             << lms.front().blob.aspect_ratio << ")";
    for (const auto& c : det.rejected()) {
      ++reasons[c.reason];
    }
    candidates += static_cast<int>(det.rejected().size());
  }
  std::printf("%d photographs, %d mark-coloured candidates, all rejected:", images, candidates);
  for (const auto& [r, n] : reasons) std::printf(" %s %d", r.c_str(), n);
  std::printf("\n");
  EXPECT_GE(images, 50);
}

}  // namespace
}  // namespace mmh::perception
