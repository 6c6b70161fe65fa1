// The fused first pass (filter + one table for floor and mark colour) and the own binary
// morphology, checked byte for byte against what they replace: cv::GaussianBlur, the exact HSI
// band test (thresholdHsi), the floor model's table on the filtered frame, and OpenCV's erode,
// dilate and morphologyEx (through the masks' bits); the table's cell verdicts against all 512
// colours of each cell.
#include "mmh/perception/pixel_classes.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgproc.hpp>
#include <random>

#include "mmh/common/error.hpp"
#include "mmh/perception/floor_model.hpp"
#include "mmh/perception/landmarks.hpp"
#include "mmh/scenario/scenario.hpp"
#include "mmh/sim/renderer.hpp"

namespace mmh::perception {
namespace {

int differing(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::compare(a, b, d, cv::CMP_NE);
  return cv::countNonZero(d.reshape(1));
}

cv::Mat renderScenario(const std::string& name, const Pose2& X_WB) {
  const sim::Scenario sc = sim::loadScenario(std::string(MMH_CONFIG_DIR) + "/scenarios/" + name);
  const CameraIntrinsics k = sc.robot.camera.atZoom(1.0);
  const Eigen::Isometry3d X_BC = sc.robot.arm.cameraPose(sc.robot.arm.namedPose("navigate"));
  sim::Renderer r(sc.world);
  cv::Mat frame;
  r.render(X_WB.to3d() * X_BC, k, 2.0, 1, 0, frame);
  return frame;
}

/// Random colours, many of them near the marks' orange and near grey (where the band's and the
/// saturation test's boundaries lie), in blocks so the filter mixes them.
cv::Mat randomImage(cv::Size size, uint64_t seed) {
  std::mt19937_64 rng(seed);
  cv::Mat img(size, CV_8UC3);
  std::uniform_int_distribution<int> any(0, 255), kind(0, 2), jitter(-40, 40);
  for (int v = 0; v < size.height; ++v) {
    for (int u = 0; u < size.width; ++u) {
      cv::Vec3b& p = img.at<cv::Vec3b>(v, u);
      switch (kind(rng)) {
        case 0:
          p = cv::Vec3b(cv::saturate_cast<uint8_t>(40 + jitter(rng)),
                        cv::saturate_cast<uint8_t>(120 + jitter(rng)),
                        cv::saturate_cast<uint8_t>(220 + jitter(rng)));
          break;
        case 1: {
          const int g = any(rng);
          p = cv::Vec3b(cv::saturate_cast<uint8_t>(g + jitter(rng) / 4),
                        cv::saturate_cast<uint8_t>(g + jitter(rng) / 4),
                        cv::saturate_cast<uint8_t>(g + jitter(rng) / 4));
          break;
        }
        default:
          p = cv::Vec3b(static_cast<uint8_t>(any(rng)), static_cast<uint8_t>(any(rng)),
                        static_cast<uint8_t>(any(rng)));
      }
    }
  }
  return img;
}

void expectSameAsReference(const cv::Mat& bgr, const HsiBand& band, const FloorModel* floor) {
  PixelClassTable table(band);
  if (floor) table.setFloor(floor->table(), 1);
  cv::Mat filtered, classes, mark, mark_ref, filtered_ref;
  classifyPixels(bgr, table, filtered, classes);
  weightedAverageFilter(bgr, filtered_ref);
  EXPECT_EQ(differing(filtered, filtered_ref), 0) << bgr.size();
  thresholdHsi(filtered_ref, band, mark_ref);
  classMask(classes, kMarkPixel, mark);
  EXPECT_EQ(differing(mark, mark_ref), 0) << bgr.size();
  int floor_wrong = 0;
  for (int v = 0; v < bgr.rows; ++v) {
    for (int u = 0; u < bgr.cols; ++u) {
      const bool expected = floor && floor->isFloorBgr(filtered_ref.ptr<uint8_t>(v) + 3 * u);
      floor_wrong += ((classes.at<uint8_t>(v, u) & kFloorPixel) != 0) != expected;
    }
  }
  EXPECT_EQ(floor_wrong, 0) << bgr.size();
}

TEST(PixelClasses, RenderedFramesMatchFilterBandAndFloorTable) {
  const PerceptionConfig pc = loadPerceptionFile(std::string(MMH_CONFIG_DIR) + "/perception.yaml");
  for (const auto& [name, pose] : std::vector<std::pair<std::string, Pose2>>{
           {"turn90.yaml", {2.2, 0.0, 0.0}}, {"obstacles_beside.yaml", {1.2, 0.0, 0.0}}}) {
    const cv::Mat frame = renderScenario(name, pose);
    ObstacleDetector obstacles(pc.obstacles);
    ASSERT_GT(obstacles.learnFloor(frame, cv::Mat()), 0) << name;
    SCOPED_TRACE(name);
    expectSameAsReference(frame, pc.landmarks.band, &obstacles.floorModel());
  }
}

TEST(PixelClasses, RandomImagesAndBandsMatchTheExactTest) {
  HsiBand wrapping;  // red: through 0 deg
  wrapping.hue_min_deg = 340.0;
  wrapping.hue_max_deg = 20.0;
  wrapping.sat_min = 0.2;
  HsiBand wide;  // wider than 180 deg: the complement is tested
  wide.hue_min_deg = 30.0;
  wide.hue_max_deg = 250.0;
  wide.sat_min = 0.1;
  wide.int_min = 0.3;
  wide.int_max = 0.9;
  uint64_t seed = 1;
  for (const HsiBand& band : {HsiBand{}, wrapping, wide}) {
    for (const cv::Size size :
         {cv::Size(640, 480), cv::Size(2, 2), cv::Size(1, 7), cv::Size(5, 1), cv::Size(33, 17)}) {
      expectSameAsReference(randomImage(size, seed++), band, nullptr);
    }
  }
}

TEST(PixelClasses, AWindowIsFilteredWithItsRealNeighbours) {
  // The pick's look segments a window of the frame: its filtered pixels are the whole frame's
  // filtered pixels in the window (the neighbours outside it are real; replicated only at the
  // frame's own border). cv::GaussianBlur on a submatrix gives neither this nor the isolated
  // window's result at the window's edge (OpenCV 4.6), so the truth is the whole frame blurred,
  // then cut.
  const cv::Mat img = randomImage({200, 150}, 42);
  cv::Mat whole;
  weightedAverageFilter(img, whole);
  const HsiBand band;
  PixelClassTable table(band);
  for (const cv::Rect w :
       {cv::Rect(0, 0, 50, 40), cv::Rect(30, 20, 60, 70), cv::Rect(150, 110, 50, 40),
        cv::Rect(199, 10, 1, 30), cv::Rect(5, 149, 100, 1), cv::Rect(0, 0, 200, 150)}) {
    SCOPED_TRACE(::testing::Message() << w);
    cv::Mat filtered, classes, mark, mark_ref;
    classifyPixels(img(w), table, filtered, classes);
    EXPECT_EQ(differing(filtered, whole(w)), 0);
    thresholdHsi(whole(w), band, mark_ref);
    classMask(classes, kMarkPixel, mark);
    EXPECT_EQ(differing(mark, mark_ref), 0);
  }
}

TEST(PixelClasses, CellVerdictsHoldForEveryColourOfTheCell) {
  // Independent truth: the exact test on all 512 colours of the cell. A verdict of "all" or "none"
  // must hold for every one; "unsure" is allowed anywhere (it only costs the exact test).
  const PerceptionConfig pc = loadPerceptionFile(std::string(MMH_CONFIG_DIR) + "/perception.yaml");
  const MarkBandTest test(pc.landmarks.band);
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> cell(0, 31);
  int all = 0, none = 0, unsure = 0;
  for (int n = 0; n < 6000; ++n) {
    // Half the cells near the orange, the rest anywhere.
    const int r0 = 8 * (n % 2 ? cell(rng) : 24 + cell(rng) % 8);
    const int g0 = 8 * (n % 2 ? cell(rng) : 10 + cell(rng) % 10);
    const int b0 = 8 * (n % 2 ? cell(rng) : cell(rng) % 10);
    const int verdict = test.boxVerdict(r0, g0, b0, 8);
    int inside = 0;
    for (int i = 0; i < 512; ++i)
      inside += test.contains(b0 + (i & 7), g0 + ((i >> 3) & 7), r0 + (i >> 6));
    if (verdict == 1) {
      EXPECT_EQ(inside, 512) << r0 << " " << g0 << " " << b0;
      ++all;
    } else if (verdict == 0) {
      EXPECT_EQ(inside, 0) << r0 << " " << g0 << " " << b0;
      ++none;
    } else {
      ++unsure;
    }
  }
  // The table decides most cells on its own.
  EXPECT_GT(all, 300);
  EXPECT_GT(none, 2000);
  EXPECT_LT(unsure, all + none);
}

cv::Mat randomMask(cv::Size size, double density, uint64_t seed) {
  cv::Mat noise(size, CV_32F);
  cv::theRNG().state = seed;
  cv::randu(noise, 0.0, 1.0);
  cv::Mat m = noise < density;
  // Some solid shapes too, touching the border.
  cv::circle(m, {size.width / 3, size.height / 2}, std::max(1, size.height / 4), 255, cv::FILLED);
  cv::rectangle(m, {size.width - 4, 0}, {size.width, size.height / 2}, 255, cv::FILLED);
  return m;
}

/// The erosion, dilation and opening-then-closing by a k x k square are OpenCV's, byte for byte.
void expectMorphologyIsOpenCvs(const cv::Mat& m, int k) {
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, {k, k});
  cv::Mat ours, ref, tmp;
  erodeSquare(m, k, ours);
  cv::erode(m, ref, kernel);
  EXPECT_EQ(differing(ours, ref), 0);
  dilateSquare(m, k, ours);
  cv::dilate(m, ref, kernel);
  EXPECT_EQ(differing(ours, ref), 0);
  openCloseSquare(m, k, ours);
  cv::morphologyEx(m, tmp, cv::MORPH_OPEN, kernel);
  cv::morphologyEx(tmp, ref, cv::MORPH_CLOSE, kernel);
  EXPECT_EQ(differing(ours, ref), 0);
}

TEST(PixelClasses, MorphologyIsOpenCvsByteForByte) {
  uint64_t seed = 3;
  for (const cv::Size size : {cv::Size(640, 480), cv::Size(1, 9), cv::Size(9, 1), cv::Size(37, 23),
                              cv::Size(63, 12), cv::Size(65, 7), cv::Size(129, 17)}) {
    for (const double density : {0.02, 0.5, 0.97}) {
      const cv::Mat m = randomMask(size, density, seed++);
      for (const int k : {1, 3, 5, 7}) {
        SCOPED_TRACE(::testing::Message() << size << " density " << density << " k " << k);
        expectMorphologyIsOpenCvs(m, k);
      }
    }
  }
}

TEST(BitMask, PackingUnpackingAndOrAreOpenCvsAtEveryWidth) {
  // Widths about the 64-bit word boundaries, where a row's last word is part padding.
  uint64_t seed = 11;
  for (const int width : {1, 7, 63, 64, 65, 127, 128, 129, 640}) {
    SCOPED_TRACE(::testing::Message() << "width " << width);
    cv::Mat classes(9, width, CV_8UC1);
    cv::theRNG().state = seed++;
    cv::randu(classes, 0, 256);
    BitMask bits, other, both;
    cv::Mat ours, ref;
    packNonzero(classes, bits);
    ASSERT_EQ(bits.rows(), 9);
    ASSERT_EQ(bits.cols(), width);
    unpackBits(bits, ours);
    EXPECT_EQ(differing(ours, classes != 0), 0);
    for (const uint8_t bit : {uint8_t{1}, uint8_t{2}, uint8_t{128}}) {
      packClassBit(classes, bit, bits);
      unpackBits(bits, ours);
      cv::Mat masked;
      cv::bitwise_and(classes, cv::Scalar(bit), masked);
      EXPECT_EQ(differing(ours, masked != 0), 0) << int{bit};
      // The padding past the last column stays clear.
      for (int v = 0; v < bits.rows(); ++v) {
        EXPECT_EQ(bits.row(v)[bits.wordsPerRow() - 1] & bits.padBits(), 0u);
      }
    }
    packClassBit(classes, 4, bits);
    packClassBit(classes, 16, other);
    orBits(bits, other, both);
    unpackBits(both, ours);
    cv::Mat masked;
    cv::bitwise_and(classes, cv::Scalar(4 | 16), masked);
    EXPECT_EQ(differing(ours, masked != 0), 0);
  }
}

TEST(BitMask, AnUnpackerReusedFrameAfterFrameWritesEachFrameWhole) {
  // Marks that move, appear and vanish between frames: the words written in one frame and clear
  // in the next must be cleared; every frame equals the mask unpacked afresh.
  MaskUnpacker unpacker;
  BitMask bits;
  for (int frame = 0; frame < 6; ++frame) {
    SCOPED_TRACE(::testing::Message() << "frame " << frame);
    cv::Mat m = cv::Mat::zeros(50, 131, CV_8UC1);
    if (frame % 3 != 2) {
      cv::rectangle(m, {10 + 23 * frame, 5}, {30 + 23 * frame, 40}, 255, cv::FILLED);
    }
    if (frame % 2 == 0) cv::circle(m, {125, 10 + 6 * frame}, 4, 255, cv::FILLED);
    packNonzero(m, bits);
    EXPECT_EQ(differing(unpacker.unpack(bits), m), 0);
  }
  // A new size starts afresh.
  const cv::Mat small = cv::Mat(7, 9, CV_8UC1, cv::Scalar(255));
  packNonzero(small, bits);
  EXPECT_EQ(differing(unpacker.unpack(bits), small), 0);
}

TEST(PixelClasses, MorphologyWiderThanAWordIsOpenCvs) {
  // Squares of radius 63 and more: passes in turn, shifts across two words.
  const cv::Mat m = randomMask(cv::Size(300, 200), 0.002, 41);
  for (const int k : {65, 127, 131}) {
    SCOPED_TRACE(::testing::Message() << "k " << k);
    expectMorphologyIsOpenCvs(m, k);
  }
}

TEST(PixelClasses, MorphologyOfSparseMasksIsOpenCvsByteForByte) {
  // Narrow marks apart in the image, at its borders and in its corners, a thin slanted line, and
  // lone pixels: the passes compute each row only over its nonzero span.
  cv::Mat m = cv::Mat::zeros(480, 640, CV_8UC1);
  cv::rectangle(m, {100, 50}, {130, 200}, 255, cv::FILLED);
  cv::rectangle(m, {0, 300}, {6, 330}, 255, cv::FILLED);
  cv::rectangle(m, {633, 0}, {639, 12}, 255, cv::FILLED);
  cv::rectangle(m, {600, 470}, {639, 479}, 255, cv::FILLED);
  cv::line(m, {300, 100}, {520, 420}, 255, 2);
  cv::circle(m, {400, 240}, 9, 255, cv::FILLED);
  cv::circle(m, {404, 240}, 3, 0, cv::FILLED);  // a hole
  for (const cv::Point p : {cv::Point(1, 1), cv::Point(63, 64), cv::Point(64, 63),
                            cv::Point(638, 240), cv::Point(320, 479), cv::Point(127, 5)}) {
    m.at<uint8_t>(p) = 255;
  }
  for (const cv::Mat& img : {m, cv::Mat(m(cv::Rect(60, 40, 97, 65)).clone())}) {
    for (const int k : {3, 5, 7, 11}) {
      SCOPED_TRACE(::testing::Message() << img.size() << " k " << k);
      expectMorphologyIsOpenCvs(img, k);
    }
  }
}

TEST(PixelClasses, ObstaclesFromTheClassesAreTheObstaclesFromThePixels) {
  // The obstacle segmentation reads the fused pass's floor bits when they come from its model's
  // current table, and looks the floor up itself otherwise: the same mask and feet either way,
  // over frames on which the model adapts (its table changes, the classes go stale and are
  // refreshed on the next frame).
  const sim::Scenario sc =
      sim::loadScenario(std::string(MMH_CONFIG_DIR) + "/scenarios/obstacles_beside.yaml");
  const CameraIntrinsics k = sc.robot.camera.atZoom(1.0);
  const Eigen::Isometry3d X_BC = sc.robot.arm.cameraPose(sc.robot.arm.namedPose("navigate"));
  const GroundProjector proj(k, X_BC);
  sim::Renderer r(sc.world);
  const auto& pc = sc.robot.perception;
  LandmarkDetector marks(pc.landmarks);
  ObstacleDetector fused(pc.obstacles), plain(pc.obstacles);
  int used_classes = 0, feet = 0;
  for (int i = 0; i < 20; ++i) {
    cv::Mat frame;
    r.render(Pose2{0.8 + 0.05 * i, 0.01 * i, 0.0}.to3d() * X_BC, k, 2.0, 1, 0, frame);
    marks.detect(frame, proj, &fused.floorModel());
    const cv::Mat& mk = marks.markMask(pc.obstacles.mark_margin_px);
    used_classes += marks.classesFloorRevision() == fused.floorModel().revision() &&
                    !fused.floorModel().empty();
    const auto a =
        fused.detect(marks.filtered(), mk, proj, marks.classes(), marks.classesFloorRevision());
    const auto b = plain.detect(marks.filtered(), mk, proj);
    ASSERT_EQ(differing(fused.mask(), plain.mask()), 0) << "frame " << i;
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t u = 0; u < a.size(); ++u) {
      EXPECT_EQ(a[u].foot_v, b[u].foot_v) << "frame " << i << " column " << u;
      feet += a[u].hasFoot();
    }
  }
  EXPECT_GE(used_classes, 15);  // the first frame learns; adaptations make a few stale
  EXPECT_GT(feet, 1000);        // the crate and the drum are in view
}

TEST(PixelClasses, AnEvenMorphologyKernelIsAConfigError) {
  std::string text;
  {
    std::ifstream in(std::string(MMH_CONFIG_DIR) + "/perception.yaml");
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const auto at = text.find("morph_kernel_px: 3");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 18, "morph_kernel_px: 4");
  try {
    loadLandmarkOptions(ConfigNode::loadString(text, "perception.yaml").child("landmarks"));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("morph_kernel_px"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("odd"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mmh::perception
