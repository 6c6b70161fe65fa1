// One look-and-move iteration's vision and control (§IV): the workpiece's top face segmented, its
// quadrangle fitted and the six features computed, then the six neural fuzzy controllers (infer
// and one back-propagation step each), on a 640x480 frame with a drawn face; beside it, in the same
// run, the stock OpenCV way to the same corners (cvtColor HSV, inRange, findContours,
// approxPolyDP, cornerSubPix). Run with: ./build/benchmarks/servo_benchmark
#include <benchmark/benchmark.h>

#include <array>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "mmh/manipulation/neural_fuzzy.hpp"
#include "mmh/perception/quadrangle.hpp"

namespace {

cv::Mat faceFrame() {
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(120, 125, 128));
  cv::RNG rng(5);
  cv::Mat noise(img.size(), CV_16SC3);
  rng.fill(noise, cv::RNG::NORMAL, 0, 2);
  const std::vector<cv::Point> pts = {
      {231 * 16, 151 * 16}, {402 * 16, 163 * 16}, {391 * 16, 322 * 16}, {218 * 16, 301 * 16}};
  cv::fillConvexPoly(img, pts, cv::Scalar(200, 80, 30), cv::LINE_AA, 4);
  cv::Mat out;
  img.convertTo(out, CV_16SC3);
  out += noise;
  out.convertTo(img, CV_8UC3);
  return img;
}

void BM_MmhFeaturesAndSixControllers(benchmark::State& state) {
  cv::setNumThreads(1);
  const cv::Mat frame = faceFrame();
  mmh::perception::QuadrangleOptions o;
  o.band = {200.0, 250.0, 0.4, 0.1, 1.0};
  mmh::perception::QuadrangleDetector det(o);
  std::vector<mmh::manipulation::NeuralFuzzyController> nfc(
      6, mmh::manipulation::NeuralFuzzyController(mmh::manipulation::NeuralFuzzyOptions{}));
  mmh::perception::QuadrangleFeatures ref;
  ref.xg_px = 320;
  ref.yg_px = 240;
  ref.size_px = 180;
  double sink = 0.0;
  for (auto _ : state) {
    const auto q = det.detect(frame);
    const auto e =
        mmh::perception::featureErrors(mmh::perception::quadrangleFeatures(q->corners), ref);
    for (int k = 0; k < 6; ++k) {
      nfc[k].learn(e[k]);
      sink += nfc[k].infer(e[k]);
    }
  }
  benchmark::DoNotOptimize(sink);
}
BENCHMARK(BM_MmhFeaturesAndSixControllers)->Unit(benchmark::kMillisecond);

void BM_StockOpenCvQuadrangleCorners(benchmark::State& state) {
  cv::setNumThreads(1);
  const cv::Mat frame = faceFrame();
  cv::Mat hsv, mask, grey;
  for (auto _ : state) {
    cv::cvtColor(frame, hsv, cv::COLOR_BGR2HSV);
    cv::inRange(hsv, cv::Scalar(100, 100, 25), cv::Scalar(125, 255, 255), mask);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    std::size_t best = 0;
    for (std::size_t i = 1; i < contours.size(); ++i) {
      if (contours[i].size() > contours[best].size()) best = i;
    }
    std::vector<cv::Point> poly;
    cv::approxPolyDP(contours[best], poly, 0.02 * cv::arcLength(contours[best], true), true);
    std::vector<cv::Point2f> corners(poly.begin(), poly.end());
    cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
    cv::cornerSubPix(grey, corners, cv::Size(5, 5), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01));
    benchmark::DoNotOptimize(corners.data());
  }
}
BENCHMARK(BM_StockOpenCvQuadrangleCorners)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
