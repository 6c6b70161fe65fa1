// Closed-loop pick: docked at the station, the workpiece tilted 6 deg, the camera's true mount
// 2 cm and 5 deg off the nominal one; judged by the simulator's ground truth of the grasp.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/calib3d.hpp>

#include "mmh/mission/robot_config.hpp"
#include "mmh/mission/robot_loop.hpp"
#include "mmh/mission/task_file.hpp"
#include "mmh/perception/quadrangle.hpp"
#include "mmh/scenario/campaign.hpp"
#include "mmh/scenario/run.hpp"
#include "mmh/scenario/scenario.hpp"
#include "mmh/sim/simulator.hpp"

namespace mmh::sim {
namespace {

std::string scenarioPath(const std::string& name) {
  return std::string(MMH_CONFIG_DIR) + "/scenarios/" + name + ".yaml";
}

/// The README's pick table (config/plant.yaml's plant, the teaching's placing error included):
/// every servo's campaign max is 1.10-1.27 mm and 0.43-0.44 deg; held here at no more than twice
/// that (the position by the task's 2 mm tolerance, which is tighter).
constexpr double kPickPositionM = 0.002;
constexpr double kPickAngleDeg = 0.85;

void expectGrasped(const RunResult& r, int max_iterations) {
  EXPECT_TRUE(r.success) << r.outcome << ": " << r.grasp.failure;
  EXPECT_EQ(r.outcome, "grasped");
  EXPECT_EQ(r.collisions, 0);
  EXPECT_TRUE(r.grasp.success);
  EXPECT_TRUE(r.grasp.converged);
  EXPECT_LE(r.grasp.iterations, max_iterations);
  // The tool point against the true grasp pose: within twice the README's campaign max.
  EXPECT_LT(r.grasp.position_error_m, kPickPositionM);
  EXPECT_LT(r.grasp.angle_error_deg, kPickAngleDeg);
  EXPECT_TRUE(r.robot_success);  // the robot's verdict agrees with the grade
  EXPECT_GT(r.grasp.lifted_m, 0.05);
  // The camera check before it passed: within twice the README's 0.53 px (the seeds looked at
  // there: 0.44-0.53 px; the check refuses beyond 2.5).
  ASSERT_TRUE(r.grasp.camera_check_px);
  EXPECT_LT(*r.grasp.camera_check_px, 1.06);
}

TEST(PickScenario, TheFuzzyServoGraspsTheTiltedWorkpieceWithAWrongHandEyePose) {
  const Scenario sc = loadScenario(scenarioPath("pick_workpiece"));
  // The scenario's mount error is the issue's: 2 cm and 5 deg.
  EXPECT_NEAR(sc.sim.hand_eye_error.translation().norm(), 0.02, 1e-3);
  EXPECT_NEAR(Eigen::AngleAxisd(sc.sim.hand_eye_error.linear()).angle() * 180.0 / 3.14159265, 5.0,
              0.2);
  const RunResult r = runScenario(sc);
  expectGrasped(r, 60);
  EXPECT_GT(r.grasp.approach_iterations, 0);
  EXPECT_GT(r.grasp.surround_iterations, 0);
  RecordProperty("iterations", r.grasp.iterations);
  RecordProperty("position_error_mm", std::to_string(1e3 * r.grasp.position_error_m));
  RecordProperty("angle_error_deg", std::to_string(r.grasp.angle_error_deg));
}

TEST(PickScenario, OnADrawnSeedAndWithBothBaselines) {
  // A campaign seed: docking error, mount error in a drawn direction, light and noise drawn.
  expectGrasped(runScenario(varied(loadScenario(scenarioPath("pick_workpiece")), 3)), 60);
  const RunResult fixed = runScenario(loadScenario(scenarioPath("pick_workpiece_fuzzy_fixed")));
  const RunResult ibvs = runScenario(loadScenario(scenarioPath("pick_workpiece_ibvs")));
  expectGrasped(fixed, 60);
  expectGrasped(ibvs, 60);
  EXPECT_EQ(fixed.grasp.method, "fuzzy_fixed");
  EXPECT_EQ(ibvs.grasp.method, "ibvs");
  EXPECT_EQ(fixed.collisions + ibvs.collisions, 0);
  RecordProperty("fuzzy_fixed_iterations", fixed.grasp.iterations);
  RecordProperty("ibvs_iterations", ibvs.grasp.iterations);
}

TEST(PickScenario, TheTaughtViewIsTheFaceSeenFromTheTargetLocationAndRoundTripsThroughItsFile) {
  const Scenario sc = loadScenario(scenarioPath("pick_workpiece"));
  const manipulation::ServoReference r = teachReference(sc);
  // The face 6 x 4 cm at 0.23 m nominal (the true mount moves it): about 0.06 * fx / 0.23 px long.
  const double length_px = std::hypot(r.corners_px[1].x() - r.corners_px[0].x(),
                                      r.corners_px[1].y() - r.corners_px[0].y());
  const double other_px = std::hypot(r.corners_px[2].x() - r.corners_px[1].x(),
                                     r.corners_px[2].y() - r.corners_px[1].y());
  const double expected_long = 0.06 * r.fx / 0.23, expected_short = 0.04 * r.fx / 0.23;
  EXPECT_NEAR(std::max(length_px, other_px), expected_long, 0.15 * expected_long);
  EXPECT_NEAR(std::min(length_px, other_px), expected_short, 0.15 * expected_short);
  EXPECT_NEAR(r.depth_m, 0.23, 1e-9);  // 0.20 + 0.10 - 0.02 - 0.05 of the robot and pick files
  const std::string path =
      (std::filesystem::temp_directory_path() / "mmh_pick_reference.yaml").string();
  std::ofstream(path) << mission::referenceYaml(r);
  const manipulation::ServoReference back = mission::loadReference(path);
  for (int k = 0; k < 4; ++k) EXPECT_LT((back.corners_px[k] - r.corners_px[k]).norm(), 1e-3);
  EXPECT_LT((back.features - r.features).norm(), 1e-3);
  EXPECT_NEAR(back.depth_m, r.depth_m, 1e-6);
  // The dither it was taught with (in the manipulation file's range) goes with it.
  EXPECT_GE(r.dither_roll_rad, sc.robot.pick.dither_roll_min_rad - 1e-9);
  EXPECT_LE(r.dither_roll_rad, sc.robot.pick.dither_roll_max_rad + 1e-9);
  EXPECT_NEAR(back.dither_roll_rad, r.dither_roll_rad, 1e-6);
  // A view taught before the dither (no such key) is looked at once, unturned.
  std::string text = mission::referenceYaml(r);
  text = text.substr(0, text.find("dither_roll_deg"));
  std::ofstream(path) << text;
  EXPECT_EQ(mission::loadReference(path).dither_roll_rad, 0.0);
}

TEST(PickScenario, TheCheckViewIsThePlateSeenFromTheDecksLookAndRoundTripsThroughItsFile) {
  const Scenario sc = loadScenario(scenarioPath("pick_workpiece"));
  const auto r = teachCheckView(sc);
  ASSERT_TRUE(r);
  // Independent truth: the plate's top corners (carry.check_plate on the deck, 2 mm thick)
  // through the true camera at the deck's look (the plant's arm, mount and lens), by OpenCV.
  const mission::RobotConfig& robot = sc.robot;
  const auto deck = mission::deckPoses(robot);
  ASSERT_TRUE(deck);
  Simulator sim(sc.world, robot.base, robot.arm, robot.camera, sc.sim, sc.X_WB0, deck->q_look);
  sim.camera().setZoom(robot.pick.top_zoom);
  sim.step(0.2);
  const Eigen::Isometry3d X_CW = sim.X_WC().inverse();
  const auto& plate = *robot.carry.check_plate;
  std::vector<cv::Point3d> obj;
  for (const auto& [sx, sy] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
    const Eigen::Vector2d p_B =
        plate.xy_B_m + 0.5 * Eigen::Vector2d(sx * plate.size_m.x(), sy * plate.size_m.y());
    const Eigen::Vector3d p_W =
        sc.X_WB0.to3d() * Eigen::Vector3d(p_B.x(), p_B.y(), robot.carry.p_B_deck_slot.z() + 0.002);
    const Eigen::Vector3d p_C = X_CW * p_W;
    obj.emplace_back(p_C.x(), p_C.y(), p_C.z());
  }
  const CameraIntrinsics k =
      trueCamera(robot.camera, sc.sim.plant.camera).atZoom(robot.pick.top_zoom);
  std::vector<cv::Point2d> img;
  cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0),
                    cv::Matx33d(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1),
                    std::vector<double>(k.distortion.begin(), k.distortion.end()), img);
  manipulation::Corners truth;
  for (int i = 0; i < 4; ++i) truth[i] = {img[i].x, img[i].y};
  for (int i = 0; i < 4; ++i) {  // each true corner's nearest taught one
    double d = 1e9;
    for (int j = 0; j < 4; ++j) d = std::min(d, (r->corners_px[j] - truth[i]).norm());
    EXPECT_LT(d, 0.6) << i;
  }
  const std::string path =
      (std::filesystem::temp_directory_path() / "mmh_check_view.yaml").string();
  std::ofstream(path) << mission::referenceYaml(*r);
  const manipulation::ServoReference back = mission::loadReference(path);
  for (int i = 0; i < 4; ++i) EXPECT_LT((back.corners_px[i] - r->corners_px[i]).norm(), 1e-3);
}

