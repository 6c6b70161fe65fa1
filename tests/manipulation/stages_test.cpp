// The pick and place as stage sequences on hand-made inputs, without the robot loop: the arm
// moves exactly to what is commanded (the nominal kinematics of config/robot.yaml), the looks
// are OpenCV's projectPoints of a face from the commanded camera pose, the gripper reports what
// a test scripts. The stages must run in their order, the servo must end on the taught view, the
// catch and the lift must move the tool point along its own axis by their distances, and every
// failure must end the task with its cause.
#include "mmh/manipulation/stages.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/calib3d.hpp>

#include "mmh/common/config.hpp"
#include "mmh/common/geometry.hpp"
#include "mmh/perception/quadrangle.hpp"

namespace mmh::manipulation {
namespace {

Vector6 features(const std::array<Eigen::Vector2d, 4>& c, double hint) {
  std::array<cv::Point2d, 4> p;
  for (int k = 0; k < 4; ++k) p[k] = {c[k].x(), c[k].y()};
  const auto f = perception::quadrangleFeatures(p, hint);
  Vector6 v;
  v << f.xg_px, f.yg_px, f.size_px, f.ratio_along, f.ratio_across, f.angle_rad;
  return v;
}

struct Robot {
  drivers::ArmModel arm;
  drivers::GripperConfig gripper;
};

Robot robot() {
  const auto root = ConfigNode::loadFile(std::string(MMH_CONFIG_DIR) + "/robot.yaml");
  return {drivers::ArmModel::load(root.child("arm")),
          drivers::loadGripperConfig(root.child("gripper"))};
}

/// A 6 x 4 cm face 0.25 m in front of the camera of the target joints, facing it; its corners
/// as the camera of joints q sees them (pinhole, OpenCV).
struct Scene {
  Robot r = robot();
  double fx = 700, fy = 700, cx = 320, cy = 240;
  Eigen::VectorXd q_target, q_start;
  std::vector<Eigen::Vector3d> corners_B;

