#pragma once
// The stock OpenCV landmark pipeline the benchmarks time mmh's against: GaussianBlur 3x3,
// cvtColor HSV, inRange, open, close, connectedComponentsWithStats, findContours.
#include <opencv2/imgproc.hpp>
#include <vector>

namespace mmh::bench {

struct StockLandmarkPipeline {
  cv::Mat blur, hsv, mask, tmp, labels, stats, centroids;
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  std::vector<std::vector<cv::Point>> contours;
  /// Runs it on a BGR frame; the number of components (background included). hsv and mask stay.
  int run(const cv::Mat& frame) {
    cv::GaussianBlur(frame, blur, {3, 3}, 0);
    cv::cvtColor(blur, hsv, cv::COLOR_BGR2HSV);
    cv::inRange(hsv, cv::Scalar(3, 100, 25), cv::Scalar(22, 255, 255), mask);
    cv::morphologyEx(mask, tmp, cv::MORPH_OPEN, kernel);
    cv::morphologyEx(tmp, mask, cv::MORPH_CLOSE, kernel);
    const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    cv::findContours(mask, contours, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE);
    return n;
  }
};

}  // namespace mmh::bench
