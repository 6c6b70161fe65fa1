#pragma once

#include <functional>

#include "mmh/mission/robot_loop.hpp"

namespace mmh::mission {

/// How a mission ended, as the robot sees it (the loop's terminal mode, or out of time).
enum class Outcome {
  kArrived,
  kLost,
  kCameraFault,
  kBlocked,
  kDocked,
  kDockFailed,
  kGrasped,
  kGraspFailed,
  kCompleted,
  kPlaceFailed,
  kWorkpieceLost,
  kPlaceBlocked,
  kCameraMoved,
  kTimeout,
};
const char* toString(Outcome o);  ///< "arrived", "dock_failed", ... as in summary.json
/// The outcome of a loop in mode m (kTimeout for a mode that does not end a mission).
Outcome outcomeOf(Mode m);
/// The outcome the task asks for: completed (jobs), grasped (pick), docked (dock), else arrived.
Outcome wantedOutcome(const Task& task);

/// The robot's time: where a cycle's period is waited out. A real robot's clock sleeps until the
/// next frame is due; the simulator's advances its physics by the period.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual double now_s() const = 0;
  virtual void wait(double dt_s) = 0;
};

/// A real robot's clock: the monotonic clock its drivers stamp frames, odometry and joints on
/// (mmh::monotonicNow_s); wait() sleeps until the next period is due on a fixed schedule (a
/// cycle a little late is made up by the next; one more than a period late restarts the
/// schedule from now).
class SteadyClock final : public Clock {
 public:
  double now_s() const override;
  void wait(double dt_s) override;

 private:
  double next_s_ = -1.0;
};

/// Runs the loop one cycle per period until it finishes or max_time_s of the clock's time have
/// passed; on_cycle sees each cycle's report before the period is waited out.
Outcome execute(RobotLoop& loop, Clock& clock, double period_s, double max_time_s,
                const std::function<void(const CycleReport&)>& on_cycle = {});

}  // namespace mmh::mission
