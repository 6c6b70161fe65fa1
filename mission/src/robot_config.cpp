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
  return {};
}

}  // namespace mmh::mission
