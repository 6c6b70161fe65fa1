#pragma once

namespace mmh {

/// Seconds on the machine's monotonic clock (std::chrono::steady_clock: CLOCK_MONOTONIC on
/// Linux, the clock V4L2 stamps camera buffers with). The one clock a real robot's drivers stamp
/// camera frames, odometry and joint states on, so that "the joints at the exposure time" holds.
double monotonicNow_s();

/// A camera frame's stamp on the monotonic clock: the driver's buffer stamp when it is on that
/// clock (within max_age_s before `now_s`, the time the frame was handed over), else the
/// hand-over time itself (a backend whose stamps count from its own start).
double monotonicFrameStamp(double buffer_stamp_s, double now_s, double max_age_s = 1.0);

}  // namespace mmh