TEST(PickScenario, TheTeachingPersonsPlacingErrorIsDrawnAtItsSizeAndMovesTheTaughtView) {
  Scenario sc = loadScenario(scenarioPath("pick_workpiece"));
  TeachingTruth truth;
  const manipulation::ServoReference placed = teachReference(sc, &truth);
  EXPECT_NEAR(truth.position_error_m, sc.teaching.placing_error_m, 1e-12);
  EXPECT_NEAR(truth.angle_error_deg, sc.teaching.placing_error_deg, 1e-12);
  sc.teaching.placing_error_m = 0.0;
  sc.teaching.placing_error_deg = 0.0;
  TeachingTruth exact;
  const manipulation::ServoReference ideal = teachReference(sc, &exact);
  EXPECT_EQ(exact.position_error_m, 0.0);
  // 0.5 mm and 0.2 deg at 0.23 m: the face's centroid moves by up to about
  // fx (0.0005 + 0.23 * 0.0035) / 0.23 px, several tenths of a pixel at least in one feature.
  EXPECT_GT((placed.features - ideal.features).cwiseAbs().maxCoeff(), 0.05);
}

TEST(PickScenario, ACameraKnockedAfterTeachingIsRefusedBeforeThePickNotGraspedOffTheGrasp) {
  // The camera turned 0.5 deg about its x axis on the mount after teaching (the review's case:
  // without the check the pick ended 2.07 mm / 0.52 deg off and reported success).
  Scenario sc = loadScenario(scenarioPath("pick_workpiece"));
  CameraKnock knock;
  knock.error = makePose(Eigen::Vector3d::Zero(), deg2rad(0.5), 0.0, 0.0);
  sc.sim.camera_knock = knock;
  const RunResult r = runScenario(sc);
  EXPECT_EQ(r.outcome, "camera_moved");
  EXPECT_FALSE(r.success);
  EXPECT_FALSE(r.robot_success);
  EXPECT_FALSE(r.grasp.attempted);  // no servo step, no close
  ASSERT_TRUE(r.grasp.camera_check_px);
  // 0.5 deg at the deck's look (fx 719 px at the wide end): about 6 px; at least 2.5.
  EXPECT_GT(*r.grasp.camera_check_px, 4.0);
  EXPECT_NE(r.grasp.failure.find("the camera has moved on its mount"), std::string::npos)
      << r.grasp.failure;
  // The same knock with no check plate: the servo converges on the moved camera and the fingers
  // close off the true grasp, by more than half the task's 2 mm.
  sc.robot.carry.check_plate.reset();
  sc.sim.deck_plate.reset();
  const RunResult unchecked = runScenario(sc);
  EXPECT_EQ(unchecked.outcome, "grasped");
  EXPECT_GT(unchecked.grasp.position_error_m, 0.001);
  EXPECT_FALSE(unchecked.grasp.camera_check_px);
}

