#include "scenario.hpp"

namespace mmh::app {

CameraConfig loadCameraFile(const std::string& path) {
  const ConfigNode root = ConfigNode::loadFile(path);
  CameraConfig c = loadCameraConfig(root.child("camera"));
  root.finish();
  return c;
}

perception::LandmarkOptions loadPerceptionFile(const std::string& path,
                                               perception::ProjectionModel* model) {
  const ConfigNode root = ConfigNode::loadFile(path);
  perception::LandmarkOptions o = perception::loadLandmarkOptions(root.child("landmarks"));
  const std::string m = root.choice("projection_model", {"exact", "paper"});
  if (model)
    *model =
        m == "paper" ? perception::ProjectionModel::kPaper : perception::ProjectionModel::kExact;
  root.finish();
  return o;
}

Scenario loadScenario(const std::string& path) {
  const ConfigNode root = ConfigNode::loadFile(path);
  Scenario s;
  s.file = path;
  s.name = root.string("name");
  s.description = root.stringOr("description", "");

  const std::string robot_file = root.pathOr("robot_file", "../robot.yaml");
  const std::string camera_file = root.pathOr("camera_file", "../camera.yaml");
  const std::string perception_file = root.pathOr("perception_file", "../perception.yaml");
  const std::string navigation_file = root.pathOr("navigation_file", "../navigation.yaml");

  {
    const ConfigNode robot = ConfigNode::loadFile(robot_file);
    s.system.base = drivers::loadBaseConfig(robot.child("base"));
    s.system.arm = drivers::ArmModel::load(robot.child("arm"));
    robot.finish();
  }
  s.system.camera = loadCameraFile(camera_file);
  s.system.landmarks = loadPerceptionFile(perception_file, &s.system.projection);
  {
    const ConfigNode nav = ConfigNode::loadFile(navigation_file);
    s.system.path = navigation::loadPathFollowerOptions(nav.child("path_following"),
                                                        s.system.base.frontEdgeX());
    nav.finish();
  }

  s.world = drivers::sim::loadWorld(root.child("world"));
  const ConfigNode start = root.child("start");
  const auto xy = start.numbers("xy", 2, -1e4, 1e4);
  s.X_WB0 = {xy[0], xy[1], deg2rad(start.number("yaw_deg", -360.0, 360.0))};
  s.arm_pose = start.stringOr("arm_pose", s.arm_pose);
  if (!s.system.arm.hasNamedPose(s.arm_pose))
    start.fail("arm_pose", "no such named pose in " + robot_file);

  const ConfigNode task = root.child("task");
  s.goal_ring = task.string("goal_ring");
  const auto* ring = s.world.findMark(s.goal_ring);
  if (!ring || ring->shape != drivers::sim::FloorMark::Shape::kRing) {
    task.fail("goal_ring", "no ring mark named '" + s.goal_ring + "' in world.marks");
  }
  s.max_time_s = task.number("max_time_s", 1.0, 3600.0);

  s.sim.seed = static_cast<uint64_t>(root.integer("seed", 0, 2147483647));
  if (root.has("faults")) {
    const ConfigNode f = root.child("faults");
    s.sim.wheel_slip_sigma = f.numberOr("wheel_slip_sigma", s.sim.wheel_slip_sigma, 0.0, 0.5);
    s.sim.hand_eye_error = f.poseOr("hand_eye_error", s.sim.hand_eye_error);
    s.system.camera.noise_sigma =
        f.numberOr("camera_noise_sigma", s.system.camera.noise_sigma, 0.0, 100.0);
  }
  root.finish();
  return s;
}

}  // namespace mmh::app
