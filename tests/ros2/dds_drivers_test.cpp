// The robot's drivers on a ROS 2 robot's topics (DdsRobot), against plain Cyclone DDS writers
// and readers standing in for the robot's ROS 2 drivers: messages written by hand with ROS 2's
// names and types, the values the drivers must give worked out by hand. And the loop's own
// topics (rt/map, rt/camera/*, rt/mmh/status) read back the same way.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <opencv2/core.hpp>

#include "dds_test_util.hpp"
#include "mmh/drivers/arm.hpp"
#include "mmh/ros2/dds_robot.hpp"
#include "mmh/ros2/publisher.hpp"
#include "ros2_msgs.h"

namespace mmh::ros2 {
namespace {

using test::DdsPeer;
using test::matched;
using test::takeOne;

CameraConfig camera() {
  CameraConfig c;
  c.wide.width = 4;
  c.wide.height = 2;
  c.wide.fx = c.wide.fy = 500.0;
  c.wide.cx = 2.0;
  c.wide.cy = 1.0;
  c.zoom_min = 1.0;
  c.zoom_max = 10.0;
  c.frame_rate_hz = 2.0;  // a grab waits three frame periods (1.5 s) for a frame
  return c;
}

drivers::ArmModel arm() {
  return drivers::loadRobotFile(std::string(MMH_CONFIG_DIR) + "/robot.yaml").arm;
}

DdsDriverOptions options(int domain) {
  DdsDriverOptions o;
  o.domain_id = domain;
  o.timeout_s = 2.0;
  o.joint_names = urdfJointNames();
  return o;
}

builtin_interfaces_msg_dds__Time_ at(int32_t sec, uint32_t ns) { return {sec, ns}; }
char* text(const char* s) { return const_cast<char*>(s); }

/// The ROS 2 robot's side, by hand: odometry and joint states, and a base that listens to
/// rt/cmd_vel (what DdsRobot::connect waits for).
struct Robot {
  DdsPeer peer;
  dds_entity_t odom, joints, cmd_vel;
  explicit Robot(int domain)
      : peer(domain),
        odom(peer.writer("rt/odom", &nav_msgs_msg_dds__Odometry__desc)),
        joints(peer.writer("rt/joint_states", &sensor_msgs_msg_dds__JointState__desc)),
        cmd_vel(peer.reader("rt/cmd_vel", &geometry_msgs_msg_dds__Twist__desc)) {}
  void writeOdom(double x, double y, double yaw, double v, double w,
                 builtin_interfaces_msg_dds__Time_ t) {
    nav_msgs_msg_dds__Odometry_ m{};
    m.header.stamp = t;
    m.header.frame_id = text("odom");
    m.child_frame_id = text("base_link");
    m.pose.pose.position = {x, y, 0.0};
    m.pose.pose.orientation = {0.0, 0.0, std::sin(0.5 * yaw), std::cos(0.5 * yaw)};
    m.twist.twist.linear = {v, 0.0, 0.0};
    m.twist.twist.angular = {0.0, 0.0, w};
    dds_write(odom, &m);
  }
  /// Joint states in another order than the chain's, with a joint that is not the arm's.
  void writeJoints(const double q[6], const double v[6], builtin_interfaces_msg_dds__Time_ t) {
    const char* names[7] = {"flange", "finger", "waist", "elbow", "shoulder", "wrist", "forearm"};
    const int chain[7] = {5, -1, 0, 2, 1, 4, 3};
    double pos[7], vel[7];
    for (int i = 0; i < 7; ++i) {
      pos[i] = chain[i] < 0 ? 0.04 : q[chain[i]];
      vel[i] = chain[i] < 0 ? 0.5 : v[chain[i]];
    }
    sensor_msgs_msg_dds__JointState_ m{};
    m.header.stamp = t;
    m.header.frame_id = text("");
    m.name._maximum = m.name._length = 7;
    m.name._buffer = const_cast<char**>(names);
    m.position._maximum = m.position._length = 7;
    m.position._buffer = pos;
    m.velocity._maximum = m.velocity._length = 7;
    m.velocity._buffer = vel;
    dds_write(joints, &m);
  }
};

TEST(DdsRobot, ConnectsToNothingWithinItsTimeoutAndSaysSo) {
  DdsDriverOptions o = options(test::ddsOnLoopback());
  o.timeout_s = 0.3;
  DdsRobot r(o, camera(), arm());
  EXPECT_FALSE(r.connect());
}

TEST(DdsRobot, ReadsOdometryAndJointStatesByNameAndCommandsTheBaseAndTheArm) {
  const int domain = test::ddsOnLoopback();
  Robot robot(domain);
  const dds_entity_t cmd_vel = robot.cmd_vel;
  const dds_entity_t cmds = robot.peer.reader("rt/forward_position_controller/commands",
                                              &std_msgs_msg_dds__Float64MultiArray__desc);
  const drivers::ArmModel model = arm();
  DdsRobot r(options(domain), camera(), model);
  ASSERT_TRUE(matched(robot.odom) && matched(robot.joints));
  const double q[6] = {0.1, -0.2, 0.3, -0.4, 0.5, -0.6}, still[6] = {0, 0, 0, 0, 0, 0};
  robot.writeOdom(1.5, -0.25, 0.7, 0.2, -0.1, at(3, 500000000));
  robot.writeJoints(q, still, at(3, 500000000));
  ASSERT_TRUE(r.connect());
  const drivers::Odometry o = r.base().odometry();
  EXPECT_DOUBLE_EQ(o.X_OB.x, 1.5);
  EXPECT_DOUBLE_EQ(o.X_OB.y, -0.25);
  EXPECT_NEAR(o.X_OB.yaw, 0.7, 1e-12);
  EXPECT_DOUBLE_EQ(o.v_mps, 0.2);
  EXPECT_DOUBLE_EQ(o.omega_radps, -0.1);
  EXPECT_DOUBLE_EQ(o.stamp_s, 3.5);
  const drivers::JointState js = r.arm().state();
  ASSERT_EQ(js.q.size(), 6);
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(js.q[i], q[i]) << "joint " << i;
  EXPECT_FALSE(r.arm().moving());  // every velocity zero, nothing commanded

  r.base().command(0.25, -0.5);
  geometry_msgs_msg_dds__Twist_ t{};
  ASSERT_TRUE(takeOne(cmd_vel, &t));
  EXPECT_DOUBLE_EQ(t.linear.x, 0.25);
  EXPECT_DOUBLE_EQ(t.angular.z, -0.5);

  // A command beyond the waist's upper limit goes out clamped to it; the arm is moving until a
  // joint state newer than the command says it stands.
  Eigen::VectorXd target = js.q;
  target[0] = model.upper()[0] + 1.0;
  r.arm().commandJoints(target);
  EXPECT_TRUE(r.arm().moving());
  std_msgs_msg_dds__Float64MultiArray_ c{};
  ASSERT_TRUE(takeOne(cmds, &c));
  ASSERT_EQ(c.data._length, 6u);
  EXPECT_DOUBLE_EQ(c.data._buffer[0], model.upper()[0]);
  EXPECT_DOUBLE_EQ(c.data._buffer[3], q[3]);
  const double moving_v[6] = {0.3, 0, 0, 0, 0, 0};
  robot.writeJoints(q, moving_v, at(3, 600000000));
  for (int i = 0; i < 200 && r.arm().state().stamp_s < 3.55; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(r.arm().moving());  // answered, but the waist still turns
  robot.writeJoints(q, still, at(3, 700000000));
  for (int i = 0; i < 200 && r.arm().state().stamp_s < 3.65; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_FALSE(r.arm().moving());
  EXPECT_THROW(r.arm().commandJoints(Eigen::VectorXd::Zero(5)), std::invalid_argument);
}

TEST(DdsRobot, GrabsFramesInTheirEncodingAndAtTheZoomTheirCameraInfoSays) {
  const int domain = test::ddsOnLoopback();
  Robot robot(domain);
  DdsPeer cam(domain);
  const dds_entity_t image = cam.writer("rt/camera/image_raw", &sensor_msgs_msg_dds__Image__desc);
  const dds_entity_t info =
      cam.writer("rt/camera/camera_info", &sensor_msgs_msg_dds__CameraInfo__desc);
  const dds_entity_t zoom = cam.reader("rt/camera/zoom", &std_msgs_msg_dds__Float64__desc);
  DdsRobot r(options(domain), camera(), arm());
  ASSERT_TRUE(matched(robot.odom) && matched(image) && matched(info));
  const double q[6] = {0, 0, 0, 0, 0, 0};
  robot.writeOdom(0, 0, 0, 0, 0, at(10, 0));
  robot.writeJoints(q, q, at(10, 0));
  ASSERT_TRUE(r.connect());

  r.camera().setZoom(2.0);
  std_msgs_msg_dds__Float64_ z{};
  ASSERT_TRUE(takeOne(zoom, &z));
  EXPECT_DOUBLE_EQ(z.data, 2.0);
  EXPECT_DOUBLE_EQ(r.camera().intrinsics().fx, 1000.0);  // the calibration at zoom 2
  r.camera().setZoom(50.0);
  EXPECT_DOUBLE_EQ(r.camera().zoom(), 10.0);  // clamped to the lens
  r.camera().setZoom(2.0);

  // A 4x2 rgb8 frame whose camera_info says fx 1500: zoom 3 (the lens did not reach 2).
  sensor_msgs_msg_dds__CameraInfo_ ci{};
  ci.header.stamp = at(10, 250000000);
  ci.header.frame_id = text("camera_optical");
  ci.width = 4;
  ci.height = 2;
  ci.distortion_model = text("plumb_bob");
  ci.k[0] = 1500.0;
  ci.k[4] = 1500.0;
  ci.k[8] = 1.0;
  dds_write(info, &ci);
  uint8_t px[24];
  for (int i = 0; i < 8; ++i) {
    px[3 * i] = static_cast<uint8_t>(10 * i);  // r
    px[3 * i + 1] = 100;                       // g
    px[3 * i + 2] = 200;                       // b
  }
  sensor_msgs_msg_dds__Image_ im{};
  im.header.stamp = at(10, 250000000);
  im.header.frame_id = text("camera_optical");
  im.height = 2;
  im.width = 4;
  im.encoding = text("rgb8");
  im.step = 12;
  im.data._maximum = im.data._length = 24;
  im.data._buffer = px;
  dds_write(image, &im);
  drivers::Frame f;
  ASSERT_TRUE(r.camera().grab(f));
  ASSERT_EQ(f.bgr.type(), CV_8UC3);
  ASSERT_EQ(f.bgr.cols, 4);
  ASSERT_EQ(f.bgr.rows, 2);
  const cv::Vec3b last = f.bgr.at<cv::Vec3b>(1, 3);  // pixel 7: r 70, g 100, b 200
  EXPECT_EQ(last[0], 200);
  EXPECT_EQ(last[1], 100);
  EXPECT_EQ(last[2], 70);
  EXPECT_DOUBLE_EQ(f.stamp_s, 10.25);
  EXPECT_DOUBLE_EQ(f.zoom, 3.0);
  // No newer frame: a grab waits three frame periods and says so.
  EXPECT_FALSE(r.camera().grab(f));
}

TEST(DdsRobot, TheGripperIsMovingUntilItsStateAnswersTheCommand) {
  const int domain = test::ddsOnLoopback();
  Robot robot(domain);
  DdsPeer hand(domain);
  const dds_entity_t state = hand.writer("rt/gripper/state", &mmh_msgs_msg_dds__GripperState__desc);
  const dds_entity_t cmd =
      hand.reader("rt/gripper/command", &mmh_msgs_msg_dds__GripperCommand__desc);
  DdsRobot r(options(domain), camera(), arm());
  ASSERT_TRUE(matched(robot.odom) && matched(state));
  const double q[6] = {0, 0, 0, 0, 0, 0};
  robot.writeOdom(0, 0, 0, 0, 0, at(5, 0));
  robot.writeJoints(q, q, at(5, 0));
  ASSERT_TRUE(r.connect());
  EXPECT_EQ(r.gripper().state(), drivers::GripperState::kOpen);
  r.gripper().close();
  mmh_msgs_msg_dds__GripperCommand_ c{};
  ASSERT_TRUE(takeOne(cmd, &c));
  EXPECT_TRUE(c.close);
  mmh_msgs_msg_dds__GripperState_ old{{at(4, 0), text("")}, text("open")};
  dds_write(state, &old);  // older than the command: still moving
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(r.gripper().state(), drivers::GripperState::kMoving);
  mmh_msgs_msg_dds__GripperState_ now{{at(5, 500000000), text("")}, text("holding")};
  dds_write(state, &now);
  for (int i = 0; i < 200 && r.gripper().state() != drivers::GripperState::kHolding; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(r.gripper().state(), drivers::GripperState::kHolding);
}

TEST(Ros2Publisher, TheMapGoesOutAsAnOccupancyGridWithItsRowsFromTheBottom) {
  const int domain = test::ddsOnLoopback();
  DdsPeer viewer(domain);
  const dds_entity_t map = viewer.reader("rt/map", &nav_msgs_msg_dds__OccupancyGrid__desc);
  PublisherTopics topics;
  topics.map_hz = 1.0;
  Ros2Publisher pub(domain, topics);
  // map_server's rows, top first: the top row (largest y) 100 -1 0, the bottom row 0 0 100.
  mapping::OccupancySlice s;
  s.resolution_m = 0.05;
  s.origin_x_m = -1.0;
  s.origin_y_m = 2.0;
  s.width = 3;
  s.height = 2;
  s.cells = {100, -1, 0, 0, 0, 100};
  ASSERT_TRUE(pub.publishMap(s, 7.0));
  EXPECT_FALSE(pub.publishMap(s, 7.5));  // at most once a second
  EXPECT_TRUE(pub.mapDue(8.0));
  nav_msgs_msg_dds__OccupancyGrid_ g{};
  ASSERT_TRUE(takeOne(map, &g));
  char type[128];
  dds_get_type_name(viewer.topic("rt/map", &nav_msgs_msg_dds__OccupancyGrid__desc), type,
                    sizeof type);
  EXPECT_STREQ(type, "nav_msgs::msg::dds_::OccupancyGrid_");
  EXPECT_STREQ(g.header.frame_id, "odom");
  EXPECT_EQ(g.header.stamp.sec, 7);
  EXPECT_FLOAT_EQ(g.info.resolution, 0.05f);
  EXPECT_EQ(g.info.width, 3u);
  EXPECT_EQ(g.info.height, 2u);
  EXPECT_DOUBLE_EQ(g.info.origin.position.x, -1.0);
  EXPECT_DOUBLE_EQ(g.info.origin.position.y, 2.0);
  ASSERT_EQ(g.data._length, 6u);
  const int8_t want[6] = {0, 0, 100, 100, -1, 0};  // OccupancyGrid: row 0 at the origin
  for (int i = 0; i < 6; ++i) EXPECT_EQ(g.data._buffer[i], want[i]) << "cell " << i;
}

TEST(Ros2Publisher, TheCameraGoesOutWithItsCalibrationAndTheStatusWithTheMarksInView) {
  const int domain = test::ddsOnLoopback();
  DdsPeer viewer(domain);
  // The camera topics use the sensor-data profile (best effort): a best-effort reader, as rviz's.
  const dds_entity_t image =
      viewer.reader("rt/camera/image_raw", &sensor_msgs_msg_dds__Image__desc, false);
  const dds_entity_t info =
      viewer.reader("rt/camera/camera_info", &sensor_msgs_msg_dds__CameraInfo__desc, false);
  const dds_entity_t status = viewer.reader("rt/mmh/status", &mmh_msgs_msg_dds__RobotStatus__desc);
  PublisherTopics topics;
  topics.camera_hz = 5.0;
  Ros2Publisher pub(domain, topics);
  CameraIntrinsics k = camera().wide;
  k.distortion = {0.1, -0.2, 0.001, 0.002, 0.03};
  cv::Mat bgr(2, 4, CV_8UC3, cv::Scalar(1, 2, 3));
  bgr.at<cv::Vec3b>(1, 3) = {40, 50, 60};
  // Matching takes a moment: publish until the reader has one (each 0.2 s of stamps apart).
  sensor_msgs_msg_dds__Image_ im{};
  sensor_msgs_msg_dds__CameraInfo_ ci{};
  bool got = false;
  for (int i = 0; i < 100 && !got; ++i) {
    ASSERT_TRUE(pub.publishCamera(bgr, k, 0.2 * i));
    EXPECT_FALSE(pub.publishCamera(bgr, k, 0.2 * i + 0.1));  // at most 5 a second
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    void* s[1] = {nullptr};
    dds_sample_info_t si[1];
    if (dds_take(image, s, si, 1, 1) > 0 && si[0].valid_data) {
      im = *static_cast<sensor_msgs_msg_dds__Image_*>(s[0]);
      got = true;
    }
  }
  ASSERT_TRUE(got);
  EXPECT_STREQ(im.encoding, "bgr8");
  EXPECT_EQ(im.width, 4u);
  EXPECT_EQ(im.height, 2u);
  EXPECT_EQ(im.step, 12u);
  ASSERT_EQ(im.data._length, 24u);
  EXPECT_EQ(im.data._buffer[21], 40);  // pixel (3, 1), blue first
  EXPECT_EQ(im.data._buffer[23], 60);
  EXPECT_STREQ(im.header.frame_id, "camera_optical");
  ASSERT_TRUE(takeOne(info, &ci));
  EXPECT_STREQ(ci.distortion_model, "plumb_bob");
  ASSERT_EQ(ci.d._length, 5u);
  EXPECT_DOUBLE_EQ(ci.d._buffer[1], -0.2);
  // K = [fx 0 cx; 0 fy cy; 0 0 1], P = [K | 0].
  EXPECT_DOUBLE_EQ(ci.k[0], 500.0);
  EXPECT_DOUBLE_EQ(ci.k[2], 2.0);
  EXPECT_DOUBLE_EQ(ci.k[5], 1.0);
  EXPECT_DOUBLE_EQ(ci.k[8], 1.0);
  EXPECT_DOUBLE_EQ(ci.p[6], 1.0);
  EXPECT_DOUBLE_EQ(ci.p[3], 0.0);

  StatusSnapshot st;
  st.stamp_s = 4.5;
  st.mode = "follow";
  st.step = "navigate station_a";
  st.step_index = 0;
  st.marks = {{"strip", {1.2, -0.1}, 0.05, 0.3}, {"ring", {2.0, 0.0}, 0.0, 0.17}};
  mmh_msgs_msg_dds__RobotStatus_ m{};
  got = false;
  for (int i = 0; i < 100 && !got; ++i) {
    pub.publishStatus(st);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    void* s[1] = {nullptr};
    dds_sample_info_t si[1];
    if (dds_take(status, s, si, 1, 1) > 0 && si[0].valid_data) {
      m = *static_cast<mmh_msgs_msg_dds__RobotStatus_*>(s[0]);
      got = true;
    }
  }
  ASSERT_TRUE(got);
  EXPECT_STREQ(m.mode, "follow");
  EXPECT_STREQ(m.step, "navigate station_a");
  EXPECT_FALSE(m.finished);
  ASSERT_EQ(m.marks._length, 2u);
  EXPECT_STREQ(m.marks._buffer[1].kind, "ring");
  EXPECT_DOUBLE_EQ(m.marks._buffer[0].x, 1.2);
  EXPECT_DOUBLE_EQ(m.marks._buffer[1].size, 0.17);
}

}  // namespace
}  // namespace mmh::ros2