TEST(PickScenario, AFaceOutOfViewAtTheTopLocationIsGraspFailedWithItsCause) {
  Scenario sc = loadScenario(scenarioPath("pick_workpiece"));
  const manipulation::ServoReference r = teachReference(sc);
  sc.reference = r;
  sc.world.workpieces.front().X_WP.translation().x() += 0.5;  // not where the site says
  const RunResult res = runScenario(sc);
  EXPECT_EQ(res.outcome, "grasp_failed");
  EXPECT_FALSE(res.grasp.success);
  EXPECT_NE(res.grasp.failure.find("not in view"), std::string::npos) << res.grasp.failure;
}

/// The face's corners as a pick's look sees them with the end-effector at X_WE (true mount):
/// `frames` frames per view, the views turned -/+ roll about the nominal optical axis (one
/// unturned view for roll 0), turned back and averaged.
manipulation::Corners lookAt(const Scenario& sc, const Eigen::Isometry3d& X_WE, double roll,
                             int frames, const manipulation::ServoReference& k) {
  const mission::RobotConfig& robot = sc.robot;
  const auto q = robot.arm.inverse(sc.X_WB0.to3d().inverse() * X_WE, *mission::pickTopPose(robot));
  EXPECT_TRUE(q);
  const std::vector<double> rolls =
      roll > 0 ? std::vector<double>{-roll, roll} : std::vector<double>{0.0};
  manipulation::Corners sum;
  for (auto& c : sum) c.setZero();
  std::optional<manipulation::Corners> first;
  int n = 0;
  for (const double rho : rolls) {
    const auto qr =
        robot.arm.relativeMove(*q, manipulation::endEffectorDisplacement(
                                       manipulation::rollAboutOpticalAxis(rho), robot.arm.X_EC()));
    EXPECT_TRUE(qr);
    Simulator sim(sc.world, robot.base, robot.arm, robot.camera, sc.sim, sc.X_WB0, *qr);
    sim.camera().setZoom(robot.pick.top_zoom);
    sim.step(0.2);
    perception::QuadrangleDetector det({robot.pick.face_band, 3, 300});
    for (int i = 0; i < frames; ++i) {
      drivers::Frame f;
      while (!sim.camera().grab(f))
        sim.step(0.05);  // a camera with latency: the first arrives late
      sim.step(0.05);
      const auto quad = det.detect(f.bgr);
      EXPECT_TRUE(quad);
      if (!quad) return sum;
      manipulation::Corners c;
      for (int j = 0; j < 4; ++j) c[j] = {quad->corners[j].x, quad->corners[j].y};
      c = manipulation::unrollCorners(c, rho, k);
      if (first) {
        c = manipulation::inOrderOf(*first, c);
      } else {
        first = c;
      }
      for (int j = 0; j < 4; ++j) sum[j] += c[j];
      ++n;
    }
  }
  for (auto& c : sum) c /= n;
  return sum;
}

