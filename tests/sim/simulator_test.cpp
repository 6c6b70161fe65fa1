#include "mmh/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <optional>

#include "mmh/common/geometry.hpp"

namespace mmh::sim {
namespace {

using drivers::ArmModel;
using drivers::BaseConfig;
using drivers::Frame;
using drivers::Odometry;

/// A camera without effects (the tests below that need one turn it on).
SensorOptions ideal() {
  SensorOptions s;
  s.supersampling = 1;
  s.exposure_s = 0.0;
  s.auto_exposure_tau_s = 0.0;
  s.vignetting = 0.0;
  s.soft_shadows = false;
  return s;
}

struct Parts {
  BaseConfig base;
  ArmModel arm;
  drivers::GripperConfig gripper;
  CameraConfig camera;
  Parts() {
    const auto robot = drivers::loadRobotFile(std::string(MMH_CONFIG_DIR) + "/robot.yaml");
    base = robot.base;
    arm = robot.arm;
    gripper = robot.gripper;
    camera = loadCameraFile(std::string(MMH_CONFIG_DIR) + "/camera.yaml");
  }
  std::unique_ptr<Simulator> make(World w, double slip = 0.0, uint64_t seed = 1,
                                  const SensorOptions& sensor = ideal(),
                                  const BodyOptions& body = {}, int latency_frames = 0,
                                  std::optional<bool> render_thread = {}) {
    SimOptions o;
    o.plant.camera.latency_frames = latency_frames;
    o.render_thread = render_thread;
    o.seed = seed;
    o.wheel_slip_sigma = slip;
    o.sensor = sensor;
    o.body = body;
    auto sim = std::make_unique<Simulator>(std::move(w), base, arm, camera, o, Pose2{},
                                           arm.namedPose("navigate"));
    sim->setGripper(gripper);
    return sim;
  }
};

/// Pixel of a world point, by the pinhole model.
cv::Point pixelOf(const Eigen::Isometry3d& X_WC, const CameraIntrinsics& k,
                  const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d p_C = X_WC.inverse() * p_W;
  return {static_cast<int>(std::lround(k.fx * p_C.x() / p_C.z() + k.cx)),
          static_cast<int>(std::lround(k.fy * p_C.y() / p_C.z() + k.cy))};
}

TEST(Simulator, DifferentialDriveDrivesACircle) {
  Parts p;
  auto sim = p.make(World{});
  // v = 0.3 m/s, omega = 0.5 rad/s: a circle of radius v / omega = 0.6 m once the wheels are up
  // to speed. Circumradius of three poses a third of a turn apart.
  sim->base().command(0.3, 0.5);
  sim->step(2.0);  // past the acceleration ramp
  std::vector<Eigen::Vector2d> p3;
  for (int i = 0; i < 3; ++i) {
    p3.emplace_back(sim->X_WB().x, sim->X_WB().y);
    sim->step(2.0 * kPi / 0.5 / 3.0);
  }
  const double a = (p3[1] - p3[0]).norm(), b = (p3[2] - p3[1]).norm(), c = (p3[0] - p3[2]).norm();
  const Eigen::Vector2d u = p3[1] - p3[0], w = p3[2] - p3[0];
  const double area2 = std::abs(u.x() * w.y() - u.y() * w.x());
  EXPECT_NEAR(a * b * c / (2.0 * area2), 0.6, 1e-3);
  EXPECT_NEAR(a, 0.6 * std::sqrt(3.0), 1e-3);  // an equilateral triangle inscribed
  // Without slip the odometry is the truth.
  EXPECT_NEAR(sim->base().odometry().X_OB.x, sim->X_WB().x, 1e-9);
  EXPECT_NEAR(sim->base().odometry().omega_radps, 0.5, 1e-9);
}

TEST(Simulator, WheelSpeedLimitKeepsCurvature) {
  Parts p;
  auto sim = p.make(World{});
  sim->base().command(2.0, 2.0);  // wheels would need 2.5 m/s: scaled to 0.6 m/s
  sim->step(3.0);
  const Odometry o = sim->base().odometry();
  EXPECT_NEAR(o.v_mps + 0.5 * p.base.wheel_separation_m * o.omega_radps, p.base.max_wheel_speed_mps,
              1e-9);
  EXPECT_NEAR(o.v_mps / o.omega_radps, 1.0, 1e-9);  // curvature kept
}

TEST(Simulator, SlipMakesOdometryDriftDeterministically) {
  Parts p;
  auto a = p.make(World{}, 0.05, 9), b = p.make(World{}, 0.05, 9);
  for (auto* s : {a.get(), b.get()}) {
    s->base().command(0.4, 0.1);
    s->step(10.0);
  }
  EXPECT_EQ(a->X_WB().x, b->X_WB().x);
  EXPECT_EQ(a->X_WB().yaw, b->X_WB().yaw);
  const Pose2 odo = a->base().odometry().X_OB;
  EXPECT_GT(std::hypot(odo.x - a->X_WB().x, odo.y - a->X_WB().y), 1e-4);
}

TEST(Simulator, FclCollisionAndClearanceAgainstHandGeometry) {
  Parts p;
  World w;
  Solid box;
  box.shape = Solid::Shape::kBox;
  box.name = "crate";
  box.X_WS = {1.0, 0.0, 0.0};
  box.size_m = {0.4, 0.4, 0.5};
  w.solids.push_back(box);
  auto sim = p.make(w);
  // Front edge at x = 0.40, the crate's near face at x = 0.80.
  EXPECT_NEAR(sim->clearance(), 0.40, 1e-6);
  EXPECT_EQ(sim->collisionCount(), 0);
  sim->base().command(0.3, 0.0);
  sim->step(3.0);
  EXPECT_TRUE(sim->inCollision());
  EXPECT_EQ(sim->collisionCount(), 1);
  ASSERT_EQ(sim->collidedWith().size(), 1u);
  EXPECT_EQ(sim->collidedWith()[0], "crate");
}

TEST(Simulator, EverySolidTouchedIsRecordedAlsoWhileAlreadyInContact) {
  Parts p;
  World w;
  Solid a, b;
  a.name = "crate_a";
  a.X_WS = {0.55, 0.0, 0.0};  // near face at x = 0.45: touching the front edge after 5 cm
  a.size_m = {0.2, 0.2, 0.5};
  b.name = "crate_b";
  b.X_WS = {0.0, 0.42, 0.0};  // 2 cm left of the robot's left side, beside its rear half
  b.size_m = {0.2, 0.2, 0.5};
  w.solids = {a, b};
  auto sim = p.make(w);
  EXPECT_FALSE(sim->inCollision());
  sim->base().command(0.2, 0.0);
  sim->step(1.0);
  ASSERT_TRUE(sim->inCollision());
  ASSERT_EQ(sim->collidedWith().size(), 1u);
  // Still pressing into crate_a, the robot turns right on the spot: its rear half swings left
  // into crate_b.
  sim->base().command(0.0, -0.6);
  sim->step(1.5);
  EXPECT_TRUE(sim->inCollision());
  ASSERT_EQ(sim->collidedWith().size(), 2u);
  EXPECT_EQ(sim->collidedWith()[0], "crate_a");
  EXPECT_EQ(sim->collidedWith()[1], "crate_b");
  EXPECT_EQ(sim->collisionCount(), 2);
}

/// A post from the floor to 2 m, its near face at x (the robot at the origin, facing +x).
World postAhead(double near_face_x_m) {
  World w;
  Solid post;
  post.name = "post";
  post.X_WS = {near_face_x_m + 0.05, 0.0, 0.0};
  post.size_m = {0.10, 0.40, 2.0};
  w.solids.push_back(post);
  return w;
}

TEST(Simulator, TheArmReachingOutOverTheFrontEdgeIsPartOfTheRobotsBody) {
  // config/robot.yaml's arm in its driving pose, by hand: the shoulder at (x 0.15, z 0.90), the
  // upper arm 0.55 m up (0.15, 1.45), the forearm 0.50 m leaning 20.79 deg forward (0.327,
  // 1.917), the wrist bent 131.21 deg: the flange 0.10 m on along 152.0 deg from the vertical at
  // (0.374, 1.829); the tool housing 0.14 m on from there to (0.440, 1.705), its lower front
  // corner 0.045 m across at x 0.480. The base's front edge is at x 0.40: a tall post 2 cm ahead
  // of it is within the housing's reach, one 10 cm ahead is not.
  Parts p;
  auto near = p.make(postAhead(0.42));
  EXPECT_NEAR(near->clearance(), 0.02, 1e-6);  // the base's box
  EXPECT_EQ(near->collisionCount(), 1);
  ASSERT_EQ(near->contacts().size(), 1u);
  EXPECT_EQ(near->contacts()[0].solid, "post");
  EXPECT_EQ(near->contacts()[0].part, "tool");
  auto far = p.make(postAhead(0.50));
  EXPECT_EQ(far->collisionCount(), 0);
  // Without the arm in the body (the check before), the near post was not a contact.
  BodyOptions base_only;
  base_only.arm = false;
  auto old = p.make(postAhead(0.42), 0.0, 1, ideal(), base_only);
  EXPECT_EQ(old->collisionCount(), 0);
  // Creeping towards the far post: the housing touches it 2 cm on, while the base is still 6 cm
  // from it.
  far->base().command(0.2, 0.0);
  far->step(0.3);  // 0.04 m: 0.2 s accelerating at 1 m/s^2, 0.1 s at 0.2 m/s
  EXPECT_EQ(far->collisionCount(), 1);
  EXPECT_NEAR(far->clearance(), 0.06, 0.005);
}

TEST(Simulator, AHeldWorkpieceThatTouchesASolidIsACollisionRestingOnItsSupportIsNot) {
  Parts p;
  World w;
  Solid station;
  station.name = "station";
  station.is_station = true;
  station.X_WS = {0.15, -0.95, 0.0};
  station.size_m = {1.20, 0.50, 0.90};
  // A post standing up 6 cm through the station's top, 1 cm ahead of the workpiece's front face.
  Solid post;
  post.name = "post";
  post.X_WS = {0.15 + 0.03 + 0.01 + 0.02, -0.85, 0.0};
  post.size_m = {0.04, 0.10, 0.96};
  Workpiece wp;
  wp.X_WP = Eigen::Isometry3d(Eigen::Translation3d(0.15, -0.85, 0.90));
  w.solids = {station, post};
  w.workpieces = {wp};
  auto sim = p.make(w);
  ASSERT_TRUE(sim->placeTool(wp.X_WGrasp()));  // B = W at the start
  sim->gripper().close();
  sim->step(1.0);
  ASSERT_TRUE(sim->graspTruth().holding);
  EXPECT_EQ(sim->collisionCount(), 0);  // resting on the station's top: no contact
  // The base creeps forward: the held workpiece slides 1 cm to the post, then into it.
  sim->base().command(0.05, 0.0);
  sim->step(1.0);
  EXPECT_EQ(sim->collisionCount(), 1);
  ASSERT_FALSE(sim->contacts().empty());
  EXPECT_EQ(sim->contacts()[0].solid, "post");
  EXPECT_EQ(sim->contacts()[0].part, "workpiece");
}

double meanGreen(const cv::Mat& img) { return cv::mean(img)[1]; }

TEST(Simulator, AutoExposureFollowsAStepOfLightWithItsLag) {
  Parts p;
  World w;
  w.floor.texture_amplitude = 0.0;
  w.light_steps = {{1.99, 1.6}};  // just before 2 s the hall gets 60% brighter
  SensorOptions s = ideal();
  s.auto_exposure_tau_s = 0.3;
  auto sim = p.make(w, 0.0, 1, s);
  Frame f;
  const double dt = 1.0 / 30.0;
  double before = 0.0;
  while (sim->time() < 2.0 - 1e-9) {
    ASSERT_TRUE(sim->camera().grab(f));
    before = meanGreen(f.bgr);
    sim->step(dt);
  }
  EXPECT_NEAR(before / 255.0, s.auto_exposure_target, 0.02);  // settled on its target
  ASSERT_TRUE(sim->camera().grab(f));
  const double jump = meanGreen(f.bgr);
  EXPECT_NEAR(jump / before, 1.6, 0.05);  // the exposure has not reacted yet
  // One time constant later the excess has fallen to about 1/e (in log exposure); after five,
  // the image is back on target.
  std::vector<double> means;
  for (int i = 0; i < 45; ++i) {
    sim->step(dt);
    ASSERT_TRUE(sim->camera().grab(f));
    means.push_back(meanGreen(f.bgr));
  }
  const double at_tau = means[8];  // 9 frames = 0.3 s
  EXPECT_NEAR(std::log(at_tau / before) / std::log(1.6), std::exp(-1.0), 0.12);
  EXPECT_NEAR(means.back() / before, 1.0, 0.03);
}

TEST(Simulator, DroppedFramesAreReportedAsDropped) {
  Parts p;
  SensorOptions s = ideal();
  s.frame_drop_rate = 0.3;
  s.stalls = {{4.98, 1.0}};  // between the frames at 4.97 s and 5.0 s
  auto sim = p.make(World{}, 0.0, 3, s);
  Frame f;
  int failed = 0;
  for (int i = 0; i < 150; ++i) {  // 0 .. 5 s
    if (!sim->camera().grab(f)) ++failed;
    sim->step(1.0 / 30.0);
  }
  EXPECT_EQ(sim->framesDropped(), failed);
  EXPECT_NEAR(failed, 45, 18);  // binomial(150, 0.3): sd 5.6
  // The stall: nothing at all for its second.
  int during = 0;
  for (int i = 0; i < 30; ++i) {
    if (sim->camera().grab(f)) ++during;
    sim->step(1.0 / 30.0);
  }
  EXPECT_EQ(during, 0);
}

TEST(Simulator, ACameraWithLatencyDeliversEachFrameOneGrabLaterWithItsExposureStamp) {
  // The same world and commands with and without one frame of latency: every frame the camera
  // with latency delivers is, byte for byte and stamp for stamp, the one the other delivered a
  // grab before, drawn on the render thread meanwhile or at its exposure; drops and the exposure
  // control included.
  Parts p;
  World w;
  FloorMark m;
  m.X_WK = {1.0, 0.1, 0.4};
  w.marks.push_back(m);
  Solid box;
  box.X_WS = {1.6, -0.3, 0.2};
  box.size_m = {0.3, 0.3, 0.4};
  w.solids.push_back(box);
  w.light_steps = {{0.5, 1.4}};
  SensorOptions s;  // the realistic camera: motion blur, auto exposure, shadows, supersampling
  s.frame_drop_rate = 0.2;
  for (const bool thread : {true, false}) {
    auto now = p.make(w, 0.0, 5, s, {}, 0);
    auto late = p.make(w, 0.0, 5, s, {}, 1, thread);
    Frame a, b;
    std::optional<Frame> previous;
    int compared = 0;
    for (int i = 0; i < 40; ++i) {
      const bool got_now = now->camera().grab(a);
      const bool got_late = late->camera().grab(b);
      EXPECT_EQ(got_late, previous.has_value()) << "grab " << i;
      if (got_late && previous) {
        EXPECT_EQ(b.stamp_s, previous->stamp_s);
        EXPECT_EQ(b.zoom, previous->zoom);
        EXPECT_EQ(cv::countNonZero(cv::Mat(b.bgr.reshape(1) != previous->bgr.reshape(1))), 0);
        ++compared;
      }
      previous.reset();
      if (got_now) previous = Frame{a.bgr.clone(), a.stamp_s, a.zoom};
      for (auto* sim : {now.get(), late.get()}) {
        sim->base().command(0.3, 0.4);
        sim->step(1.0 / 30.0);
      }
    }
    EXPECT_GT(compared, 20) << thread;
    EXPECT_EQ(late->framesDropped(), now->framesDropped()) << thread;
  }
}

TEST(Simulator, WrongJointVectorSizesAreProgrammingErrors) {
  Parts p;
  auto sim = p.make(World{});
  EXPECT_THROW(sim->arm().commandJoints(Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_THROW(p.arm.forward(Eigen::VectorXd::Zero(7)), std::invalid_argument);
  SimOptions o;
  EXPECT_THROW(Simulator(World{}, p.base, p.arm, p.camera, o, Pose2{}, Eigen::VectorXd::Zero(2)),
               std::invalid_argument);
}

TEST(Simulator, CameraSeesAMarkWhereTheModelSaysAndIsDeterministic) {
  Parts p;
  World w;
  FloorMark m;
  m.shape = FloorMark::Shape::kStrip;
  m.X_WK = {1.5, 0.0, 0.0};
  m.length_m = 0.3;
  m.width_m = 0.1;
  m.color = {240, 100, 20};
  w.marks.push_back(m);
  auto sim = p.make(w);
  const Eigen::Isometry3d X_WC = sim->X_WC();
  // Pixel of the strip centre, by hand: project (1.5, 0, 0) with the pinhole.
  const cv::Point px_mark = pixelOf(X_WC, p.camera.atZoom(1.0), {1.5, 0, 0});
  Frame f1, f2;
  sim->camera().grab(f1);
  const cv::Vec3b px = f1.bgr.at<cv::Vec3b>(px_mark);
  EXPECT_NEAR(px[2], 240, 12);
  EXPECT_NEAR(px[1], 100, 12);
  EXPECT_NEAR(px[0], 20, 12);
  const cv::Vec3b floor = f1.bgr.at<cv::Vec3b>(10, 10);
  EXPECT_NEAR(floor[1], 128, 20);
  // Same seed and frame index: the same image. The next frame differs only by sensor noise.
  auto sim2 = p.make(w);
  sim2->camera().grab(f2);
  EXPECT_EQ(cv::norm(f1.bgr, f2.bgr, cv::NORM_INF), 0.0);
  sim2->camera().grab(f2);
  EXPECT_GT(cv::norm(f1.bgr, f2.bgr, cv::NORM_INF), 0.0);
  EXPECT_LT(cv::norm(f1.bgr, f2.bgr, cv::NORM_L1) / static_cast<double>(f1.bgr.total()), 15.0);
}

}  // namespace
}  // namespace mmh::sim

namespace mmh::sim {
namespace {

TEST(Renderer, BoxesAndCylindersHideTheFloorBehindThem) {
  Parts p;
  World w;
  Solid box;
  box.shape = Solid::Shape::kBox;
  box.X_WS = {1.3, -0.4, 0.3};
  box.size_m = {0.3, 0.3, 0.4};
  box.color = {20, 200, 40};
  Solid cyl;
  cyl.shape = Solid::Shape::kCylinder;
  cyl.X_WS = {1.5, 0.4, 0.0};
  cyl.radius_m = 0.15;
  cyl.height_m = 0.6;
  cyl.color = {30, 40, 220};
  w.solids = {box, cyl};
  // A mark on the floor right behind the box's top centre as the camera (0.398, 0, 1.785) sees it.
  const Eigen::Vector3d top(1.3, -0.4, 0.4), cam(0.3979, 0.0, 1.785);
  const Eigen::Vector3d behind_W = cam + (top - cam) * (cam.z() / (cam.z() - top.z()));
  FloorMark hidden;
  hidden.X_WK = {behind_W.x(), behind_W.y(), 0.0};
  w.marks.push_back(hidden);
  auto sim = p.make(w);
  Frame f;
  sim->camera().grab(f);
  const CameraIntrinsics k = p.camera.atZoom(1.0);
  const auto shadedAs = [&](const cv::Point& px, const Rgb& c) {
    const cv::Vec3b got = f.bgr.at<cv::Vec3b>(px);
    // Lambert shading scales the colour by 0.55 to 1.0; noise is a few grey levels.
    for (int ch = 0; ch < 3; ++ch) {
      const double want = c[2 - ch];
      if (got[ch] < 0.55 * want - 10 || got[ch] > want + 10) return false;
    }
    return true;
  };
  // The box's top-face centre and the cylinder's side facing the camera.
  const cv::Point top_px = pixelOf(sim->X_WC(), k, top);
  EXPECT_TRUE(shadedAs(top_px, box.color));
  EXPECT_TRUE(shadedAs(pixelOf(sim->X_WC(), k, {1.36, 0.4, 0.3}), cyl.color));
  // The mark behind the box projects to the same pixel and does not show through.
  const cv::Point behind = pixelOf(sim->X_WC(), k, behind_W);
  EXPECT_LE(std::abs(behind.x - top_px.x) + std::abs(behind.y - top_px.y), 1);
  EXPECT_FALSE(shadedAs(behind, hidden.color));
  EXPECT_GT(sim->clearance(), 0.3);
}

}  // namespace
}  // namespace mmh::sim
