#pragma once

#include <cstdint>
#include <string>

#include "mmh/scenario/scenario.hpp"

namespace mmh::sim {

/// A fault that happens on a seed with `probability`, starting at a time drawn from `at_s`
/// (simulated seconds) and lasting a time drawn from `duration_s`.
struct TimedFault {
  double probability = 0.0;
  Range at_s, duration_s;
};

/// A fault profile (config/faults.yaml): the faults `mmh campaign --faults FILE` and
/// `mmh run --faults FILE` inject into any scenario, drawn per seed on top of the scenario's own
/// faults and variations. People walk across the route the marks lay out.
struct FaultProfile {
  std::string file;
  Range frame_drop_rate;  ///< replaces the scenario's when set
  TimedFault camera_stall;
  TimedFault light_step;
  Range light_step_illumination;  ///< the hall's light after the step (times the scenario's)
  TimedFault slip_burst;
  Range slip_burst_sigma;
  TimedFault stuck_wheel;  ///< left or right, one each
  TimedFault joint_stall;  ///< any joint
  /// A person who steps out and crosses the route at one of its strips (perpendicular to it),
  /// from `side_m` beside it to as far on the other side, at `speed_mps`. They set off when the
  /// robot's base comes within `trigger` of the crossing point, where trigger is the distance
  /// the robot drives at `robot_speed_mps` while they walk to the route, plus `lead_m` (> 0:
  /// they reach the route before the robot; < 0: after its front has passed).
  double walker_probability = 0.0;
  Range walker_speed_mps, walker_side_m, walker_lead_m;
  double robot_speed_mps = 0.4;
};

/// Reads a fault profile; InputError naming the file and key for anything wrong.
FaultProfile loadFaultProfile(const std::string& path);

/// The scenario with the profile's faults for this seed added (deterministic; a stream of its
/// own, so the scenario's variations draw the same as without the profile).
Scenario withFaults(const Scenario& scenario, const FaultProfile& profile, uint64_t seed);

/// What withFaults added, one line each (for a campaign's table and a run's summary).
std::string describeFaults(const Scenario& faulted, const Scenario& original);

}  // namespace mmh::sim
