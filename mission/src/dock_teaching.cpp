#include "mmh/mission/dock_teaching.hpp"

#include "mmh/perception/ground_projection.hpp"

namespace mmh::mission {

perception::DockingMarkOptions dockingMarkOptions(const RobotConfig& c) {
  perception::DockingMarkOptions o;
  o.band = c.perception.landmarks.band;
  o.morph_kernel_px = c.perception.landmarks.morph_kernel_px;
  o.length_m = c.site.docking.mark_length_m;
  o.width_m = c.site.docking.mark_width_m;
  return o;
}

std::optional<Eigen::Vector2d> teachDockOffset(const RobotConfig& config,
                                               const std::vector<DockTeachingLook>& looks,
                                               std::string* why) {
  perception::DockingMarkDetector detector(dockingMarkOptions(config));
  Eigen::Vector2d sum[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  int n[2] = {0, 0};
  for (const DockTeachingLook& look : looks) {
    // The camera pose from the nominal kinematics, as the docking's own looks project it.
    const perception::GroundProjector projector(config.camera.atZoom(look.zoom),
                                                config.arm.cameraPose(look.q),
                                                config.perception.projection);
    const perception::DockingMarkMeasurement m = detector.measure(look.bgr, projector);
    if (!m.found) {
      if (why) *why = "the docking mark is not wholly in a look-down frame at the docking pose";
      return std::nullopt;
    }
    const int i = look.reversed ? 1 : 0;
    sum[i] += m.p_BD;
    ++n[i];
  }
  if (n[0] == 0 || n[1] == 0) {
    if (why) *why = "the docking's teaching needs looks from the look-down pose and reversed";
    return std::nullopt;
  }
  const Eigen::Vector2d mean = 0.5 * (sum[0] / n[0] + sum[1] / n[1]);
  return Eigen::Vector2d(mean - config.site.docking.p_BD);
}

}  // namespace mmh::mission