  Scene() {
    const Eigen::VectorXd q_nav = r.arm.namedPose("navigate");
    q_target = q_nav;
    const Eigen::Isometry3d X_BC = r.arm.cameraPose(q_target);
    for (const auto& [u, v] :
         {std::pair{-0.03, -0.02}, {0.03, -0.02}, {0.03, 0.02}, {-0.03, 0.02}}) {
      corners_B.push_back(X_BC * Eigen::Vector3d(u, v, 0.25));
    }
    // The start: the camera 1 cm and 2 deg off the target view.
    Eigen::Isometry3d d = Eigen::Isometry3d::Identity();
    d.translation() = Eigen::Vector3d(0.008, -0.006, 0.004);
    d.linear() =
        Eigen::AngleAxisd(0.035, Eigen::Vector3d(0.3, 0.5, 1.0).normalized()).toRotationMatrix();
    q_start = *r.arm.relativeMove(q_target, d);
  }
  Corners seen(const Eigen::VectorXd& q) const {
    const Eigen::Isometry3d X_CB = r.arm.cameraPose(q).inverse();
    std::vector<cv::Point3d> obj;
    for (const auto& p : corners_B) {
      const Eigen::Vector3d c = X_CB * p;
      obj.emplace_back(c.x(), c.y(), c.z());
    }
    std::vector<cv::Point2d> img;
    const cv::Matx33d K(fx, 0, cx, 0, fy, cy, 0, 0, 1);
    cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, cv::noArray(), img);
    Corners c;
    for (int k = 0; k < 4; ++k) c[k] = {img[k].x, img[k].y};
    return c;
  }
  ServoReference reference() const {
    ServoReference ref;
    ref.corners_px = seen(q_target);
    ref.features = features(ref.corners_px, 0.0);
    ref.depth_m = 0.25;
    ref.fx = fx;
    ref.fy = fy;
    ref.cx = cx;
    ref.cy = cy;
    return ref;
  }
};

/// Runs a task: the arm is where it was commanded and settled a cycle later, a look of the
/// commanded pose every cycle while the task wants one, the gripper moving for a cycle after a
/// request and then `closed_state`.
struct TaskRun {
  std::vector<std::string> stages;  ///< in the order they ran
  StageCommand last;
  Eigen::VectorXd q;
  std::vector<Eigen::VectorXd> q_after;  ///< the joints when each stage ended
  int looks_used = 0;
};

TaskRun run(ManipulationTask* task, const Scene& s, drivers::GripperState closed_state,
            bool face_in_view = true, int max_cycles = 2000) {
  TaskRun r;
  r.q = s.q_start;
  drivers::GripperState g = drivers::GripperState::kOpen;
  std::optional<drivers::GripperState> next;
  double t = 0.0;
  bool settled = false;
  for (int i = 0; i < max_cycles; ++i, t += 0.1) {
    StageInput in;
    in.t_s = t;
    in.arm_settled = settled;
    in.gripper = g;
    if (r.last.wants_looks && settled) {
      FaceLook look;
      look.stamp_s = t;
      if (face_in_view) {
        look.status = FaceLook::Status::kSeen;
        look.corners_px = s.seen(r.q);
      }
      in.look = look;
    }
    r.last = task->update(in);
    if (r.stages.empty() || r.stages.back() != r.last.stage) {
      if (!r.stages.empty()) r.q_after.push_back(r.q);
      r.stages.push_back(r.last.stage);
    }
    r.looks_used += r.last.servo_step.has_value();
    if (next) g = *next, next.reset();
    settled = !r.last.q;
    if (r.last.q) r.q = *r.last.q;
    if (r.last.gripper == GripperRequest::kClose)
      g = drivers::GripperState::kMoving, next = closed_state;
    if (r.last.gripper == GripperRequest::kOpen)
      g = drivers::GripperState::kMoving, next = drivers::GripperState::kOpen;
    if (r.last.status != TaskStatus::kRunning) break;
  }
  r.q_after.push_back(r.q);
  return r;
}

Eigen::Isometry3d toolPose(const Scene& s, const Eigen::VectorXd& q) {
  return s.r.arm.forward(q) * s.r.gripper.X_EG;
}

TEST(ManipulationTask, ThePickRunsItsStagesInOrderAndEndsOnTheTaughtViewOffsetAlongTheFingers) {
  const Scene s;
  const ServoReference ref = s.reference();
  ManipulationTask task("the pick", pickStages(s.q_start, 1.0, ref, 60, 0.10, 0.08), s.r.arm,
                        s.r.gripper.X_EG, &features, ServoOptions{}, s.q_start);
  const TaskRun r = run(&task, s, drivers::GripperState::kHolding);
  ASSERT_EQ(r.last.status, TaskStatus::kDone) << r.last.cause;
  const std::vector<std::string> order = {
      "open",    "to the top location", "servo onto the taught view", "the catch", "close",
      "the lift"};
  EXPECT_EQ(r.stages, order);
  EXPECT_GT(r.looks_used, 1);
  // The servo ended with the camera on the target view: the tool point there (independently:
  // the forward kinematics of the target joints), within a millimetre and a third of a degree.
  const Eigen::Isometry3d X_target = toolPose(s, s.q_target);
  const Eigen::Isometry3d X_servo = toolPose(s, r.q_after[2]);
  EXPECT_LT((X_servo.translation() - X_target.translation()).norm(), 1e-3);
  EXPECT_LT(Eigen::AngleAxisd(X_servo.linear().transpose() * X_target.linear()).angle(), 0.006);
  // The catch moved the tool point 10 cm along its own z, the lift 8 cm back, nothing else.
  const Eigen::Isometry3d X_catch = toolPose(s, r.q_after[3]);
  const Eigen::Vector3d catch_G = X_servo.inverse() * X_catch.translation();
  EXPECT_NEAR(catch_G.z(), 0.10, 1e-4);
  EXPECT_NEAR(catch_G.head<2>().norm(), 0.0, 1e-4);
  const Eigen::Vector3d lift_G = X_catch.inverse() * toolPose(s, r.q_after[5]).translation();
  EXPECT_NEAR(lift_G.z(), -0.08, 1e-4);
  EXPECT_NEAR(lift_G.head<2>().norm(), 0.0, 1e-4);
}

TEST(ManipulationTask, FingersClosedOnNothingFailTheTaskWithItsCause) {
  const Scene s;
  ManipulationTask task("the pick", pickStages(s.q_start, 1.0, s.reference(), 60, 0.10, 0.08),
                        s.r.arm, s.r.gripper.X_EG, &features, ServoOptions{}, s.q_start);
  const TaskRun r = run(&task, s, drivers::GripperState::kClosed);
  EXPECT_EQ(r.last.status, TaskStatus::kFailed);
  EXPECT_EQ(r.last.cause, "the fingers closed on nothing");
  EXPECT_EQ(r.last.failure, TaskFailure::kClosedOnNothing);
  EXPECT_EQ(r.stages.back(), "close");
}

/// The fixture check's stages run on hand-made looks: the first look's fill decides.
StageCommand checkWithFill(double fill) {
  const Scene s;
  ManipulationTask task("the place", checkFixtureStages(s.q_start, 1.0, 0.9), s.r.arm,
                        s.r.gripper.X_EG, &features, ServoOptions{}, s.q_start);
  StageInput in;
  StageCommand c = task.update(in);  // to the top location
  EXPECT_TRUE(c.q);
  in.arm_settled = true;
  in.t_s = 1.0;
  c = task.update(in);  // there: the check begins
  EXPECT_EQ(c.stage, "the fixture free");
  FaceLook look;
  look.status = FaceLook::Status::kSeen;
  look.stamp_s = 1.1;
  look.fill = fill;
  in.look = look;
  in.t_s = 1.2;
  c = task.update(in);
  EXPECT_TRUE(c.wants_looks);
  EXPECT_EQ(c.look_target, LookTarget::kFixture);
  return c;
}

TEST(ManipulationTask, AFixtureWithSomethingOnItFailsTheCheckAsOccupiedAndAFreeOnePasses) {
  const StageCommand occupied = checkWithFill(0.65);
  EXPECT_EQ(occupied.status, TaskStatus::kFailed);
  EXPECT_EQ(occupied.failure, TaskFailure::kOccupied);
  EXPECT_NE(occupied.cause.find("65% of its plate seen"), std::string::npos) << occupied.cause;
  EXPECT_EQ(checkWithFill(0.97).status, TaskStatus::kDone);
}

/// The camera check on looks projected by OpenCV: the check plate (the scene's face) seen by the
/// camera of the check's joints, its mount turned by knock_deg about its x axis after teaching.
StageCommand cameraCheck(double knock_deg, bool in_view = true) {
  const Scene s;
  ManipulationTask task("the pick", checkCameraStages(s.q_target, 1.0, s.seen(s.q_target), 2.5),
                        s.r.arm, s.r.gripper.X_EG, &features, ServoOptions{}, s.q_start);
  StageInput in;
  StageCommand c = task.update(in);  // to the deck's look
  EXPECT_TRUE(c.q);
  EXPECT_TRUE(c.q->isApprox(s.q_target));
  in.arm_settled = true;
  in.t_s = 1.0;
  c = task.update(in);  // there: the check begins
  EXPECT_EQ(c.stage, "the camera check");
  // The knocked camera: X_BC * R_x(knock); the plate's corners in it, projected.
  const Eigen::Isometry3d X_CB =
      (s.r.arm.cameraPose(s.q_target) *
       Eigen::AngleAxisd(knock_deg * kPi / 180.0, Eigen::Vector3d::UnitX()))
          .inverse();
  std::vector<cv::Point3d> obj;
  for (const auto& p : s.corners_B) {
    const Eigen::Vector3d q = X_CB * p;
    obj.emplace_back(q.x(), q.y(), q.z());
  }
  std::vector<cv::Point2d> img;
  cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0),
                    cv::Matx33d(s.fx, 0, s.cx, 0, s.fy, s.cy, 0, 0, 1), cv::noArray(), img);
  FaceLook look;
  look.status = in_view ? FaceLook::Status::kSeen : FaceLook::Status::kNotInView;
  // Seen in another corner order: the check matches them to the taught ones.
  for (int k = 0; k < 4; ++k) look.corners_px[(k + 1) % 4] = {img[k].x, img[k].y};
  for (int i = 0; i < 40; ++i) {
    look.stamp_s = in.t_s;
    in.look = look;
    in.t_s += 0.1;
    c = task.update(in);
    EXPECT_TRUE(c.wants_looks);
    EXPECT_EQ(c.look_target, LookTarget::kCheckPlate);
    if (c.status != TaskStatus::kRunning) break;
  }
  return c;
}

