#include "mmh/mission/supervisor.hpp"

namespace mmh::mission {

const char* toString(Mode m) {
  switch (m) {
    case Mode::kPrepare:
      return "prepare";
    case Mode::kSearch:
      return "search";
    case Mode::kFollow:
      return "follow";
    case Mode::kApproach:
      return "approach";
    case Mode::kAvoid:
      return "avoid";
    case Mode::kBlocked:
      return "blocked";
    case Mode::kCameraStall:
      return "camera_stall";
    case Mode::kProtectiveStop:
      return "protective_stop";
    case Mode::kArrived:
      return "arrived";
    case Mode::kLost:
      return "lost";
    case Mode::kCameraFault:
      return "camera_fault";
    case Mode::kPosition:
      return "position";
    case Mode::kDock:
      return "dock";
    case Mode::kDocked:
      return "docked";
    case Mode::kDockFailed:
      return "dock_failed";
    case Mode::kManipulate:
      return "manipulate";
    case Mode::kGrasped:
      return "grasped";
    case Mode::kGraspFailed:
      return "grasp_failed";
    case Mode::kLeave:
      return "leave";
    case Mode::kCompleted:
      return "completed";
    case Mode::kPlaceFailed:
      return "place_failed";
    case Mode::kWorkpieceLost:
      return "workpiece_lost";
    case Mode::kPlaceBlocked:
      return "place_blocked";
    case Mode::kCameraMoved:
      return "camera_moved";
  }
  return "?";
}

bool isTerminal(Mode m) {
  return m == Mode::kArrived || m == Mode::kLost || m == Mode::kCameraFault ||
         m == Mode::kBlocked || m == Mode::kDocked || m == Mode::kDockFailed ||
         m == Mode::kGrasped || m == Mode::kGraspFailed || m == Mode::kCompleted ||
         m == Mode::kPlaceFailed || m == Mode::kWorkpieceLost || m == Mode::kPlaceBlocked ||
         m == Mode::kCameraMoved;
}

std::string SupervisorOptions::validate() const {
  if (camera_timeout_s <= max_blind_s) return "camera_timeout_s must exceed max_blind_s";
  return {};
}

SupervisorOptions loadSupervisorOptions(const ConfigNode& node) {
  SupervisorOptions o;
  o.max_blind_s = node.number("max_blind_s", 0.0, 10.0);
  o.camera_timeout_s = node.number("camera_timeout_s", 0.01, 600.0);
  if (const auto e = o.validate(); !e.empty()) node.fail("camera_timeout_s", e);
  return o;
}

void Supervisor::request(Mode to, double t_s, const std::string& cause) {
  if (to == mode_ || isTerminal(mode_)) return;
  log_.push_back({t_s, mode_, to, cause});
  mode_ = to;
}

}  // namespace mmh::mission
