#pragma once

#include <string>

#include "mmh/common/camera_model.hpp"
#include "mmh/drivers/arm.hpp"
#include "mmh/drivers/base.hpp"
#include "mmh/drivers/sim/simulator.hpp"
#include "mmh/drivers/sim/world.hpp"
#include "mmh/navigation/path_follower.hpp"
#include "mmh/perception/ground_projection.hpp"
#include "mmh/perception/landmarks.hpp"

namespace mmh::app {

/// The robot and its software, as read from config/robot.yaml, camera.yaml, perception.yaml and
/// navigation.yaml.
struct SystemConfig {
  drivers::BaseConfig base;
  drivers::ArmModel arm;
  CameraConfig camera;
  perception::LandmarkOptions landmarks;
  perception::ProjectionModel projection = perception::ProjectionModel::kExact;
  navigation::PathFollowerOptions path;
};

struct Scenario {
  std::string file;
  std::string name;
  std::string description;
  SystemConfig system;
  drivers::sim::World world;
  drivers::sim::SimOptions sim;
  Pose2 X_WB0;
  std::string arm_pose = "navigate";
  std::string goal_ring;  ///< name of the ring mark the robot must stop at
  double max_time_s = 120.0;
};

/// Reads a scenario and the system config files it names (paths relative to the scenario file,
/// defaults ../robot.yaml, ../camera.yaml, ../perception.yaml, ../navigation.yaml). Throws
/// InputError naming file, line and key for anything wrong.
Scenario loadScenario(const std::string& path);

perception::LandmarkOptions loadPerceptionFile(const std::string& path,
                                               perception::ProjectionModel* model);
CameraConfig loadCameraFile(const std::string& path);

}  // namespace mmh::app
