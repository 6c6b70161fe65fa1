// The landmark pipeline on a rendered 640x480 navigation frame, beside the stock OpenCV pipeline
// (GaussianBlur 3x3, cvtColor HSV, inRange, open, close, connectedComponentsWithStats,
// findContours) in the same run. Run with: ./build/perception_benchmark
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "mmh/common/geometry.hpp"
#include "mmh/perception/landmarks.hpp"
#include "mmh/perception/pixel_classes.hpp"
#include "mmh/scenario/scenario.hpp"
#include "mmh/sim/renderer.hpp"
#include "stock_pipeline.hpp"

namespace {

struct Fixture {
  mmh::sim::Scenario sc;
  cv::Mat frame;
  mmh::CameraIntrinsics k;
  Eigen::Isometry3d X_BC;
  Fixture() : sc(mmh::sim::loadScenario(std::string(MMH_CONFIG_DIR) + "/scenarios/turn90.yaml")) {
    // The view at the start of the turn: strips, the arc, floor texture and noise.
    const mmh::Pose2 X_WB{2.2, 0.0, 0.0};
    k = sc.robot.camera.atZoom(1.0);
    X_BC = sc.robot.arm.cameraPose(sc.robot.arm.namedPose("navigate"));
    mmh::sim::Renderer r(sc.world);
    r.render(X_WB.to3d() * X_BC, k, 2.0, 1, 0, frame);
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_MmhLandmarkPipeline(benchmark::State& state) {
  cv::setNumThreads(1);
  Fixture& f = fixture();
  mmh::perception::LandmarkDetector det(f.sc.robot.perception.landmarks);
  const mmh::perception::GroundProjector proj(f.k, f.X_BC);
  std::size_t n = 0;
  for (auto _ : state) {
    const auto lms = det.detect(f.frame, proj);
    n = lms.size();
    benchmark::DoNotOptimize(lms.data());
  }
  state.counters["landmarks"] = static_cast<double>(n);
}
BENCHMARK(BM_MmhLandmarkPipeline)->Unit(benchmark::kMillisecond);

/// The same without the validation of candidates (size on the floor, range, surround): what the
/// validation costs, in the same run.
void BM_MmhLandmarkPipelineWithoutValidation(benchmark::State& state) {
  cv::setNumThreads(1);
  Fixture& f = fixture();
  auto options = f.sc.robot.perception.landmarks;
  options.validation.enabled = false;
  mmh::perception::LandmarkDetector det(options);
  const mmh::perception::GroundProjector proj(f.k, f.X_BC);
  for (auto _ : state) benchmark::DoNotOptimize(det.detect(f.frame, proj).data());
}
BENCHMARK(BM_MmhLandmarkPipelineWithoutValidation)->Unit(benchmark::kMillisecond);

void BM_StockOpenCvPipeline(benchmark::State& state) {
  cv::setNumThreads(1);
  Fixture& f = fixture();
  mmh::bench::StockLandmarkPipeline stock;
  int n = 0;
  for (auto _ : state) {
    n = stock.run(f.frame);
    benchmark::DoNotOptimize(stock.contours.data());
  }
  state.counters["components"] = n - 1;
}
BENCHMARK(BM_StockOpenCvPipeline)->Unit(benchmark::kMillisecond);

// The stages of ours, one by one.
void BM_Stage_WeightedAverage(benchmark::State& state) {
  cv::setNumThreads(1);
  cv::Mat out;
  for (auto _ : state) mmh::perception::weightedAverageFilter(fixture().frame, out);
}
BENCHMARK(BM_Stage_WeightedAverage)->Unit(benchmark::kMicrosecond);

/// The fused first pass: the weighted average filter, and per pixel one table lookup for floor and
/// mark colour (the exact band test only in the table's unsure cells).
/// Argument: threads (rows split over the OpenCV pool with 2).
void BM_Stage_FusedFilterAndClasses(benchmark::State& state) {
  cv::setNumThreads(static_cast<int>(state.range(0)));
  mmh::perception::PixelClassTable table(fixture().sc.robot.perception.landmarks.band);
  cv::Mat filtered, classes;
  for (auto _ : state) mmh::perception::classifyPixels(fixture().frame, table, filtered, classes);
  cv::setNumThreads(1);
}
BENCHMARK(BM_Stage_FusedFilterAndClasses)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

void BM_Stage_HsiThreshold(benchmark::State& state) {
  cv::setNumThreads(1);
  cv::Mat mask;
  for (auto _ : state) {
    mmh::perception::thresholdHsi(fixture().frame, fixture().sc.robot.perception.landmarks.band,
                                  mask);
  }
}
BENCHMARK(BM_Stage_HsiThreshold)->Unit(benchmark::kMicrosecond);

void BM_Stage_FloatHsiWithAcos(benchmark::State& state) {
  cv::Mat hsi;
  for (auto _ : state) mmh::perception::bgrToHsi(fixture().frame, hsi);
}
BENCHMARK(BM_Stage_FloatHsiWithAcos)->Unit(benchmark::kMicrosecond);

void BM_Stage_StockCvtColorHsvInRange(benchmark::State& state) {
  cv::setNumThreads(1);
  cv::Mat hsv, mask;
  for (auto _ : state) {
    cv::cvtColor(fixture().frame, hsv, cv::COLOR_BGR2HSV);
    cv::inRange(hsv, cv::Scalar(3, 100, 25), cv::Scalar(22, 255, 255), mask);
  }
}
BENCHMARK(BM_Stage_StockCvtColorHsvInRange)->Unit(benchmark::kMicrosecond);

void BM_Stage_OpenClose(benchmark::State& state) {
  cv::setNumThreads(1);
  cv::Mat mask, tmp;
  mmh::perception::thresholdHsi(fixture().frame, fixture().sc.robot.perception.landmarks.band,
                                mask);
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  for (auto _ : state) {
    cv::morphologyEx(mask, tmp, cv::MORPH_OPEN, kernel);
    cv::morphologyEx(tmp, mask, cv::MORPH_CLOSE, kernel);
  }
}
BENCHMARK(BM_Stage_OpenClose)->Unit(benchmark::kMicrosecond);

void BM_Stage_OwnOpenClose(benchmark::State& state) {
  cv::Mat mask, out;
  mmh::perception::thresholdHsi(fixture().frame, fixture().sc.robot.perception.landmarks.band,
                                mask);
  for (auto _ : state) mmh::perception::openCloseSquare(mask, 3, out);
}
BENCHMARK(BM_Stage_OwnOpenClose)->Unit(benchmark::kMicrosecond);

void BM_Stage_LabelAndMeasure(benchmark::State& state) {
  cv::setNumThreads(1);
  cv::Mat mask, labels, tmp;
  mmh::perception::thresholdHsi(fixture().frame, fixture().sc.robot.perception.landmarks.band,
                                mask);
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  cv::morphologyEx(mask, tmp, cv::MORPH_OPEN, kernel);
  cv::morphologyEx(tmp, mask, cv::MORPH_CLOSE, kernel);
  for (auto _ : state) {
    auto blobs =
        mmh::perception::extractBlobs(mask, fixture().sc.robot.perception.landmarks.blobs, labels);
    benchmark::DoNotOptimize(blobs.data());
  }
}
BENCHMARK(BM_Stage_LabelAndMeasure)->Unit(benchmark::kMicrosecond);

void BM_Stage_LabelOnly(benchmark::State& state) {
  cv::setNumThreads(1);
  cv::Mat mask, labels, tmp, stats, cents;
  mmh::perception::thresholdHsi(fixture().frame, fixture().sc.robot.perception.landmarks.band,
                                mask);
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  cv::morphologyEx(mask, tmp, cv::MORPH_OPEN, kernel);
  cv::morphologyEx(tmp, mask, cv::MORPH_CLOSE, kernel);
  for (auto _ : state) {
    cv::connectedComponentsWithStats(mask, labels, stats, cents, 8, CV_32S,
                                     static_cast<int>(state.range(0)));
  }
}
BENCHMARK(BM_Stage_LabelOnly)
    ->Arg(cv::CCL_BBDT)
    ->Arg(cv::CCL_SPAGHETTI)
    ->Arg(cv::CCL_SAUF)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
