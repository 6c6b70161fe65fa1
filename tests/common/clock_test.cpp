#include "mmh/common/clock.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace mmh {
namespace {

TEST(MonotonicClock, IsSteadyClocksSecondsAndNeverGoesBack) {
  const double a = monotonicNow_s();
  const double s =
      std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  const double b = monotonicNow_s();
  EXPECT_LE(a, s);
  EXPECT_LE(s, b);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_GE(monotonicNow_s() - b, 0.020);  // a sleep lasts at least as long as asked
}

TEST(MonotonicClock, AFramesBufferStampIsKeptOnlyWhenItIsOnTheMonotonicClock) {
  // A V4L2 buffer stamped 30 ms before it was handed over: the exposure's time.
  EXPECT_DOUBLE_EQ(monotonicFrameStamp(1000.000, 1000.030), 1000.000);
  // A backend counting from its own start (0.5 s) while the clock reads 1000 s: hand-over time.
  EXPECT_DOUBLE_EQ(monotonicFrameStamp(0.5, 1000.030), 1000.030);
  // A stamp in the future is not on this clock either.
  EXPECT_DOUBLE_EQ(monotonicFrameStamp(1000.5, 1000.030), 1000.030);
}

}  // namespace
}  // namespace mmh
