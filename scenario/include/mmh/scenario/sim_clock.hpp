#pragma once

#include <chrono>
#include <thread>

#include "mmh/mission/executor.hpp"
#include "mmh/sim/simulator.hpp"

namespace mmh::sim {

/// The robot's clock on the simulator: each period the loop waits out is physics. With
/// `realtime`, no faster than the wall clock (`mmh serve` beside a fleet manager).
class SimulatorClock final : public mission::Clock {
 public:
  explicit SimulatorClock(Simulator& sim, bool realtime = false)
      : sim_(sim), realtime_(realtime), wall0_s_(wallNow_s()), sim0_s_(sim.time()) {}
  double now_s() const override { return sim_.time(); }
  void wait(double dt_s) override {
    sim_.step(dt_s);
    if (!realtime_) return;
    const double ahead = (sim_.time() - sim0_s_) - (wallNow_s() - wall0_s_);
    if (ahead > 0) std::this_thread::sleep_for(std::chrono::duration<double>(ahead));
  }
  /// Idle time passes on the wall clock, not in the world (the robot stands).
  void resync() {
    wall0_s_ = wallNow_s();
    sim0_s_ = sim_.time();
  }

 private:
  static double wallNow_s() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
  Simulator& sim_;
  bool realtime_;
  double wall0_s_, sim0_s_;
};

}  // namespace mmh::sim
