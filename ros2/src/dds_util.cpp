#include "dds_util.hpp"

#include <cstring>
#include <opencv2/imgproc.hpp>

#include "mmh/ros2/publisher.hpp"

namespace mmh::ros2::detail {

void writeImage(dds_entity_t image_writer, dds_entity_t info_writer, const cv::Mat& bgr,
                const CameraIntrinsics& k, double stamp_s) {
  const cv::Mat px = bgr.isContinuous() ? bgr : bgr.clone();
  const builtin_interfaces_msg_dds__Time_ stamp = stampOf(stamp_s);
  CameraInfoFields f = cameraInfoOf(k);
  sensor_msgs_msg_dds__CameraInfo_ info{};
  info.header.stamp = stamp;
  info.header.frame_id = text("camera_optical");
  info.height = static_cast<uint32_t>(px.rows);
  info.width = static_cast<uint32_t>(px.cols);
  info.distortion_model = text("plumb_bob");
  info.d._maximum = info.d._length = static_cast<uint32_t>(f.d.size());
  info.d._buffer = f.d.data();
  std::memcpy(info.k, f.k, sizeof f.k);
  const double R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::memcpy(info.r, R, sizeof R);
  std::memcpy(info.p, f.p, sizeof f.p);
  dds_write(info_writer, &info);
  sensor_msgs_msg_dds__Image_ img{};
  img.header.stamp = stamp;
  img.header.frame_id = text("camera_optical");
  img.height = static_cast<uint32_t>(px.rows);
  img.width = static_cast<uint32_t>(px.cols);
  img.encoding = text("bgr8");
  img.is_bigendian = 0;
  img.step = static_cast<uint32_t>(px.step[0]);
  img.data._maximum = img.data._length = static_cast<uint32_t>(px.total() * px.elemSize());
  img.data._buffer = px.data;
  dds_write(image_writer, &img);
}

bool readImage(const sensor_msgs_msg_dds__Image_& m, cv::Mat* bgr) {
  const std::string enc = m.encoding ? m.encoding : "";
  const int channels = enc == "bgr8" || enc == "rgb8" ? 3 : enc == "mono8" ? 1 : 0;
  if (channels == 0 || m.width == 0 || m.height == 0 ||
      m.step < m.width * static_cast<uint32_t>(channels) ||
      static_cast<uint64_t>(m.step) * m.height > m.data._length) {
    return false;
  }
  const cv::Mat view(static_cast<int>(m.height), static_cast<int>(m.width),
                     channels == 3 ? CV_8UC3 : CV_8UC1, m.data._buffer, m.step);
  if (enc == "bgr8") {
    view.copyTo(*bgr);
  } else if (enc == "rgb8") {
    cv::cvtColor(view, *bgr, cv::COLOR_RGB2BGR);
  } else {
    cv::cvtColor(view, *bgr, cv::COLOR_GRAY2BGR);
  }
  return true;
}

}  // namespace mmh::ros2::detail
