#include "mmh/common/image_io.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "mmh/common/error.hpp"

namespace mmh {

cv::Mat readImage(const std::string& path, int flags) {
  cv::Mat img;
  try {
    img = cv::imread(path, flags);
  } catch (const cv::Exception& e) {
    throw InputError(path + ": not a readable image (OpenCV: " + e.err + ")");
  }
  if (img.empty()) throw InputError(path + ": missing, unreadable or not an image");
  return img;
}

}  // namespace mmh
