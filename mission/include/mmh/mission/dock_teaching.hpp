#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "mmh/mission/robot_config.hpp"
#include "mmh/perception/docking_mark.hpp"

namespace mmh::mission {

/// The docking mark detector as the robot's configuration sets it up (the marks' colour band,
/// the mark's size from the site).
perception::DockingMarkOptions dockingMarkOptions(const RobotConfig& config);

/// One look-down frame taken for the docking's teaching: the image, the joints the arm's
/// encoders reported while it was exposed, the zoom, and whether the camera was in the
/// look-down pose turned half a turn (`LookDownPoses::q_reversed`).
struct DockTeachingLook {
  cv::Mat bgr;
  Eigen::VectorXd q;
  double zoom = 1.0;
  bool reversed = false;
};

/// The docking's taught offset (commissioning): with the base standing on a station's docking
/// pose, the docking mark is measured from the look-down pose and from it reversed; the mean of
/// the two (the camera's own tilt and shift change sign with the reversal and cancel) minus
/// where the station's layout puts the mark is what the arm's joint and link errors do to the
/// look-down measurement (they do not turn with the camera, so the docking's own reversal
/// cannot see them). In B, m; `navigation::DockingController::setTaughtOffset` removes it from
/// every measurement. nullopt, with the reason in `why`, when a look misses the mark or either
/// pose has no look.
std::optional<Eigen::Vector2d> teachDockOffset(const RobotConfig& config,
                                               const std::vector<DockTeachingLook>& looks,
                                               std::string* why);

}  // namespace mmh::mission