TEST(ManipulationTask, TheCameraCheckPassesTheTaughtViewAndRefusesAKnockedMount) {
  const StageCommand same = cameraCheck(0.0);
  EXPECT_EQ(same.status, TaskStatus::kDone);
  ASSERT_TRUE(same.camera_check_px);
  EXPECT_LT(*same.camera_check_px, 1e-9);
  // 0.1 deg: 700 px * tan(0.1 deg) = 1.22 px at the image centre, more off it; within 2.5.
  const StageCommand small = cameraCheck(0.1);
  EXPECT_EQ(small.status, TaskStatus::kDone);
  ASSERT_TRUE(small.camera_check_px);
  EXPECT_NEAR(*small.camera_check_px, 700.0 * std::tan(0.1 * kPi / 180.0), 0.15);
  // 0.3 deg: 3.67 px, beyond it.
  const StageCommand knocked = cameraCheck(0.3);
  EXPECT_EQ(knocked.status, TaskStatus::kFailed);
  EXPECT_EQ(knocked.failure, TaskFailure::kCameraMoved);
  ASSERT_TRUE(knocked.camera_check_px);
  EXPECT_NEAR(*knocked.camera_check_px, 700.0 * std::tan(0.3 * kPi / 180.0), 0.4);
  EXPECT_NE(knocked.cause.find("the camera has moved on its mount"), std::string::npos)
      << knocked.cause;
}

