#pragma once

#include <opencv2/core/mat.hpp>
#include <opencv2/imgcodecs.hpp>  // the cv::IMREAD_* flags
#include <string>

namespace mmh {

/// Reads an image file with cv::imread(path, flags). Bad input comes back as InputError naming
/// the file: missing, unreadable, not an image, or a header OpenCV refuses (OpenCV throws
/// cv::Exception for a header claiming more than 2^20 rows or columns, which would otherwise
/// escape as a crash).
cv::Mat readImage(const std::string& path, int flags);

}  // namespace mmh
