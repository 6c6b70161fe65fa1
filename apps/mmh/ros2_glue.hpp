#pragma once

#include "mmh/drivers/arm.hpp"
#include "mmh/mission/robot_loop.hpp"
#include "mmh/ros2/publisher.hpp"

namespace mmh::app {

/// One cycle of the robot loop on ROS 2 topics: the robot's state (when the publisher writes it:
/// odometry, tf with the camera from the nominal arm, joints, the command), the camera frame,
/// the map's slice and the loop's status (mode, step, marks in view), each at its rate.
void publishCycle(ros2::Ros2Publisher& pub, const mission::RobotLoop& loop,
                  const mission::CycleReport& report, const drivers::Odometry& odom,
                  const drivers::JointState& joints, const CameraIntrinsics& k,
                  const drivers::ArmModel& arm);

}  // namespace mmh::app