TEST(PickLooks, ADitheredLookMeasuresTheTiltWhereTheFacesSidesRunAlongThePixelGrid) {
  // Campaign seed 12: the face's long axis within 0.2 deg of the image's vertical at the target.
  // The plant as config/plant.yaml has it (not drawn): the principle is the renderer's, not the
  // arm's.
  Scenario sc0 = loadScenario(scenarioPath("pick_workpiece"));
  sc0.variations.plant_joint_zero_deg = sc0.variations.plant_link_length_m = 0.0;
  sc0.variations.plant_focal = sc0.variations.plant_principal_point_px = 0.0;
  const Scenario sc = varied(sc0, 12);
  const mission::RobotConfig& robot = sc.robot;
  const manipulation::ServoReference ref = teachReference(sc);
  ASSERT_LT(std::abs(std::remainder(ref.features[5], 0.5 * kPi)), deg2rad(0.5));
  const Workpiece& wp = sc.world.workpieces.front();
  Eigen::Isometry3d back = Eigen::Isometry3d::Identity();
  back.translation() = Eigen::Vector3d(0, 0, -robot.pick.target_offset_m);
  const Eigen::Isometry3d X_WE = wp.X_WGrasp() * back * robot.gripper.X_EG.inverse();
  const Eigen::Isometry3d X_EC = robot.arm.X_EC() * sc.sim.hand_eye_error;  // the true mount
  const Eigen::Isometry3d X_WC = X_WE * X_EC;
  const Eigen::Vector3d p_C_face = X_WC.inverse() * wp.X_WGrasp().translation();
  // The camera tilted about its x and y axes (through the face) in 0.25 deg steps over +-1 deg:
  // the truth is a smooth curve of each ratio, so a parabola's residual is the measuring error.
  // Both ways of looking use four frames.
  const auto worstResidual = [](const std::vector<double>& a, const std::vector<double>& y) {
    // Least squares y = c0 + c1 a + c2 a^2 through the normal equations.
    Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < a.size(); ++i) {
      const Eigen::Vector3d row(1.0, a[i], a[i] * a[i]);
      N += row * row.transpose();
      b += row * y[i];
    }
    const Eigen::Vector3d c = N.ldlt().solve(b);
    double worst = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      worst = std::max(worst, std::abs(y[i] - (c[0] + c[1] * a[i] + c[2] * a[i] * a[i])));
    }
    return worst;
  };
  double worst_plain = 0.0, worst_dithered = 0.0;
  for (int axis = 0; axis < 2; ++axis) {
    std::vector<double> a;
    std::array<std::vector<double>, 2> plain, dithered;
    for (int i = -4; i <= 4; ++i) {
      const double t = deg2rad(0.25 * i);
      Eigen::Isometry3d d = Eigen::Isometry3d::Identity();
      d.linear() = Eigen::AngleAxisd(t, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
      d.translation() = p_C_face - d.linear() * p_C_face;
      const Eigen::Isometry3d X_WE_t = X_WC * d * X_EC.inverse();
      a.push_back(t);
      const auto fp = mission::servoFeatures(lookAt(sc, X_WE_t, 0.0, 4, ref), ref.features[5]);
      const auto fd =
          mission::servoFeatures(lookAt(sc, X_WE_t, ref.dither_roll_rad, 2, ref), ref.features[5]);
      for (int r = 0; r < 2; ++r) {
        plain[r].push_back(fp[3 + r]);
        dithered[r].push_back(fd[3 + r]);
      }
    }
    for (int r = 0; r < 2; ++r) {
      worst_plain = std::max(worst_plain, worstResidual(a, plain[r]));
      worst_dithered = std::max(worst_dithered, worstResidual(a, dithered[r]));
    }
  }
  RecordProperty("worst_residual_plain", std::to_string(worst_plain));
  RecordProperty("worst_residual_dithered", std::to_string(worst_dithered));
  std::printf("worst ratio residual: unturned %.5f, dithered %.5f\n", worst_plain, worst_dithered);
  // A ratio moves by about 0.2 per radian of tilt: dithered, both follow the tilt to within
  // 0.0006 (0.15 deg); unturned, the sides' half-pixel steps throw them about several times that.
  EXPECT_LT(worst_dithered, 0.0006);
  EXPECT_GT(worst_plain, 3.0 * worst_dithered);
}

