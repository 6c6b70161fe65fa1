#include "ros2_glue.hpp"

#include "mmh/mission/executor.hpp"
#include "mmh/mission/plan.hpp"

namespace mmh::app {

void publishCycle(ros2::Ros2Publisher& pub, const mission::RobotLoop& loop,
                  const mission::CycleReport& report, const drivers::Odometry& odom,
                  const drivers::JointState& joints, const CameraIntrinsics& k,
                  const drivers::ArmModel& arm) {
  ros2::RobotSnapshot snap;
  snap.stamp_s = odom.stamp_s;
  snap.X_OB = odom.X_OB;
  snap.v_mps = odom.v_mps;
  snap.omega_radps = odom.omega_radps;
  snap.cmd_v_mps = report.v_mps;
  snap.cmd_omega_radps = report.omega_radps;
  snap.joint_names = ros2::urdfJointNames();
  snap.q = joints.q;
  if (joints.q.size() == arm.dof()) snap.X_BC = arm.cameraPose(joints.q);
  pub.publish(snap);
  if (report.frame_ok) pub.publishCamera(loop.lastFrame().bgr, k, loop.lastFrame().stamp_s);
  if (pub.mapDue(odom.stamp_s)) pub.publishMap(loop.map().slice(), odom.stamp_s);
  ros2::StatusSnapshot st;
  st.stamp_s = odom.stamp_s;
  st.mode = mission::toString(loop.mode());
  const mission::Step& step = loop.step();
  st.step = std::string(mission::toString(step.kind)) + " " + step.station;
  st.step_index = static_cast<unsigned>(loop.stepIndex());
  st.finished = loop.finished();
  if (st.finished) st.outcome = mission::toString(mission::outcomeOf(loop.mode()));
  for (const perception::Landmark& l : loop.lastLandmarks()) {
    const bool ring = l.type == perception::LandmarkType::kRing;
    st.marks.push_back({ring ? "ring" : "strip", l.p_BK, ring ? 0.0 : l.orientation_B_rad,
                        ring ? l.outer_radius_m : l.length_m});
  }
  pub.publishStatus(st);
}

}  // namespace mmh::app
