#pragma once

#include <string>
#include <vector>

#include "mmh/common/config.hpp"

namespace mmh::mission {

/// The robot's modes. Manipulate joins in a later stage of the mission.
enum class Mode {
  kPrepare,         ///< the arm moves the camera to the driving pose; the base waits
  kSearch,          ///< no path yet: straight ahead slowly until the first strip mark
  kFollow,          ///< path tracking along the strip marks (eqs. 5-7)
  kApproach,        ///< the goal station's ring is known: braking to the stop point
  kAvoid,           ///< an obstacle blocks the path's corridor: on a detour that rejoins the path
  kCameraStall,     ///< no camera frame for too long: protective stop until frames return
  kProtectiveStop,  ///< an obstacle's foot in the protective field: stopped until it is clear
  kArrived,         ///< stopped at the goal station (terminal, success)
  kLost,            ///< no mark for too long (terminal)
  kCameraFault,     ///< no camera frame for the timeout (terminal)
  kBlocked,         ///< stopped before an obstacle with no open detour (terminal)
  kPosition,        ///< stopped behind the positioning mark: lateral check, back up and retry
  kDock,            ///< camera looking down at the docking mark: angle, then longitudinal alignment
  kDocked,          ///< docked at the goal station (terminal, success)
  kDockFailed,      ///< the retries or alignments were used up, or a mark was lost (terminal)
  kManipulate,      ///< docked: the arm's look-and-move servo onto the workpiece, then Catch
  kGrasped,         ///< the workpiece is held and lifted (terminal, success)
  kGraspFailed,     ///< the servo did not converge, the face was lost, or the fingers closed empty
  kLeave,          ///< leaving a station: the arm back to the driving pose, then on along the marks
  kCompleted,      ///< every step of the plan done (terminal, success): the jobs' workpieces placed
  kPlaceFailed,    ///< the place's servo or a move of it failed (terminal)
  kWorkpieceLost,  ///< in transit: the fingers found no workpiece on the deck (terminal)
  kPlaceBlocked,   ///< the place fixture is occupied: seen, not placed on (terminal)
  kCameraMoved,    ///< the deck's check plate not where taught: the camera's mount moved (terminal)
};

const char* toString(Mode m);
bool isTerminal(Mode m);

struct ModeSwitch {
  double t_s = 0.0;
  Mode from = Mode::kPrepare;
  Mode to = Mode::kPrepare;
  std::string cause;
};

struct SupervisorOptions {
  double max_blind_s = 0.30;      ///< drive on odometry and remembered marks this long
  double camera_timeout_s = 3.0;  ///< then the mission fails

  std::string validate() const;
};

SupervisorOptions loadSupervisorOptions(const ConfigNode& node);

/// Owns the current mode and logs every switch with its cause.
class Supervisor {
 public:
  Mode mode() const { return mode_; }
  /// Switches (and logs) when `to` differs from the current mode; a terminal mode is final.
  void request(Mode to, double t_s, const std::string& cause);
  const std::vector<ModeSwitch>& log() const { return log_; }

 private:
  Mode mode_ = Mode::kPrepare;
  std::vector<ModeSwitch> log_;
};

}  // namespace mmh::mission