TEST(PickScenario, TheDefaultMissionFollowsTheMarksDocksAndPicks) {
  // The whole mission (scripts/demo.sh): path following through the turn, the approach, the
  // docking, then the pick from the docked base, each judged by the simulator's ground truth.
  const RunResult r = runScenario(loadScenario(scenarioPath("mission_turn90_pick")));
  expectGrasped(r, 60);
  EXPECT_TRUE(r.dock.attempted);
  EXPECT_TRUE(r.dock.success) << r.dock.failure;
  EXPECT_LT(std::abs(r.dock.longitudinal_error_m), 0.005);
  EXPECT_LT(std::abs(r.dock.lateral_error_m), 0.010);
  EXPECT_LT(std::abs(r.dock.yaw_error_deg), 0.3);  // twice the README's mission max, 0.156
  EXPECT_LT(r.grasp.angle_error_deg, 0.7);         // twice its 0.36 deg
  RecordProperty("sim_time_s", std::to_string(r.sim_time_s));
}

/// The default mission's bounds with a camera effect added: grasped, docked within 5 mm along,
/// 10 mm across and 0.3 deg, the grasp within 0.7 deg.
void expectDefaultMissionBounds(const RunResult& r) {
  expectGrasped(r, 60);
  EXPECT_TRUE(r.dock.success) << r.dock.failure;
  EXPECT_LT(std::abs(r.dock.longitudinal_error_m), 0.005);
  EXPECT_LT(std::abs(r.dock.lateral_error_m), 0.010);
  EXPECT_LT(std::abs(r.dock.yaw_error_deg), 0.3);
  EXPECT_LT(r.grasp.angle_error_deg, 0.7);
}

