#include "mmh/mission/executor.hpp"

#include <algorithm>
#include <chrono>
#include <thread>

#include "mmh/common/clock.hpp"

namespace mmh::mission {

const char* toString(Outcome o) {
  switch (o) {
    case Outcome::kArrived:
      return "arrived";
    case Outcome::kLost:
      return "lost";
    case Outcome::kCameraFault:
      return "camera_fault";
    case Outcome::kBlocked:
      return "blocked";
    case Outcome::kDocked:
      return "docked";
    case Outcome::kDockFailed:
      return "dock_failed";
    case Outcome::kGrasped:
      return "grasped";
    case Outcome::kGraspFailed:
      return "grasp_failed";
    case Outcome::kCompleted:
      return "completed";
    case Outcome::kPlaceFailed:
      return "place_failed";
    case Outcome::kWorkpieceLost:
      return "workpiece_lost";
    case Outcome::kPlaceBlocked:
      return "place_blocked";
    case Outcome::kCameraMoved:
      return "camera_moved";
    case Outcome::kTimeout:
      return "timeout";
  }
  return "timeout";
}

Outcome outcomeOf(Mode m) {
  switch (m) {
    case Mode::kArrived:
      return Outcome::kArrived;
    case Mode::kLost:
      return Outcome::kLost;
    case Mode::kCameraFault:
      return Outcome::kCameraFault;
    case Mode::kBlocked:
      return Outcome::kBlocked;
    case Mode::kDocked:
      return Outcome::kDocked;
    case Mode::kDockFailed:
      return Outcome::kDockFailed;
    case Mode::kGrasped:
      return Outcome::kGrasped;
    case Mode::kGraspFailed:
      return Outcome::kGraspFailed;
    case Mode::kCompleted:
      return Outcome::kCompleted;
    case Mode::kPlaceFailed:
      return Outcome::kPlaceFailed;
    case Mode::kWorkpieceLost:
      return Outcome::kWorkpieceLost;
    case Mode::kPlaceBlocked:
      return Outcome::kPlaceBlocked;
    case Mode::kCameraMoved:
      return Outcome::kCameraMoved;
    default:
      return Outcome::kTimeout;
  }
}

Outcome wantedOutcome(const Task& task) {
  if (!task.jobs.empty()) return Outcome::kCompleted;
  if (task.pick) return Outcome::kGrasped;
  if (task.dock) return Outcome::kDocked;
  return Outcome::kArrived;
}

Outcome execute(RobotLoop& loop, Clock& clock, double period_s, double max_time_s,
                const std::function<void(const CycleReport&)>& on_cycle) {
  const double t0 = clock.now_s();
  constexpr double kEpsS = 1e-6;  // periods summed in floating point: 30 x 1/30 s is 1 s
  while (clock.now_s() - t0 < max_time_s - kEpsS && !loop.finished()) {
    const CycleReport& report = loop.cycle();
    if (on_cycle) on_cycle(report);
    if (loop.finished()) break;
    clock.wait(period_s);
  }
  return outcomeOf(loop.mode());
}

double SteadyClock::now_s() const { return monotonicNow_s(); }

void SteadyClock::wait(double dt_s) {
  const double now = now_s();
  next_s_ = (next_s_ < 0.0 || next_s_ + dt_s < now) ? now + dt_s : next_s_ + dt_s;
  std::this_thread::sleep_for(std::chrono::duration<double>(std::max(0.0, next_s_ - now)));
}

}  // namespace mmh::mission
