// The plant apart from the model: each effect against the value it should give, computed by hand,
// and the drivers reporting the nominal model while the world moves by the plant.
#include "mmh/sim/plant.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "mmh/common/geometry.hpp"
#include "mmh/sim/simulator.hpp"

namespace mmh::sim {
namespace {

SensorOptions ideal() {
  SensorOptions s;
  s.supersampling = 1;
  s.exposure_s = 0.0;
  s.auto_exposure_tau_s = 0.0;
  s.vignetting = 0.0;
  s.soft_shadows = false;
  return s;
}

struct Rig {
  drivers::RobotDescription robot =
      drivers::loadRobotFile(std::string(MMH_CONFIG_DIR) + "/robot.yaml");
  CameraConfig camera = loadCameraFile(std::string(MMH_CONFIG_DIR) + "/camera.yaml");
  std::unique_ptr<Simulator> make(const Plant& plant, World w = World{},
                                  const Eigen::VectorXd* q0 = nullptr) {
    SimOptions o;
    o.wheel_slip_sigma = 0.0;
    o.camera_noise_sigma = 0.0;
    o.sensor = ideal();
    o.plant = plant;
    return std::make_unique<Simulator>(std::move(w), robot.base, robot.arm, camera, o, Pose2{},
                                       q0 ? *q0 : robot.arm.namedPose("navigate"));
  }
};

double angleBetween(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

TEST(Plant, OfDefaultsIsTheModel) {
  Rig rig;
  auto sim = rig.make(Plant{});
  const Eigen::VectorXd q = rig.robot.arm.namedPose("navigate");
  const Eigen::Isometry3d X_BC = rig.robot.arm.cameraPose(q);
  EXPECT_LT((sim->X_WC().translation() - X_BC.translation()).norm(), 1e-12);
  EXPECT_LT(angleBetween(sim->X_WC(), X_BC), 1e-9);
}

TEST(Plant, AJointZeroOffsetTurnsTheCameraByItWhileTheEncoderReadsTheCommand) {
  Rig rig;
  Plant p;
  p.arm.joint_zero_offset_rad = {0, 0, 0, 0, deg2rad(0.1), 0};  // the wrist
  auto sim = rig.make(p);
  const Eigen::VectorXd q = rig.robot.arm.namedPose("navigate");
  EXPECT_LT((sim->arm().state().q - q).norm(), 1e-12);  // the encoders read the command
  // The nominal model (what the driver reports) puts the camera where the robot believes it is.
  const Eigen::Isometry3d X_BC_believed = sim->arm().model().cameraPose(sim->arm().state().q);
  // A turn of 0.1 deg about the wrist's axis: the camera's orientation is off by exactly that.
  EXPECT_NEAR(rad2deg(angleBetween(sim->X_WC(), X_BC_believed)), 0.1, 1e-9);
}

TEST(Plant, LinkLengthErrorsLengthenTheStraightArmByTheirSum) {
  Rig rig;
  Plant p;
  // The waist's and wrist's origins have zero length (config/robot.yaml): their errors do nothing.
  p.arm.link_length_error_m = {0.003, 0.001, 0.0005, 0.0, 0.004, 0.0002};
  const Eigen::VectorXd home = rig.robot.arm.namedPose("home");  // straight up
  auto sim = rig.make(p, World{}, &home);
  const Eigen::Vector3d d =
      sim->trueFlangeInBase().translation() - rig.robot.arm.forward(home).translation();
  EXPECT_NEAR(d.z(), 0.001 + 0.0005 + 0.0002, 1e-12);
  EXPECT_NEAR(d.head<2>().norm(), 0.0, 1e-12);
}

TEST(Plant, GravitySagGrowsWithTheReachBeyondEachHorizontalJoint) {
  Rig rig;
  Eigen::VectorXd q = rig.robot.arm.namedPose("home");
  q[1] = deg2rad(90.0);           // the shoulder laid flat: the arm reaches along +x
  const double k = deg2rad(0.1);  // per metre
  const Eigen::VectorXd sag = gravitySag(rig.robot.arm, q, k);
  // Reach from the shoulder 0.55 + 0.50 + 0.10 m, the elbow 0.60 m, the wrist 0.10 m; a turn
  // about +y lowers a point on +x, so the sag is positive. Vertical and along-the-arm axes: none.
  EXPECT_NEAR(sag[0], 0.0, 1e-12);
  EXPECT_NEAR(sag[1], k * 1.15, 1e-12);
  EXPECT_NEAR(sag[2], k * 0.60, 1e-12);
  EXPECT_NEAR(sag[3], 0.0, 1e-12);
  EXPECT_NEAR(sag[4], k * 0.10, 1e-12);
  EXPECT_NEAR(sag[5], 0.0, 1e-12);
  Plant p;
  p.arm.sag_rad_per_m = k;
  auto sim = rig.make(p, World{}, &q);
  EXPECT_LT(sim->trueFlangeInBase().translation().z(), rig.robot.arm.forward(q).translation().z());
}

TEST(Plant, BacklashLetsTheMotorTurnBackWithoutTheLink) {
  Rig rig;
  Plant p;
  p.arm.backlash_rad = deg2rad(0.2);
  const Eigen::VectorXd home = rig.robot.arm.namedPose("home");
  auto sim = rig.make(p, World{}, &home);
  Eigen::VectorXd q = home;
  const auto moveTo = [&](double deg) {
    q[0] = deg2rad(deg);
    sim->arm().commandJoints(q);
    sim->step(1.0);
    return rad2deg(sim->trueLinkAngles()[0]);
  };
  EXPECT_NEAR(moveTo(10.0), 9.9, 1e-9);  // the link lags the motor by half the play
  EXPECT_NEAR(moveTo(9.9), 9.9, 1e-9);   // turning back within the play: the link stays
  EXPECT_NEAR(moveTo(9.7), 9.8, 1e-9);   // then follows, lagging the other way
  EXPECT_NEAR(rad2deg(sim->arm().state().q[0]), 9.7, 1e-9);  // the encoder is on the motor
}

TEST(Plant, ALaggingDriveFollowsTheMotorBySpeedTimesTheLag) {
  Rig rig;
  Plant p;
  p.arm.tracking_lag_s = 0.02;
  const Eigen::VectorXd home = rig.robot.arm.namedPose("home");
  auto sim = rig.make(p, World{}, &home);
  Eigen::VectorXd q = home;
  q[0] += deg2rad(40.0);
  sim->arm().commandJoints(q);
  sim->step(0.2);  // moving at the waist's top speed, long past the lag
  const double w = rig.robot.arm.maxSpeed()[0];
  // A first-order lag follows a ramp at speed * lag behind (the start's transient decayed to
  // e^-10 of it).
  EXPECT_NEAR(sim->arm().state().q[0] - sim->trueLinkAngles()[0], w * 0.02, 1e-4 * w * 0.02);
  sim->step(3.0);  // arrived and at rest: no lag left
  EXPECT_NEAR(sim->trueLinkAngles()[0], q[0], 1e-9);
}

TEST(Plant, AJointThatStopsFromFullSpeedRingsAtItsAmplitudeAndDecays) {
  Rig rig;
  Plant p;
  p.arm.ring_rad = deg2rad(0.1);
  p.arm.ring_hz = 6.0;
  p.arm.ring_decay_s = 0.08;
  const Eigen::VectorXd home = rig.robot.arm.namedPose("home");
  auto sim = rig.make(p, World{}, &home);
  Eigen::VectorXd q = home;
  q[0] += deg2rad(40.0);
  sim->arm().commandJoints(q);
  while (sim->arm().moving()) sim->step(0.005);
  EXPECT_NEAR(sim->trueLinkAngles()[0], q[0], 1e-9);  // the stop: the ring starts at rest
  double peak = 0.0;
  for (int i = 0; i < 40; ++i) {  // 0.2 s: over its first period
    sim->step(0.005);
    peak = std::max(peak, std::abs(sim->trueLinkAngles()[0] - q[0]));
  }
  // A e^(-t/T) sin(2 pi f t) peaks where tan(2 pi f t) = 2 pi f T: at 0.627 A for 6 Hz, 0.08 s
  // (sampled every 5 ms: within 0.5% of it).
  const double wT = 2.0 * kPi * 6.0 * 0.08, t_peak = std::atan(wT) / (2.0 * kPi * 6.0);
  const double expected = deg2rad(0.1) * std::exp(-t_peak / 0.08) * std::sin(std::atan(wT));
  EXPECT_NEAR(peak, expected, 0.01 * expected);
  EXPECT_NEAR(expected / deg2rad(0.1), 0.627, 0.001);
  sim->step(1.0);  // 12 decay times later
  EXPECT_LT(std::abs(sim->trueLinkAngles()[0] - q[0]), 1e-8);
  EXPECT_EQ(sim->arm().state().q[0], q[0]);  // the encoder is on the motor: it never rang
}

TEST(Plant, TheSuspensionTiltsTheArmTowardsItsReach) {
  Rig rig;
  Plant flat, soft;
  soft.base.tilt_rad_per_m = deg2rad(0.2);
  const Eigen::VectorXd q = rig.robot.arm.namedPose("navigate");
  auto a = rig.make(flat, World{}, &q);
  auto b = rig.make(soft, World{}, &q);
  const Eigen::Isometry3d X_BE = a->trueFlangeInBase();
  // The reach: the flange's horizontal distance from the first joint (KDL's chain, not the tilt).
  Eigen::Vector3d r =
      X_BE.translation() -
      rig.robot.arm.jointFrames(Eigen::VectorXd::Zero(q.size())).front().translation();
  r.z() = 0.0;
  const Eigen::Isometry3d d = b->trueFlangeInBase() * X_BE.inverse();
  const Eigen::AngleAxisd turn(d.linear());
  EXPECT_NEAR(turn.angle(), deg2rad(0.2) * r.norm(), 1e-9);
  EXPECT_NEAR(std::abs(turn.axis().dot(Eigen::Vector3d::UnitZ().cross(r.normalized()))), 1.0, 1e-9);
  // The flange goes down (the reach's side sinks): by about angle * reach.
  EXPECT_NEAR(b->trueFlangeInBase().translation().z() - X_BE.translation().z(),
              -deg2rad(0.2) * r.norm() * r.norm(), 2e-5);
  // The camera rides on it: turned by the same.
  EXPECT_NEAR(Eigen::AngleAxisd((b->X_WC() * a->X_WC().inverse()).linear()).angle(),
              deg2rad(0.2) * r.norm(), 1e-9);
}

TEST(Plant, TheCastersSwivelTheBaseAroundAfterAReversal) {
  Rig rig;
  Plant p;
  p.base.caster_swivel_rad = deg2rad(0.5);
  p.base.caster_swivel_m = 0.03;
  auto sim = rig.make(p);
  sim->base().command(0.1, 0.0);
  sim->step(2.0);
  EXPECT_EQ(sim->X_WB().yaw, 0.0);  // the first start is no reversal
  sim->base().command(-0.1, 0.0);
  sim->step(0.4);  // reversing: a few cm into the swivel's 3 cm
  const double mid = sim->X_WB().yaw;
  EXPECT_GT(mid, 0.0);
  EXPECT_LT(mid, deg2rad(0.5));
  sim->step(2.0);  // 20 cm back: swivelled round
  EXPECT_NEAR(sim->X_WB().yaw, deg2rad(0.5), 1e-9);
  EXPECT_EQ(sim->base().odometry().X_OB.yaw, 0.0);  // the encoders never saw it
}

TEST(Plant, EncodersReadMultiplesOfTheirResolution) {
  Rig rig;
  Plant p;
  p.arm.encoder_resolution_rad = deg2rad(0.01);
  auto sim = rig.make(p);
  // navigate: [0, 0, 20.790543, 0, 131.209457, 0] deg
  EXPECT_NEAR(rad2deg(sim->arm().state().q[2]), 20.79, 1e-9);
  EXPECT_NEAR(rad2deg(sim->arm().state().q[4]), 131.21, 1e-9);
}

TEST(Plant, ARightWheelLargerThanNominalCurvesAStraightRunAsUMBmarkMeasures) {
  Rig rig;
  Plant p;
  p.base.wheel_radius_error_right = 0.01;
  auto sim = rig.make(p);
  sim->base().command(0.3, 0.0);
  sim->step(10.0);
  const drivers::Odometry odo = sim->base().odometry();
  EXPECT_NEAR(odo.X_OB.yaw, 0.0, 1e-12);  // the encoders say straight
  // True turn rate 0.01 v / b: after the odometry's distance d, a heading of 0.01 d / b.
  const double b = rig.robot.base.wheel_separation_m;
  EXPECT_NEAR(sim->X_WB().yaw, 0.01 * odo.X_OB.x / b, 1e-9);
}

TEST(Plant, AWiderTrueWheelSeparationTurnsLessThanTheOdometrySays) {
  Rig rig;
  Plant p;
  p.base.wheel_separation_error = 0.02;
  auto sim = rig.make(p);
  sim->base().command(0.0, 0.4);
  sim->step(5.0);
  const double odo_yaw = sim->base().odometry().X_OB.yaw;
  ASSERT_GT(odo_yaw, 1.0);
  ASSERT_LT(odo_yaw, kPi);
  EXPECT_NEAR(sim->X_WB().yaw, odo_yaw / 1.02, 1e-9);
}

TEST(Plant, AWheelCommandedBelowTheDeadbandDoesNotTurn) {
  Rig rig;
  Plant p;
  p.base.deadband_mps = 0.005;
  auto sim = rig.make(p);
  sim->base().command(0.003, 0.0);
  sim->step(2.0);
  EXPECT_EQ(sim->X_WB().x, 0.0);
  EXPECT_EQ(sim->base().odometry().X_OB.x, 0.0);
  sim->base().command(0.0, 0.016);  // wheels at -/+ 0.004 m/s
  sim->step(2.0);
  EXPECT_EQ(sim->X_WB().yaw, 0.0);
  sim->base().command(0.01, 0.0);  // above it: moves 1 cm/s once up to speed
  sim->step(2.0);
  EXPECT_NEAR(sim->X_WB().x, 0.02, 1e-3);
}

/// Centroid of the mark-coloured pixels (red high, blue low).
cv::Point2d markCentroid(const cv::Mat& bgr) {
  cv::Mat mask;
  cv::inRange(bgr, cv::Scalar(0, 0, 150), cv::Scalar(90, 255, 255), mask);
  const cv::Moments m = cv::moments(mask, true);
  return {m.m10 / m.m00, m.m01 / m.m00};
}

/// A plain floor with one orange disc 1.5 m ahead and 0.35 m left, in the navigation view.
World oneDiscWorld() {
  World w;
  FloorMark mark;
  mark.shape = FloorMark::Shape::kRing;
  mark.X_WK = {1.5, 0.35, 0.0};
  mark.outer_radius_m = 0.10;
  mark.inner_radius_m = 0.0;
  w.marks.push_back(mark);
  w.floor.texture_amplitude = 0.0;
  return w;
}

TEST(Plant, TheLensIsNotTheCalibrationTheDriverReports) {
  Rig rig;
  const World w = oneDiscWorld();
  auto exact = rig.make(Plant{}, w);
  Plant p;
  p.camera.focal_error = 0.01;
  p.camera.principal_point_error_px = {2.0, -1.5};
  auto off = rig.make(p, w);
  // The driver reports the calibration, not the plant's lens.
  EXPECT_EQ(off->camera().intrinsics().fx, exact->camera().intrinsics().fx);
  EXPECT_EQ(off->camera().intrinsics().cx, exact->camera().intrinsics().cx);
  drivers::Frame a, b;
  ASSERT_TRUE(exact->camera().grab(a));
  ASSERT_TRUE(off->camera().grab(b));
  const CameraIntrinsics k = exact->camera().intrinsics();
  const cv::Point2d c0 = markCentroid(a.bgr), c1 = markCentroid(b.bgr);
  // u' = cx + dx + (1 + e)(u - cx): an affine map of the image, which keeps centroids.
  EXPECT_NEAR(c1.x, k.cx + 2.0 + 1.01 * (c0.x - k.cx), 0.15);
  EXPECT_NEAR(c1.y, k.cy - 1.5 + 1.01 * (c0.y - k.cy), 0.15);
  EXPECT_GT(std::hypot(c1.x - c0.x, c1.y - c0.y), 1.0);
}

TEST(Plant, AZoomLensDoesNotReturnToTheSameFocalLength) {
  Rig rig;
  const World w = oneDiscWorld();
  Plant p;
  p.camera.zoom_repeatability = 0.004;
  auto sim = rig.make(p, w);
  const CameraIntrinsics k = sim->camera().intrinsics();
  drivers::Frame a, b;
  ASSERT_TRUE(sim->camera().grab(a));
  sim->camera().setZoom(2.0);
  sim->camera().setZoom(1.0);
  ASSERT_TRUE(sim->camera().grab(b));
  const cv::Point2d c0 = markCentroid(a.bgr), c1 = markCentroid(b.bgr);
  const double ratio = (c1.x - k.cx) / (c0.x - k.cx);
  EXPECT_NE(ratio, 1.0);
  EXPECT_LE(std::abs(ratio - 1.0), 0.004 + 0.002);  // within the repeatability (and sampling)
}

TEST(Plant, TheTeachingHandPutsTheTrueFlangeWhereItIsAsked) {
  Rig rig;
  Plant p;
  p.arm.joint_zero_offset_rad = {0.002, -0.003, 0.0025, -0.001, 0.003, 0.002};
  p.arm.link_length_error_m = {0.0, 0.0005, -0.0004, 0.0003, 0.0, -0.0005};
  p.arm.sag_rad_per_m = deg2rad(0.05);
  auto sim = rig.make(p);
  const Eigen::Isometry3d X_BE = rig.robot.arm.forward(rig.robot.arm.namedPose("navigate"));
  ASSERT_TRUE(sim->placeFlange(X_BE));
  EXPECT_LT((sim->trueFlangeInBase().translation() - X_BE.translation()).norm(), 2e-4);
  EXPECT_LT(rad2deg(angleBetween(sim->trueFlangeInBase(), X_BE)), 0.02);
  // The encoders then read other angles than the nominal model's for that pose.
  EXPECT_GT((sim->arm().state().q - rig.robot.arm.namedPose("navigate")).norm(), 1e-3);
}

}  // namespace
}  // namespace mmh::sim