TEST(PickScenario, WithTwoFramesOfCameraLatencyTheDefaultMissionHoldsTheSameTolerances) {
  // The shipped plant's frames arrive one frame period (33 ms) after their exposure; here two
  // (67 ms, a camera behind a USB hub or a network link): the loop places what each
  // frame shows by the odometry and joints at its stamp, docks on sightings exposed at rest and
  // looks only at frames exposed after the arm's settle time; the teaching takes frames exposed
  // after each move. The same bounds as without latency.
  Scenario sc = loadScenario(scenarioPath("mission_turn90_pick"));
  sc.sim.plant.camera.latency_frames = 2;
  const RunResult r = runScenario(sc);
  expectDefaultMissionBounds(r);
  RecordProperty("grasp_angle_error_deg", std::to_string(r.grasp.angle_error_deg));
}

TEST(PickScenario, WithASlowerRollingShutterTheDefaultMissionHoldsTheSameTolerances) {
  // The shipped plant reads its rows out over 30 ms (a VGA CMOS sensor's read-out); here over
  // 45 ms, the frame stamped at its middle row: while the base drives and the gaze turns the
  // camera the marks are skewed across the rows; docking and the pick look at rest. The same
  // bounds as a global shutter's.
  Scenario sc = loadScenario(scenarioPath("mission_turn90_pick"));
  sc.sim.plant.camera.rolling_shutter_s = 0.045;
  const RunResult r = runScenario(sc);
  expectDefaultMissionBounds(r);
  EXPECT_LT(r.scores.max_lateral_error_m, 0.043);
  RecordProperty("max_lateral_error_mm", std::to_string(1e3 * r.scores.max_lateral_error_m));
  RecordProperty("grasp_error_mm", std::to_string(1e3 * r.grasp.position_error_m));
}

TEST(PickScenario, OnADrawnSeedWhoseFaceLinesUpWithThePixelGridTheGraspIsWithinHalfADegree) {
  const RunResult r = runScenario(varied(loadScenario(scenarioPath("pick_workpiece")), 12));
  expectGrasped(r, 60);
  EXPECT_LT(r.grasp.angle_error_deg, 0.5);  // the aim; undithered this seed ended 1.6 off
  RecordProperty("angle_error_deg", std::to_string(r.grasp.angle_error_deg));
}

}  // namespace
}  // namespace mmh::sim
