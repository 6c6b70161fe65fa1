#include "mmh/mission/robot_config.hpp"

#include <algorithm>
#include <cmath>

#include "mmh/mission/gaze.hpp"

namespace mmh::mission {

RobotConfig loadRobotConfig(const RobotFiles& files) {
  RobotConfig c;
  drivers::RobotDescription robot = drivers::loadRobotFile(files.robot);
  c.base = robot.base;
  c.arm = std::move(robot.arm);
  c.gripper = robot.gripper;
  c.camera = loadCameraFile(files.camera);
  c.perception = perception::loadPerceptionFile(files.perception);
  c.navigation = navigation::loadNavigationFile(files.navigation, robotShapeOf(c.base));
  c.site = navigation::loadSiteFile(files.site);
  c.perception.landmarks.geometry = markGeometryOf(c.site);
  const ConfigNode mission = ConfigNode::loadFile(files.mission);
  c.supervisor = loadSupervisorOptions(mission.child("supervisor"));
  mission.finish();
  c.map = mapping::loadMappingFile(files.mapping);
  checkGaze(c, files);
  return c;
}

void checkGaze(const RobotConfig& c, const RobotFiles& files) {
  if (!c.navigation.gaze.enabled || !c.arm.hasNamedPose("navigate")) return;
  try {
    WaistGaze(c.arm, c.arm.namedPose("navigate"), c.base, c.navigation.gaze);
  } catch (const InputError& e) {
    throw InputError(files.navigation + ": gaze.max_yaw_deg: " + e.what() + " (the robot of " +
                     files.robot + " in its 'navigate' pose)");
  }
}

navigation::RobotShape robotShapeOf(const drivers::BaseConfig& base) {
  return {base.frontEdgeX(), 0.5 * base.width_m};
}

mapping::Footprint footprintOf(const drivers::BaseConfig& base) {
  return {base.length_m, base.width_m, base.height_m, base.footprint_center_x_m};
}

perception::MarkGeometry markGeometryOf(const navigation::Site& site) {
  perception::MarkGeometry g;
  g.strip_length_m = site.strip_length_m;
  g.strip_width_m = site.strip_width_m;
  g.ring_inner_ratio = site.ring_inner_ratio;
  g.ring_outer_radii_m.clear();
  for (const auto& s : site.stations) g.ring_outer_radii_m.push_back(s.ring_outer_radius_m);
  return g;
}

std::string validateTask(const Task& task, const RobotConfig& config) {
  if (!config.site.find(task.goal_station)) {
    std::string names;
    for (const auto& s : config.site.stations) names += (names.empty() ? "" : ", ") + s.name;
    return "no station '" + task.goal_station + "' in the site (stations: " + names + ")";
  }
  if (!config.arm.hasNamedPose(task.arm_pose)) return "no named arm pose '" + task.arm_pose + "'";
  if (task.dock && !lookDownPoses(config)) {
    return "dock: the arm cannot put the camera " +
           std::to_string(config.navigation.docking.look_down_height_m) +
           " m above the docking mark looking down (navigation docking.look_down_height_m, site "
           "docking.mark_xy_m)";
  }
  return {};
}

std::optional<LookDownPoses> lookDownPoses(const RobotConfig& config) {
  const drivers::ArmModel& arm = config.arm;
  const Eigen::Vector2d& p = config.site.docking.p_BD;
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
  X_BC.translation() = Eigen::Vector3d(p.x(), p.y(), config.navigation.docking.look_down_height_m);
  // Optical axis down, image x along x_B (so image y along -y_B).
  X_BC.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  // Seeded from the driving pose with the first joint turned towards the mark.
  Eigen::VectorXd seed =
      arm.hasNamedPose("navigate") ? arm.namedPose("navigate") : Eigen::VectorXd::Zero(arm.dof());
  const Eigen::Vector3d p_arm = arm.forward(Eigen::VectorXd::Zero(arm.dof())).translation();
  seed[0] = std::atan2(p.y() - p_arm.y(), p.x() - p_arm.x());
  const auto q = arm.cameraInverse(X_BC, seed);
  if (!q) return std::nullopt;
  // Half a turn about the optical axis (for this arm's mount: the last joint).
  Eigen::Isometry3d X_BC_reversed = X_BC;
  X_BC_reversed.linear() = X_BC.linear() * Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitZ());
  Eigen::VectorXd seed_reversed = *q;
  const int last = arm.dof() - 1;
  seed_reversed[last] += (*q)[last] + kPi <= arm.upper()[last] ? kPi : -kPi;
  const auto q_reversed = arm.cameraInverse(X_BC_reversed, seed_reversed);
  if (!q_reversed) return std::nullopt;
  LookDownPoses out;
  out.q = *q;
  out.q_reversed = *q_reversed;
  out.X_BC = arm.cameraPose(*q);
  return out;
}

}  // namespace mmh::mission
