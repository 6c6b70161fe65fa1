// The robot loop against hand-written fake drivers: no simulator is linked, so this is the proof
// that the loop runs on any camera, base and arm that implement the driver interfaces.
#include "mmh/mission/robot_loop.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "mmh/common/clock.hpp"
#include "mmh/common/error.hpp"
#include "mmh/common/geometry.hpp"
#include "mmh/mission/executor.hpp"
#include "mmh/mission/plan.hpp"
#include "mmh/mission/task_file.hpp"

namespace mmh::mission {
namespace {

Task goTo(const std::string& station, const std::string& arm_pose) {
  Task t;
  t.goal_station = station;
  t.arm_pose = arm_pose;
  return t;
}

std::string cfg(const std::string& name) { return std::string(MMH_CONFIG_DIR) + "/" + name; }

RobotConfig shippedConfig() {
  RobotFiles f;
  f.robot = cfg("robot.yaml");
  f.camera = cfg("camera.yaml");
  f.perception = cfg("perception.yaml");
  f.navigation = cfg("navigation.yaml");
  f.site = cfg("site.yaml");
  f.mission = cfg("mission.yaml");
  f.mapping = cfg("mapping.yaml");
  f.manipulation = cfg("manipulation.yaml");
  return loadRobotConfig(f);
}

/// A base that integrates the commanded (v, omega) exactly and keeps its own clock.
class FakeBase final : public drivers::MobileBase {
 public:
  void command(double v, double w) override {
    v_ = v;
    w_ = w;
    commands.emplace_back(v, w);
  }
  drivers::Odometry odometry() const override { return {X_OB, v_, w_, t_s}; }
  void advance(double dt) {
    X_OB = X_OB * Pose2{v_ * dt, 0.0, w_ * dt};
    t_s += dt;
  }
  Pose2 X_OB;
  double t_s = 0.0;
  std::vector<std::pair<double, double>> commands;

 private:
  double v_ = 0.0, w_ = 0.0;
};

/// An arm that reaches a commanded pose when the test says so.
class FakeArm final : public drivers::Manipulator {
 public:
  FakeArm(const drivers::ArmModel& m, Eigen::VectorXd q, const FakeBase& clock)
      : model_(m), q_(std::move(q)), target_(q_), clock_(clock) {}
  drivers::JointState state() const override { return {q_, clock_.t_s}; }
  void commandJoints(const Eigen::VectorXd& q) override {
    model_.checkSize(q, "FakeArm");
    target_ = q;
  }
  bool moving() const override { return q_ != target_; }
  const drivers::ArmModel& model() const override { return model_; }
  void reach() { q_ = target_; }
  /// The arm is at q (moved there since the last state).
  void set(const Eigen::VectorXd& q) { q_ = target_ = q; }
  const Eigen::VectorXd& target() const { return target_; }

 private:
  const drivers::ArmModel& model_;
  Eigen::VectorXd q_, target_;
  const FakeBase& clock_;
};

/// Draws one orange strip on a grey floor with OpenCV's projectPoints from the pose the fake base
/// and arm are in; or fails (returns false, or throws) when told to.
class FakeCamera final : public drivers::Camera {
 public:
  FakeCamera(const CameraConfig& c, const FakeBase& base, const FakeArm& arm)
      : k_(c.atZoom(1.0)), base_(base), arm_(arm) {}
  bool grab(drivers::Frame& f) override {
    if (fail == Fail::kFalse) return false;
    if (fail == Fail::kThrow) throw std::runtime_error("USB camera unplugged");
    f.bgr.create(k_.height, k_.width, CV_8UC3);
    f.bgr.setTo(cv::Scalar(124, 128, 128));
    const Eigen::Isometry3d X_OC = base_.X_OB.to3d() * arm_.model().cameraPose(arm_.state().q);
    const Eigen::Isometry3d X_CO = X_OC.inverse();
    std::vector<cv::Point3d> corners;
    for (const auto& [sx, sy] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
      corners.emplace_back(strip_x + 0.15 * sx, strip_y + 0.025 * sy, 0.0);
    }
    cv::Mat R, rvec, tvec;
    cv::eigen2cv(Eigen::Matrix3d(X_CO.linear()), R);
    cv::Rodrigues(R, rvec);
    cv::eigen2cv(Eigen::Vector3d(X_CO.translation()), tvec);
    const cv::Matx33d K(k_.fx, 0, k_.cx, 0, k_.fy, k_.cy, 0, 0, 1);
    std::vector<cv::Point2d> px;
    cv::projectPoints(corners, rvec, tvec, K, cv::noArray(), px);
    std::vector<cv::Point> poly;
    for (const auto& p : px) poly.emplace_back(cvRound(p.x), cvRound(p.y));
    cv::fillConvexPoly(f.bgr, poly, cv::Scalar(30, 120, 235));
    f.stamp_s = base_.t_s;
    f.zoom = 1.0;
    return true;
  }
  CameraIntrinsics intrinsics() const override { return k_; }
  void setZoom(double) override {}
  double zoom() const override { return 1.0; }