TEST(ManipulationTask, TheCameraCheckFailsWhenThePlateIsNotInViewForItsTimeout) {
  const StageCommand c = cameraCheck(0.0, false);
  EXPECT_EQ(c.status, TaskStatus::kFailed);
  EXPECT_EQ(c.failure, TaskFailure::kCameraMoved);
  EXPECT_NE(c.cause.find("not in view"), std::string::npos) << c.cause;
}

TEST(ManipulationTask, AFaceOutOfViewFailsTheServoAfterItsTimeout) {
  const Scene s;
  ManipulationTask task("the pick", pickStages(s.q_start, 1.0, s.reference(), 60, 0.10, 0.08),
                        s.r.arm, s.r.gripper.X_EG, &features, ServoOptions{}, s.q_start);
  const TaskRun r = run(&task, s, drivers::GripperState::kHolding, false);
  EXPECT_EQ(r.last.status, TaskStatus::kFailed);
  EXPECT_EQ(r.last.cause, "the workpiece's face is not in view");
  EXPECT_EQ(r.last.failure, TaskFailure::kNotInView);
  EXPECT_EQ(r.looks_used, 0);
}

TEST(ManipulationTask, AServoThatRunsOutOfLooksFails) {
  const Scene s;
  ManipulationTask task("the pick", pickStages(s.q_start, 1.0, s.reference(), 2, 0.10, 0.08),
                        s.r.arm, s.r.gripper.X_EG, &features, ServoOptions{}, s.q_start);
  const TaskRun r = run(&task, s, drivers::GripperState::kHolding);
  EXPECT_EQ(r.last.status, TaskStatus::kFailed);
  EXPECT_EQ(r.last.cause, "the servo did not converge in 2 looks");
  EXPECT_EQ(r.last.failure, TaskFailure::kNotConverged);
  EXPECT_EQ(r.looks_used, 2);
}

TEST(ManipulationTask, ThePlaceLowersOpensAndRetreatsAlongTheFingers) {
  const Scene s;
  ManipulationTask task("the place", placeStages(s.q_start, 1.0, s.reference(), 60, 0.12, 0.10),
                        s.r.arm, s.r.gripper.X_EG, &features, ServoOptions{}, s.q_start);
  const TaskRun r = run(&task, s, drivers::GripperState::kHolding);
  ASSERT_EQ(r.last.status, TaskStatus::kDone) << r.last.cause;
  const std::vector<std::string> order = {"to the top location", "servo onto the taught place view",
                                          "the lowering", "open", "the retreat"};
  EXPECT_EQ(r.stages, order);
  const Eigen::Isometry3d X_servo = toolPose(s, r.q_after[1]);
  const Eigen::Isometry3d X_low = toolPose(s, r.q_after[2]);
  EXPECT_NEAR((X_servo.inverse() * X_low.translation()).z(), 0.12, 1e-4);
  const Eigen::Isometry3d X_back = toolPose(s, r.q_after[4]);
  EXPECT_NEAR((X_low.inverse() * X_back.translation()).z(), -0.10, 1e-4);
}

// The pick-up from the robot's own deck: the workpiece can only lie where it was set down, so a
// face seen far from the deck's taught view is not it (fallen off, seen on the floor beside the
// base): workpiece missing, never a servo onto it. The same face near the view is picked up.
TEST(ManipulationTask, TheDeckPickUpRefusesAFaceFarFromTheDecksTaughtView) {
  const Scene s;
  ManipulationTask near("from the deck",
                        unstowStages(s.q_start, 1.0, s.reference(), 60, 0.10, 0.08, 0.5), s.r.arm,
                        s.r.gripper.X_EG, &features, ServoOptions{}, s.q_start);
  const TaskRun ok = run(&near, s, drivers::GripperState::kHolding);
  EXPECT_EQ(ok.last.status, TaskStatus::kDone) << ok.last.cause;
  // The start's face is 43 px from the taught view (its size 137 px: half of it is 68 px); a
  // taught view 120 px to the right of the face puts it beyond.
  ServoReference far = s.reference();
  for (auto& c : far.corners_px) c.x() += 120.0;
  far.features = features(far.corners_px, 0.0);
  ManipulationTask task("from the deck", unstowStages(s.q_start, 1.0, far, 60, 0.10, 0.08, 0.5),
                        s.r.arm, s.r.gripper.X_EG, &features, ServoOptions{}, s.q_start);
  const TaskRun r = run(&task, s, drivers::GripperState::kHolding);
  EXPECT_EQ(r.last.status, TaskStatus::kFailed);
  EXPECT_EQ(r.last.failure, TaskFailure::kWorkpieceMissing);
  EXPECT_NE(r.last.cause.find("the workpiece's face on the deck is not in view"), std::string::npos)
      << r.last.cause;
  EXPECT_EQ(r.looks_used, 0);  // no servo step towards it
}

}  // namespace
}  // namespace mmh::manipulation
