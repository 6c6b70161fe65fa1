#include "mmh/common/clock.hpp"

#include <chrono>

namespace mmh {

double monotonicNow_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double monotonicFrameStamp(double buffer_stamp_s, double now_s, double max_age_s) {
  const double age = now_s - buffer_stamp_s;
  return age >= 0.0 && age <= max_age_s ? buffer_stamp_s : now_s;
}

}  // namespace mmh