  enum class Fail { kNone, kFalse, kThrow } fail = Fail::kNone;
  double strip_x = 1.0, strip_y = 0.10;  ///< strip along x_O, in O

 private:
  CameraIntrinsics k_;
  const FakeBase& base_;
  const FakeArm& arm_;
};

struct Rig {
  RobotConfig config = shippedConfig();
  FakeBase base;
  FakeArm arm{config.arm, config.arm.namedPose("navigate"), base};
  FakeCamera camera{config.camera, base, arm};
  Task task = goTo("station_b", "navigate");
  RobotLoop loop{config, task, camera, base, arm};
  CycleReport step() {
    CycleReport r = loop.cycle();
    base.advance(1.0 / 30.0);
    return r;
  }
};

TEST(RobotLoop, SteersTowardsAStripMarkLeftOfTheRobot) {
  Rig rig;
  const CycleReport r = rig.step();
  EXPECT_TRUE(r.frame_ok);
  EXPECT_TRUE(r.frame_trusted);
  EXPECT_EQ(r.marks_in_view, 1);
  EXPECT_EQ(r.mode, Mode::kFollow);
  ASSERT_TRUE(r.has_reference);
  // The path is 10 cm to the left: the robot is right of it (d < 0) and turns left.
  EXPECT_NEAR(r.d_m, -0.10, 0.01);
  EXPECT_NEAR(r.theta_err_rad, 0.0, deg2rad(1.0));
  ASSERT_EQ(rig.base.commands.size(), 1u);
  EXPECT_GT(rig.base.commands[0].second, 0.0);
  EXPECT_GE(rig.base.commands[0].first, rig.config.navigation.tracking.steering.v_min_mps);
  EXPECT_LE(rig.base.commands[0].first, rig.config.navigation.tracking.steering.v_max_mps);
  // Closed on the fakes for 4 s, the robot converges onto the strip's line.
  for (int i = 0; i < 120; ++i) rig.step();
  EXPECT_NEAR(rig.base.X_OB.y, 0.10, 0.02);
  const auto& log = rig.loop.modeSwitches();
  ASSERT_GE(log.size(), 2u);
  EXPECT_EQ(log[0].to, Mode::kSearch);
  EXPECT_EQ(log[1].to, Mode::kFollow);
  EXPECT_EQ(log[1].cause, "first strip mark");
}

TEST(RobotLoop, AFailedGrabDrivesBlindBrieflyThenStopsThenResumes) {
  Rig rig;
  for (int i = 0; i < 5; ++i) rig.step();
  rig.camera.fail = FakeCamera::Fail::kFalse;
  // Within max_blind_s (0.3 s) the loop keeps following on odometry and the remembered ray.
  CycleReport r = rig.step();
  EXPECT_FALSE(r.frame_ok);
  EXPECT_EQ(r.mode, Mode::kFollow);
  EXPECT_GT(r.v_mps, 0.0);
  for (int i = 0; i < 12; ++i) r = rig.step();  // 0.4 s without a frame
  EXPECT_EQ(r.mode, Mode::kCameraStall);
  EXPECT_EQ(rig.base.commands.back(), std::make_pair(0.0, 0.0));
  EXPECT_NE(rig.loop.modeSwitches().back().cause.find("no camera frame"), std::string::npos);
  // A driver that throws is a failed grab too, not a crash.
  rig.camera.fail = FakeCamera::Fail::kThrow;
  r = rig.step();
  EXPECT_EQ(r.mode, Mode::kCameraStall);
  rig.camera.fail = FakeCamera::Fail::kNone;
  r = rig.step();
  EXPECT_EQ(r.mode, Mode::kFollow);
  EXPECT_EQ(rig.loop.modeSwitches().back().cause, "camera frames again");
  EXPECT_GT(rig.base.commands.back().first, 0.0);
  EXPECT_EQ(rig.loop.framesFailed(), 14);
}

TEST(RobotLoop, ACameraDeadForTheTimeoutEndsTheMissionStopped) {
  Rig rig;
  rig.step();
  rig.camera.fail = FakeCamera::Fail::kFalse;
  for (int i = 0; i < 30 * 4 && !rig.loop.finished(); ++i) rig.step();
  EXPECT_TRUE(rig.loop.finished());
  EXPECT_EQ(rig.loop.mode(), Mode::kCameraFault);
  EXPECT_EQ(rig.base.commands.back(), std::make_pair(0.0, 0.0));
  // A finished loop keeps the base stopped and grabs no more frames.
  const int failed = rig.loop.framesFailed();
  rig.step();
  EXPECT_EQ(rig.loop.framesFailed(), failed);
  EXPECT_EQ(rig.base.commands.back(), std::make_pair(0.0, 0.0));
}

TEST(RobotLoop, TheBaseWaitsWhileTheArmMovesTheCameraToTheDrivingPose) {
  RobotConfig config = shippedConfig();
  FakeBase base;
  FakeArm arm(config.arm, config.arm.namedPose("home"), base);
  FakeCamera camera(config.camera, base, arm);
  RobotLoop loop(config, goTo("station_b", "navigate"), camera, base, arm);
  CycleReport r = loop.cycle();
  EXPECT_EQ(r.mode, Mode::kPrepare);
  EXPECT_FALSE(r.frame_trusted);  // frames taken while the arm moves are not used
  EXPECT_EQ(arm.target(), config.arm.namedPose("navigate"));
  EXPECT_EQ(base.commands.back(), std::make_pair(0.0, 0.0));
  arm.reach();
  r = loop.cycle();
  EXPECT_EQ(r.mode, Mode::kFollow);
  EXPECT_TRUE(r.frame_trusted);
}

TEST(RobotLoop, FramesTakenWhileTheArmTurnsTheCameraFastAreNotTrusted) {
  Rig rig;
  rig.step();
  ASSERT_TRUE(rig.step().frame_trusted);
  // The first joint turned by 5 deg within one 1/30 s cycle: 150 deg/s, blurred.
  Eigen::VectorXd q = rig.arm.state().q;
  q[0] += deg2rad(5.0);
  rig.arm.set(q);
  EXPECT_FALSE(rig.step().frame_trusted);
  // 0.5 deg in a cycle: 15 deg/s, below gaze.trust_rate_deg_s (30).
  q[0] += deg2rad(0.5);
  rig.arm.set(q);
  const CycleReport r = rig.step();
  EXPECT_TRUE(r.frame_trusted);
  EXPECT_EQ(r.marks_in_view, 1);  // and perceived through the arm's pose at the exposure
}

TEST(RobotLoop, TheGazeTurnsTheCameraTowardsTheMarkOnTheRightAndNoFasterThanItsLimit) {
  Rig rig;
  rig.camera.strip_x = 1.2;
  rig.camera.strip_y = -0.2;
  double last = 0.0;
  for (int i = 0; i < 10; ++i) {
    const CycleReport r = rig.loop.cycle();
    rig.base.t_s += 1.0 / 30.0;  // time passes, the base stays where it is
    rig.arm.reach();
    EXPECT_LE(std::abs(r.gaze_yaw_rad - last),
              rig.config.navigation.gaze.max_rate_radps / 30.0 + 1e-9);
    last = r.gaze_yaw_rad;
  }
  // The strip lies ahead along x_O; the curve is the line through it, and the camera looks at
  // that line at its look radius: right of straight ahead, since the line is 0.2 m to the right.
  EXPECT_LT(last, -deg2rad(1.0));
  EXPECT_NEAR(rig.arm.target()[0] - rig.config.arm.namedPose("navigate")[0], last, 1e-12);
}

TEST(RobotLoop, ATaskOutsideTheConfigurationIsRefused) {
  RobotConfig config = shippedConfig();
  FakeBase base;
  FakeArm arm(config.arm, config.arm.namedPose("navigate"), base);
  FakeCamera camera(config.camera, base, arm);
  EXPECT_THROW(RobotLoop(config, goTo("station_z", "navigate"), camera, base, arm),
               std::invalid_argument);
  EXPECT_THROW(RobotLoop(config, goTo("station_b", "dance"), camera, base, arm),
               std::invalid_argument);
  const TaskProblem e = validateTask(goTo("station_z", "navigate"), config);
  EXPECT_EQ(e.key, "goal_station");
  EXPECT_NE(e.message.find("no station 'station_z'"), std::string::npos);
}

/// The fake drivers' clock: a period waited out moves the base and lets the arm arrive.
class FakeClock final : public Clock {
 public:
  explicit FakeClock(Rig& rig) : rig_(rig) {}
  double now_s() const override { return rig_.base.t_s; }
  void wait(double dt_s) override {
    rig_.base.advance(dt_s);
    rig_.arm.reach();
  }

