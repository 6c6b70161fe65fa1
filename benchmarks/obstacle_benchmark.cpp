// Obstacle segmentation, foot extraction and map update per 640x480 frame, beside stock OctoMap
// insertPointCloud of the same floor points cast from the camera, in the same run.
// Run with: ./build/obstacle_benchmark
#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "mmh/common/geometry.hpp"
#include "mmh/mapping/obstacle_map.hpp"
#include "mmh/perception/landmarks.hpp"
#include "mmh/perception/obstacles.hpp"
#include "mmh/scenario/scenario.hpp"
#include "mmh/sim/renderer.hpp"
#include "stock_pipeline.hpp"

namespace {

struct Fixture {
  mmh::sim::Scenario sc;
  cv::Mat frame;
  mmh::CameraIntrinsics k;
  Eigen::Isometry3d X_BC;
  mmh::Pose2 X_OB{1.2, 0.0, 0.0};
  Fixture()
      : sc(mmh::sim::loadScenario(std::string(MMH_CONFIG_DIR) +
                                  "/scenarios/obstacles_beside.yaml")) {
    // Beside the grey crate and the dark drum, strips ahead: marks, obstacles, textured floor.
    k = sc.robot.camera.atZoom(1.0);
    X_BC = sc.robot.arm.cameraPose(sc.robot.arm.namedPose("navigate"));
    mmh::sim::Renderer r(sc.world);
    r.render(X_OB.to3d() * X_BC, k, 2.0, 1, 0, frame);
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

/// The landmark detector has run (it filters the frame and finds the marks); what is timed is the
/// obstacle part of the frame: the mark mask, the floor-model segmentation and the feet.
void BM_ObstacleSegmentationAndFeet(benchmark::State& state) {
  cv::setNumThreads(1);
  Fixture& f = fixture();
  const auto& pc = f.sc.robot.perception;
  mmh::perception::LandmarkDetector marks(pc.landmarks);
  auto options = pc.obstacles;
  options.adapt_every_frames = static_cast<int>(state.range(0));
  mmh::perception::ObstacleDetector obstacles(options);
  const mmh::perception::GroundProjector proj(f.k, f.X_BC);
  marks.detect(f.frame, proj);
  obstacles.detect(marks.filtered(), marks.markMask(pc.obstacles.mark_margin_px), proj);
  // The fused pass folds in the learnt model's table: the frame's classes hold its floor bits.
  marks.detect(f.frame, proj, &obstacles.floorModel());
  int feet = 0;
  for (auto _ : state) {
    if (marks.classesFloorRevision() != obstacles.floorModel().revision()) {
      // The model adapted on the last frame: the next frame's fused pass (the landmark part,
      // not timed here) folds in its new table, as the robot loop's does.
      state.PauseTiming();
      marks.detect(f.frame, proj, &obstacles.floorModel());
      state.ResumeTiming();
    }
    const auto& cols =
        obstacles.detect(marks.filtered(), marks.markMask(pc.obstacles.mark_margin_px), proj,
                         marks.classes(), marks.classesFloorRevision());
    feet = 0;
    for (const auto& c : cols) feet += c.hasFoot();
    benchmark::DoNotOptimize(cols.data());
  }
  state.counters["feet"] = feet;
}
// Argument: the floor model adapts every n-th frame (15 shipped; 0 never).
BENCHMARK(BM_ObstacleSegmentationAndFeet)->Arg(15)->Arg(0)->Unit(benchmark::kMillisecond);

/// What a driving frame costs perception, as the robot loop runs it: the fused pass (filter, mark
/// colour and floor in one table), the marks (morphology, blobs, validation, ground projection),
/// the mark mask, the obstacle segmentation from the same classes and the feet on the floor.
void BM_DrivingPerception(benchmark::State& state) {
  cv::setNumThreads(1);
  Fixture& f = fixture();
  const auto& pc = f.sc.robot.perception;
  mmh::perception::LandmarkDetector marks(pc.landmarks);
  mmh::perception::ObstacleDetector obstacles(pc.obstacles);
  const mmh::perception::GroundProjector proj(f.k, f.X_BC);
  const auto frame = [&] {
    const auto lms = marks.detect(f.frame, proj, &obstacles.floorModel());
    const auto& cols =
        obstacles.detect(marks.filtered(), marks.markMask(pc.obstacles.mark_margin_px), proj,
                         marks.classes(), marks.classesFloorRevision());
    return std::make_pair(lms.size(), cols.size());
  };
  frame();
  std::size_t n = 0;
  uint64_t revision = obstacles.floorModel().revision();
  int rebuilds = 0;
  for (auto _ : state) {
    n = frame().first;
    rebuilds += obstacles.floorModel().revision() != revision;
    revision = obstacles.floorModel().revision();
  }
  state.counters["landmarks"] = static_cast<double>(n);
  state.counters["model_changes"] =
      benchmark::Counter(rebuilds, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_DrivingPerception)->Unit(benchmark::kMillisecond);

/// The same frame the stock way: the stock OpenCV landmark pipeline (GaussianBlur 3x3, cvtColor
/// HSV, inRange, open, close, connectedComponentsWithStats, findContours), then the textbook
/// appearance-based obstacle segmentation with OpenCV (a hue-saturation histogram of the reference
/// area, calcBackProject, threshold, minus the marks), each column's lowest obstacle run, and its
/// foot projected to the floor with perspectiveTransform.
void BM_StockDrivingPerception(benchmark::State& state) {
  cv::setNumThreads(1);
  Fixture& f = fixture();
  const auto& pc = f.sc.robot.perception;
  const mmh::perception::GroundProjector proj(f.k, f.X_BC);
  // The floor homography from four pixels' exact floor points.
  std::vector<cv::Point2f> img, floor;
  for (const cv::Point2f p :
       {cv::Point2f(0, 479), cv::Point2f(639, 479), cv::Point2f(100, 250), cv::Point2f(540, 250)}) {
    const auto g = proj.pixelToGround(cv::Point2d(p.x, p.y));
    if (!g) state.SkipWithError("homography pixel above the horizon");
    img.push_back(p);
    floor.emplace_back(static_cast<float>(g->x()), static_cast<float>(g->y()));
  }
  const cv::Mat H = cv::getPerspectiveTransform(img, floor);
  const cv::Rect ref = pc.obstacles.reference.rect(f.frame.size());
  mmh::bench::StockLandmarkPipeline stock;
  cv::Mat hist, back, obstacle, grown;
  const cv::Mat kernel5 = cv::getStructuringElement(cv::MORPH_RECT, {5, 5});
  std::vector<cv::Point2f> feet_px(640), feet_floor;
  const int channels[] = {0, 1};
  const int bins[] = {30, 32};
  const float hue_range[] = {0, 180}, sat_range[] = {0, 256};
  const float* ranges[] = {hue_range, sat_range};
  for (auto _ : state) {
    stock.run(f.frame);
    const cv::Mat& hsv = stock.hsv;
    const cv::Mat ref_hsv = hsv(ref);
    cv::calcHist(&ref_hsv, 1, channels, cv::Mat(), hist, 2, bins, ranges);
    cv::normalize(hist, hist, 0, 255, cv::NORM_MINMAX);
    cv::calcBackProject(&hsv, 1, channels, hist, back, ranges);
    cv::threshold(back, obstacle, 10, 255, cv::THRESH_BINARY_INV);
    cv::dilate(stock.mask, grown, kernel5);
    obstacle.setTo(0, grown);
    for (int u = 0; u < obstacle.cols; ++u) {
      int run = 0, foot = 0;
      for (int v = obstacle.rows - 1; v >= 0; --v) {
        run = obstacle.at<uint8_t>(v, u) ? run + 1 : 0;
        if (run == pc.obstacles.min_run_px) {
          foot = v + run - 1;
          break;
        }
      }
      feet_px[static_cast<std::size_t>(u)] =
          cv::Point2f(static_cast<float>(u), static_cast<float>(foot));
    }
    cv::perspectiveTransform(feet_px, feet_floor, H);
    benchmark::DoNotOptimize(feet_floor.data());
  }
}
BENCHMARK(BM_StockDrivingPerception)->Unit(benchmark::kMillisecond);

/// The mark mask alone (part of the time above).
void BM_MarkMask(benchmark::State& state) {
  cv::setNumThreads(1);
  Fixture& f = fixture();
  const auto& pc = f.sc.robot.perception;
  mmh::perception::LandmarkDetector marks(pc.landmarks);
  const mmh::perception::GroundProjector proj(f.k, f.X_BC);
  marks.detect(f.frame, proj);
  for (auto _ : state) benchmark::DoNotOptimize(marks.markMask(pc.obstacles.mark_margin_px).data);
}
BENCHMARK(BM_MarkMask)->Unit(benchmark::kMillisecond);

/// One frame's floor rays (in O) and the floor points they end at.
struct Scan {
  std::vector<mmh::mapping::FloorRay> rays;
  octomap::Pointcloud ends;
  octomap::point3d camera;
};

Scan scan() {
  Fixture& f = fixture();
  const auto& pc = f.sc.robot.perception;
  mmh::perception::LandmarkDetector marks(pc.landmarks);
  mmh::perception::ObstacleDetector obstacles(pc.obstacles);
  const mmh::perception::GroundProjector proj(f.k, f.X_BC);
  marks.detect(f.frame, proj);
  Scan s;
  for (const auto& c :
       obstacles.detect(marks.filtered(), marks.markMask(pc.obstacles.mark_margin_px), proj)) {
    if (!c.has_floor) continue;
    const Eigen::Vector2d a = f.X_OB.apply(c.p_B_near), b = f.X_OB.apply(c.p_B_far);
    s.rays.push_back({a, b, c.hasFoot()});
    s.ends.push_back(static_cast<float>(b.x()), static_cast<float>(b.y()), 0.0f);
  }
  const Eigen::Vector3d p_OC = f.X_OB.to3d() * f.X_BC.translation();
  s.camera = octomap::point3d(static_cast<float>(p_OC.x()), static_cast<float>(p_OC.y()),
                              static_cast<float>(p_OC.z()));
  return s;
}

/// The frame's scan shifted along x by 0.1 m steps: the robot driving 10 m.
constexpr int kDrive = 100;

/// A map that already holds a 10 m drive; each iteration adds one frame of it again (the cells
/// are not yet clamped after one pass, so every update does real work).
void BM_MapUpdate(benchmark::State& state) {
  const Scan s = scan();
  std::vector<std::vector<mmh::mapping::FloorRay>> drive(kDrive, s.rays);
  for (int i = 0; i < kDrive; ++i) {
    for (auto& r : drive[static_cast<std::size_t>(i)]) {
      r.from_O.x() += 0.1 * i - 5.0;
      r.to_O.x() += 0.1 * i - 5.0;
    }
  }
  mmh::mapping::ObstacleMap map(fixture().sc.robot.map);
  for (const auto& rays : drive) map.insertFloorRays(rays);
  std::size_t i = 0;
  for (auto _ : state) {
    map.insertFloorRays(drive[i++ % drive.size()]);
    benchmark::DoNotOptimize(map.leafCount());
  }
  state.counters["rays"] = static_cast<double>(s.rays.size());
}
BENCHMARK(BM_MapUpdate)->Unit(benchmark::kMillisecond);

/// Stock OctoMap: the same floor points inserted as a point cloud from the camera (3D rays from
/// the camera 1.785 m up; inner nodes updated as insertPointCloud does). Argument: 1 discretises
/// (one ray per end cell), 0 is insertPointCloud's default (one ray per point).
void BM_StockOctomapInsertPointCloud(benchmark::State& state) {
  const Scan s = scan();
  const bool discretize = state.range(0) != 0;
  std::vector<octomap::Pointcloud> clouds(kDrive, s.ends);
  std::vector<octomap::point3d> cams(kDrive, s.camera);
  for (int i = 0; i < kDrive; ++i) {
    const auto dx = static_cast<float>(0.1 * i - 5.0);
    clouds[static_cast<std::size_t>(i)].transform(octomath::Pose6D(dx, 0, 0, 0, 0, 0));
    cams[static_cast<std::size_t>(i)].x() += dx;
  }
  octomap::OcTree tree(fixture().sc.robot.map.resolution_m);
  for (int i = 0; i < kDrive; ++i) {
    tree.insertPointCloud(clouds[static_cast<std::size_t>(i)], cams[static_cast<std::size_t>(i)],
                          -1.0, false, discretize);
  }
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ % clouds.size();
    tree.insertPointCloud(clouds[k], cams[k], -1.0, false, discretize);
    benchmark::DoNotOptimize(tree.size());
  }
  state.counters["points"] = static_cast<double>(s.ends.size());
}
BENCHMARK(BM_StockOctomapInsertPointCloud)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
