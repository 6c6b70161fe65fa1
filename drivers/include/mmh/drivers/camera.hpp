#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "mmh/common/camera_model.hpp"

namespace mmh::drivers {

struct Frame {
  cv::Mat bgr;           ///< CV_8UC3
  double stamp_s = 0.0;  ///< capture time
  double zoom = 1.0;     ///< zoom factor the frame was taken at
};

/// A colour camera with a zoom lens.
class Camera {
 public:
  virtual ~Camera() = default;
  /// The next frame; false when the source has no more frames (end of a file or folder).
  virtual bool grab(Frame& frame) = 0;
  virtual CameraIntrinsics intrinsics() const = 0;
  /// Clamped to the lens' range.
  virtual void setZoom(double zoom) = 0;
  virtual double zoom() const = 0;
};

/// A real camera (device index) or a video file through OpenCV's VideoCapture.
class VideoCaptureCamera final : public Camera {
 public:
  /// `source`: a device index ("0") or a file name. Throws InputError when it cannot be opened.
  VideoCaptureCamera(const std::string& source, const CameraConfig& config);
  ~VideoCaptureCamera() override;
  bool grab(Frame& frame) override;
  CameraIntrinsics intrinsics() const override;
  void setZoom(double zoom) override;
  double zoom() const override { return zoom_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  CameraConfig config_;
  double zoom_ = 1.0;
};

/// Replays the images of a folder (png, jpg, bmp) in name order at the configured frame rate.
class ReplayCamera final : public Camera {
 public:
  /// Throws InputError when the folder is missing or holds no image.
  ReplayCamera(const std::string& folder, const CameraConfig& config);
  bool grab(Frame& frame) override;
  CameraIntrinsics intrinsics() const override { return config_.atZoom(zoom_); }
  void setZoom(double zoom) override;
  double zoom() const override { return zoom_; }
  std::size_t size() const { return files_.size(); }

 private:
  std::vector<std::string> files_;
  std::size_t next_ = 0;
  CameraConfig config_;
  double zoom_ = 1.0;
};

}  // namespace mmh::drivers
