// The robot's ROS 2 topics on DDS, read back by a plain Cyclone DDS reader: ROS 2's topic and
// type names on the wire (written here by hand from ROS 2's rosidl naming), and the content
// worked out by hand.
#include <dds/dds.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "mmh/ros2/publisher.hpp"
#include "ros2_msgs.h"

namespace mmh::ros2 {
namespace {

/// A domain of this process's own, so that parallel tests do not hear each other; DDS on the
/// loopback interface (a machine without multicast or a network passes too).
int testDomain() {
  setenv("CYCLONEDDS_URI",
         "<CycloneDDS><Domain><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
         "<AllowMulticast>false</AllowMulticast></General></Domain></CycloneDDS>",
         1);
  return 100 + static_cast<int>(getpid() % 100);
}

struct Reader {
  dds_entity_t participant, topic, reader;
  Reader(const char* name, const dds_topic_descriptor_t* type) {
    participant =
        dds_create_participant(static_cast<dds_domainid_t>(testDomain()), nullptr, nullptr);
    topic = dds_create_topic(participant, type, name, nullptr, nullptr);
    dds_qos_t* qos = dds_create_qos();
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 10);
    reader = dds_create_reader(participant, topic, qos, nullptr);
    dds_delete_qos(qos);
  }
  ~Reader() { dds_delete(participant); }
  /// The type name the topic carries on the wire.
  std::string typeName() const {
    char buf[256];
    dds_get_type_name(topic, buf, sizeof buf);
    return buf;
  }
  /// Takes one sample (waiting up to 10 s for the writer to match and write).
  template <typename T>
  bool take(T* out, Ros2Publisher& pub, const RobotSnapshot& s) {
    for (int i = 0; i < 200; ++i) {
      pub.publish(s);
      void* samples[1] = {nullptr};
      dds_sample_info_t info[1];
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      const int n = dds_take(reader, samples, info, 1, 1);
      if (n > 0 && info[0].valid_data) {
        *out = *static_cast<T*>(samples[0]);  // shallow: read before the loan is returned
        copy_ = samples[0];
        return true;
      }
      if (n > 0) dds_return_loan(reader, samples, n);
    }
    return false;
  }
  void* copy_ = nullptr;
};

RobotSnapshot snapshot() {
  RobotSnapshot s;
  s.stamp_s = 12.25;
  s.X_OB = {1.0, 2.0, 0.5};
  s.v_mps = 0.3;
  s.omega_radps = -0.1;
  s.cmd_v_mps = 0.35;
  s.cmd_omega_radps = -0.05;
  s.joint_names = urdfJointNames();
  s.q = Eigen::VectorXd::LinSpaced(6, 0.1, 0.6);
  s.X_BC = Eigen::Isometry3d::Identity();
  s.X_BC.translation() = Eigen::Vector3d(0.2, 0.0, 1.1);
  s.X_BC.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return s;
}

TEST(Ros2Publisher, OdomCarriesRos2sNamesAndThePoseAndTwist) {
  Ros2Publisher pub(testDomain());
  Reader r("rt/odom", &nav_msgs_msg_dds__Odometry__desc);
  EXPECT_EQ(r.typeName(), "nav_msgs::msg::dds_::Odometry_");
  nav_msgs_msg_dds__Odometry_ m{};
  ASSERT_TRUE(r.take(&m, pub, snapshot()));
  EXPECT_EQ(m.header.stamp.sec, 12);
  EXPECT_EQ(m.header.stamp.nanosec, 250000000u);
  EXPECT_STREQ(m.header.frame_id, "odom");
  EXPECT_STREQ(m.child_frame_id, "base_link");
  EXPECT_DOUBLE_EQ(m.pose.pose.position.x, 1.0);
  EXPECT_DOUBLE_EQ(m.pose.pose.position.y, 2.0);
  // A yaw of 0.5 rad about z: (0, 0, sin 0.25, cos 0.25).
  EXPECT_NEAR(m.pose.pose.orientation.z, std::sin(0.25), 1e-12);
  EXPECT_NEAR(m.pose.pose.orientation.w, std::cos(0.25), 1e-12);
  EXPECT_DOUBLE_EQ(m.twist.twist.linear.x, 0.3);
  EXPECT_DOUBLE_EQ(m.twist.twist.angular.z, -0.1);
}

TEST(Ros2Publisher, TfJointStatesAndCmdVelAsRos2HasThem) {
  Ros2Publisher pub(testDomain());
  Reader tf("rt/tf", &tf2_msgs_msg_dds__TFMessage__desc);
  Reader js("rt/joint_states", &sensor_msgs_msg_dds__JointState__desc);
  Reader cmd("rt/cmd_vel", &geometry_msgs_msg_dds__Twist__desc);
  EXPECT_EQ(tf.typeName(), "tf2_msgs::msg::dds_::TFMessage_");
  EXPECT_EQ(js.typeName(), "sensor_msgs::msg::dds_::JointState_");
  EXPECT_EQ(cmd.typeName(), "geometry_msgs::msg::dds_::Twist_");
  tf2_msgs_msg_dds__TFMessage_ t{};
  ASSERT_TRUE(tf.take(&t, pub, snapshot()));
  ASSERT_EQ(t.transforms._length, 2u);
  EXPECT_STREQ(t.transforms._buffer[0].header.frame_id, "odom");
  EXPECT_STREQ(t.transforms._buffer[0].child_frame_id, "base_link");
  EXPECT_STREQ(t.transforms._buffer[1].header.frame_id, "base_link");
  EXPECT_STREQ(t.transforms._buffer[1].child_frame_id, "camera_optical");
  EXPECT_DOUBLE_EQ(t.transforms._buffer[1].transform.translation.z, 1.1);
  // Half a turn about x: (1, 0, 0, 0) up to sign.
  EXPECT_NEAR(std::abs(t.transforms._buffer[1].transform.rotation.x), 1.0, 1e-12);
  sensor_msgs_msg_dds__JointState_ j{};
  ASSERT_TRUE(js.take(&j, pub, snapshot()));
  ASSERT_EQ(j.name._length, 6u);
  ASSERT_EQ(j.position._length, 6u);
  EXPECT_STREQ(j.name._buffer[0], "waist");
  EXPECT_STREQ(j.name._buffer[5], "flange");
  EXPECT_NEAR(j.position._buffer[5], 0.6, 1e-12);
  geometry_msgs_msg_dds__Twist_ c{};
  ASSERT_TRUE(cmd.take(&c, pub, snapshot()));
  EXPECT_DOUBLE_EQ(c.linear.x, 0.35);
  EXPECT_DOUBLE_EQ(c.angular.z, -0.05);
}

}  // namespace
}  // namespace mmh::ros2
