#include <algorithm>
#include <cctype>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "mmh/common/clock.hpp"
#include "mmh/common/error.hpp"
#include "mmh/common/image_io.hpp"
#include "mmh/drivers/camera.hpp"

namespace mmh::drivers {

struct VideoCaptureCamera::Impl {
  cv::VideoCapture capture;
  double t0_ms = -1.0;
  bool device = false;  ///< a camera (stamped on the monotonic clock), not a file
};

VideoCaptureCamera::VideoCaptureCamera(const std::string& source, const CameraConfig& config)
    : impl_(std::make_unique<Impl>()), config_(config), zoom_(config.zoom_min) {
  const bool is_index =
      !source.empty() && std::all_of(source.begin(), source.end(),
                                     [](unsigned char c) { return std::isdigit(c) != 0; });
  std::error_code ec;
  if (!is_index && !std::filesystem::is_regular_file(source, ec)) {
    throw InputError(source + ": no such video file");
  }
  bool ok = false;
  try {  // OpenCV's image-sequence backend throws on a header it refuses.
    ok = is_index ? impl_->capture.open(std::stoi(source))
                  : impl_->capture.open(source, cv::CAP_ANY);
  } catch (const cv::Exception& e) {
    throw InputError(source + ": cannot open camera or video file (OpenCV: " + e.err + ")");
  }
  if (!ok || !impl_->capture.isOpened()) {
    throw InputError(source + ": cannot open camera or video file");
  }
  impl_->device = is_index;
}

VideoCaptureCamera::~VideoCaptureCamera() = default;

bool VideoCaptureCamera::grab(Frame& frame) {
  cv::Mat img;
  try {
    if (!impl_->capture.read(img) || img.empty()) return false;
  } catch (const cv::Exception& e) {
    throw InputError("camera frame cannot be decoded (OpenCV: " + e.err + ")");
  }
  if (img.channels() == 1) cv::cvtColor(img, img, cv::COLOR_GRAY2BGR);
  if (img.cols != config_.wide.width || img.rows != config_.wide.height) {
    throw InputError("camera frame is " + std::to_string(img.cols) + "x" +
                     std::to_string(img.rows) + ", config says " +
                     std::to_string(config_.wide.width) + "x" +
                     std::to_string(config_.wide.height));
  }
  const double t_ms = impl_->capture.get(cv::CAP_PROP_POS_MSEC);
  frame.bgr = img;
  if (impl_->device) {
    // A camera: on the monotonic clock the base's odometry and the arm's joints are stamped on
    // (V4L2's buffer stamp when it is on it, else the time the frame was handed over).
    frame.stamp_s = monotonicFrameStamp(t_ms * 1e-3, monotonicNow_s());
  } else {
    // A file: its own time line from its first frame.
    if (impl_->t0_ms < 0.0) impl_->t0_ms = t_ms;
    frame.stamp_s = (t_ms - impl_->t0_ms) * 1e-3;
  }
  frame.zoom = zoom_;
  return true;
}

CameraIntrinsics VideoCaptureCamera::intrinsics() const { return config_.atZoom(zoom_); }

void VideoCaptureCamera::setZoom(double zoom) {
  zoom_ = std::clamp(zoom, config_.zoom_min, config_.zoom_max);
  impl_->capture.set(cv::CAP_PROP_ZOOM, zoom_);
}

ReplayCamera::ReplayCamera(const std::string& folder, const CameraConfig& config)
    : config_(config), zoom_(config.zoom_min) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw InputError(folder + ": not a folder");
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp") {
      files_.push_back(e.path().string());
    }
  }
  std::sort(files_.begin(), files_.end());
  if (files_.empty()) throw InputError(folder + ": holds no png, jpg or bmp image");
}

bool ReplayCamera::grab(Frame& frame) {
  if (next_ >= files_.size()) return false;
  const std::string& f = files_[next_];
  cv::Mat img = readImage(f, cv::IMREAD_COLOR);
  frame.bgr = img;
  frame.stamp_s = static_cast<double>(next_) / config_.frame_rate_hz;
  frame.zoom = zoom_;
  ++next_;
  return true;
}

void ReplayCamera::setZoom(double zoom) {
  zoom_ = std::clamp(zoom, config_.zoom_min, config_.zoom_max);
}

}  // namespace mmh::drivers