 private:
  Rig& rig_;
};

TEST(MissionWithoutSimulator, ATaskFileIsReadPlannedAndExecutedOnFakeDrivers) {
  // Only mmh::mission is linked here (tests/CMakeLists.txt): the task file, the taught view's
  // file and the executor need no simulator.
  const RobotConfig config = shippedConfig();
  const TaskFile f = loadTaskFile(cfg("tasks/transfer_a_to_c.yaml"), config);
  ASSERT_EQ(f.task.jobs.size(), 1u);
  EXPECT_EQ(f.task.jobs[0].pick_station, "station_a");
  EXPECT_EQ(f.task.goal_station, "station_c");
  EXPECT_EQ(f.max_time_s, 400.0);
  EXPECT_EQ(describe(planOf(f.task, config.site)),
            "navigate(station_a), dock(station_a), pick(station_a), leave(station_a), "
            "navigate(station_c), dock(station_c), place(station_c)");
  EXPECT_EQ(wantedOutcome(f.task), Outcome::kCompleted);
  // The executor runs one cycle per period on the robot's clock: 1 s at 30 Hz is 30 cycles, the
  // mission not over (the fake camera shows one strip), so the outcome is a timeout.
  Rig rig;
  FakeClock clock(rig);
  int cycles = 0;
  EXPECT_EQ(execute(rig.loop, clock, 1.0 / 30.0, 1.0, [&](const CycleReport&) { ++cycles; }),
            Outcome::kTimeout);
  EXPECT_EQ(cycles, 30);
  EXPECT_NEAR(clock.now_s(), 1.0, 1e-9);
  // A camera that stops delivering: camera_fault after camera_timeout_s (3 s of
  // config/mission.yaml).
  rig.camera.fail = FakeCamera::Fail::kFalse;
  const double t0 = clock.now_s();
  EXPECT_EQ(execute(rig.loop, clock, 1.0 / 30.0, 10.0), Outcome::kCameraFault);
  EXPECT_NEAR(clock.now_s() - t0, 3.0, 0.1);
  EXPECT_STREQ(toString(outcomeOf(rig.loop.mode())), "camera_fault");
}

TEST(SteadyClock, WaitsOutEachPeriodOnTheMonotonicClock) {
  // The real robot's clock: five 20 ms periods take at least 100 ms of the monotonic clock,
  // and its time is that clock's (the one the drivers stamp frames and joints on).
  SteadyClock clock;
  const double t0 = clock.now_s();
  EXPECT_NEAR(t0, monotonicNow_s(), 0.01);
  for (int i = 0; i < 5; ++i) clock.wait(0.02);
  EXPECT_GE(clock.now_s() - t0, 0.1 - 1e-3);
}

TEST(MissionWithoutSimulator, ATaughtViewFileReadsBackAndABadTaskFileNamesItsKey) {
  manipulation::ServoReference r;
  r.corners_px = {Eigen::Vector2d(300.25, 200.5), Eigen::Vector2d(340.0, 201.0),
                  Eigen::Vector2d(339.5, 260.75), Eigen::Vector2d(299.0, 259.0)};
  r.depth_m = 0.1234;
  r.fx = r.fy = 700.0;
  r.cx = 320.0;
  r.cy = 240.0;
  r.dither_roll_rad = deg2rad(6.0);
  const std::string path = testing::TempDir() + "mmh_taught_view.yaml";
  std::ofstream(path) << referenceYaml(r);
  const manipulation::ServoReference back = loadReference(path);
  for (int k = 0; k < 4; ++k) EXPECT_TRUE(back.corners_px[k].isApprox(r.corners_px[k], 1e-6));
  EXPECT_NEAR(back.depth_m, 0.1234, 1e-9);
  EXPECT_NEAR(rad2deg(back.dither_roll_rad), 6.0, 1e-6);
  // The features are the corners' (computed on reading, not stored).
  EXPECT_TRUE(back.features.isApprox(servoFeatures(r.corners_px), 1e-9));
  // The docking's taught offset reads back; a value beyond 10 cm names its key.
  const std::string dock = testing::TempDir() + "mmh_dock_offset.yaml";
  std::ofstream(dock) << dockOffsetYaml(Eigen::Vector2d(0.004125, -0.0015));
  EXPECT_TRUE(loadDockOffset(dock).isApprox(Eigen::Vector2d(0.004125, -0.0015), 1e-9));
  std::ofstream(dock) << "version: 1\noffset_B_m: [0.3, 0.0]\n";
  try {
    loadDockOffset(dock);
    ADD_FAILURE() << "loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("offset_B_m"), std::string::npos) << e.what();
  }
  // A task naming a station the site does not have: the file, the key, the station.
  const std::string bad = testing::TempDir() + "mmh_bad_task.yaml";
  std::ofstream(bad) << "task:\n  jobs:\n    - {pick: {station: station_a}, place: {station: "
                        "station_x}}\n  max_time_s: 100\n";
  try {
    loadTaskFile(bad, shippedConfig());
    ADD_FAILURE() << "loaded";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("mmh_bad_task.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("task.jobs[0].place"), std::string::npos) << what;
    EXPECT_NE(what.find("station_x"), std::string::npos) << what;
  }
}

TEST(JointHistory, InterpolatesAtTheExposureTime) {
  JointHistory h;
  h.add({Eigen::Vector2d(0.0, 1.0), 1.0});
  h.add({Eigen::Vector2d(1.0, 3.0), 2.0});
  EXPECT_TRUE(h.at(1.25)->isApprox(Eigen::Vector2d(0.25, 1.5)));
  EXPECT_TRUE(h.at(0.0)->isApprox(Eigen::Vector2d(0.0, 1.0)));
  EXPECT_TRUE(h.at(5.0)->isApprox(Eigen::Vector2d(1.0, 3.0)));
  EXPECT_FALSE(JointHistory().at(0.0).has_value());
}

TEST(PoseHistory, InterpolatesTheBaseAtTheExposureTimeAcrossTheHeadingsWrap) {
  PoseHistory h;
  EXPECT_FALSE(h.at(0.0).has_value());
  drivers::Odometry a, b;
  a.X_OB = {1.0, 2.0, deg2rad(170.0)};
  a.stamp_s = 1.0;
  b.X_OB = {2.0, 4.0, deg2rad(-170.0)};  // 20 deg on, across +-180
  b.stamp_s = 1.1;
  h.add(a);
  h.add(b);
  const Pose2 m = *h.at(1.025);
  EXPECT_NEAR(m.x, 1.25, 1e-12);
  EXPECT_NEAR(m.y, 2.5, 1e-12);
  EXPECT_NEAR(m.yaw, deg2rad(175.0), 1e-12);
  EXPECT_NEAR(h.at(1.075)->yaw, deg2rad(-175.0), 1e-12);
  EXPECT_EQ(h.at(0.5)->x, 1.0);  // before the first: the first
  EXPECT_EQ(h.at(2.0)->x, 2.0);  // after the last: the last
}

TEST(JointHistory, RatesAreTheDifferenceQuotientsOfTheBracketingStates) {
  JointHistory h;
  h.add({Eigen::Vector2d(0.0, 1.0), 1.0});
  EXPECT_FALSE(h.rateAt(1.0).has_value());
  h.add({Eigen::Vector2d(1.0, 3.0), 2.0});
  h.add({Eigen::Vector2d(1.0, 2.0), 2.5});
  EXPECT_TRUE(h.rateAt(1.5)->isApprox(Eigen::Vector2d(1.0, 2.0)));
  EXPECT_TRUE(h.rateAt(2.2)->isApprox(Eigen::Vector2d(0.0, -2.0)));
  EXPECT_TRUE(h.rateAt(9.0)->isApprox(Eigen::Vector2d(0.0, -2.0)));  // after: the last two
}

}  // namespace
}  // namespace mmh::mission
