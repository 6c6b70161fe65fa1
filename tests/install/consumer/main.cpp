// Uses the installed headers and libraries: loads the installed config, projects the image centre
// onto the floor in the navigation pose, and puts the point into an obstacle map.
#include <cstdio>
#include <mmh/mapping/obstacle_map.hpp>
#include <mmh/mission/robot_config.hpp>
#include <mmh/perception/ground_projection.hpp>

int main() {
  const std::string d = std::string(MMH_CONFIG_DIR) + "/";
  const mmh::mission::RobotConfig c = mmh::mission::loadRobotConfig(
      {d + "robot.yaml", d + "camera.yaml", d + "perception.yaml", d + "navigation.yaml",
       d + "site.yaml", d + "mission.yaml", d + "mapping.yaml", d + "manipulation.yaml"});
  const Eigen::Isometry3d X_BC = c.arm.cameraPose(c.arm.namedPose("navigate"));
  const mmh::perception::GroundProjector projector(c.camera.atZoom(1.0), X_BC);
  const auto p_BQ = projector.pixelToGround({320.0, 240.0});
  if (!p_BQ) return 1;
  mmh::mapping::ObstacleMap map;
  map.insertFloorRays({{X_BC.translation().head<2>(), *p_BQ, true}});
  std::printf("image centre on the floor at x = %.3f m, y = %.3f m; cloud of %zu\n", p_BQ->x(),
              p_BQ->y(), map.cloudSize());
  return map.cloudSize() == 1 ? 0 : 1;
}
