// The robot loop's docking step: the docking controller on this cycle's marks (robot_loop.hpp).
#include <cmath>

#include "mmh/mission/robot_loop.hpp"

namespace mmh::mission {

void RobotLoop::perceiveDockingMark(const perception::GroundProjector& projector) {
  report_.frame_trusted = true;
  dock_mark_ = dock_detector_.measure(frame_.bgr, projector);
  dock_mark_fresh_ = dock_mark_.found;
  dock_mark_stamp_s_ = frame_.stamp_s;
  dock_mark_zoom_ = frame_.zoom;
  report_.dock_mark_seen = dock_mark_.found;
  if (dock_mark_.found) {
    dock_frame_ = frame_.bgr.clone();
  } else if (dock_mark_.touches_border && dock_still_ &&
             std::abs(frame_.zoom - look_down_zoom_) <= 1e-9 * look_down_zoom_) {
    // Part of the mark outside the view of the base at rest (not one passing by while it backs
    // up) in a frame taken at the zoom asked for (a camera delivers late: not one taken before
    // the last step took effect): zoom out a step (applies from the next frame).
    look_down_zoom_ = std::max(config_.camera.zoom_min, 0.8 * look_down_zoom_);
    camera_.setZoom(look_down_zoom_);
  }
}

std::optional<Pose2> RobotLoop::positioningDockPose(const Pose2& X_OB) const {
  // The positioning mark in this frame: the goal's ring freshly seen, and the station's axis:
  // the chord from the positioning strip (ring_ahead_m behind the ring on its centreline, its
  // axis along the chord) to the ring once the strip is remembered (else the curve's direction
  // at its end); marks the path lays on past the ring (a station beside a path that goes on)
  // bend the curve there.
  std::optional<Pose2> X_OD;
  for (const auto& lm : landmarks_) {
    if (lm.type != perception::LandmarkType::kRing || lm.p_BK.x() <= 0.0) continue;
    const navigation::Station* s = config_.site.identify(lm.outer_radius_m);
    if (!s || s->name != step().station) continue;
    const Eigen::Vector2d p_OK = X_OB.apply(lm.p_BK);
    double yaw = tracker_.curve().at(tracker_.curve().lastKnotS()).theta_rad;
    const double ahead = config_.site.docking.ring_ahead_m;
    // The positioning strip: ring_ahead_m from the ring, its axis along the chord to it; one the
    // path follows or one beside it, not followed (a path that leads in off the station's axis).
    double best = 0.15;
    for (const auto* rays : {&tracker_.rays(), &tracker_.ignored()}) {
      for (const navigation::PathRay& r : *rays) {
        const Eigen::Vector2d chord = p_OK - r.p_OK;
        const double off = std::abs(chord.norm() - ahead);
        const double across = std::abs(std::sin(std::atan2(chord.y(), chord.x()) - r.theta_O_rad));
        if (off >= best || across > std::sin(deg2rad(10.0))) continue;
        best = off;
        yaw = std::atan2(chord.y(), chord.x());
      }
    }
    const Eigen::Vector2d p_OD = p_OK - ahead * Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
    X_OD = Pose2{p_OD.x(), p_OD.y(), yaw};
  }
  return X_OD;
}

void RobotLoop::requestArm(navigation::ArmRequest request) {
  arm_request_ = request;
  arm_request_sent_ = true;
  switch (request) {
    case navigation::ArmRequest::kDrive:
      arm_.commandJoints(q_drive_);
      camera_.setZoom(config_.camera.zoom_min);
      break;
    case navigation::ArmRequest::kLookDown:
      arm_.commandJoints(look_down_->q);
      camera_.setZoom(look_down_zoom_);
      break;
    case navigation::ArmRequest::kLookDownReversed:
      arm_.commandJoints(look_down_->q_reversed);
      camera_.setZoom(look_down_zoom_);
      break;
  }
}

void RobotLoop::dock(const drivers::Odometry& odom) {
  const double t = odom.stamp_s;
  navigation::DockInput in;
  in.t_s = t;
  in.X_OB = odom.X_OB;
  in.base_still = std::abs(odom.v_mps) < 1e-4 && std::abs(odom.omega_radps) < 1e-4;
  dock_still_ = in.base_still && !arm_.moving();
  in.arm_ready = arm_request_sent_ && !arm_.moving();
  in.p_B_nadir = look_down_->X_BC.translation().head<2>();
  if (docking_->stage() == navigation::DockStage::kCheck && arm_request_sent_ &&
      arm_request_ == navigation::ArmRequest::kDrive && !tracker_.curve().empty()) {
    in.X_OD_check = positioningDockPose(X_OB_frame_);  // the marks' frame's pose
  }
  if (dock_mark_fresh_) {
    in.mark = navigation::MarkSighting{dock_mark_.p_BD, dock_mark_.yaw_B_rad, dock_mark_stamp_s_,
                                       dock_mark_zoom_};
    dock_mark_fresh_ = false;
  }
  const std::size_t events = docking_->events().size();
  const navigation::DockCommand cmd = docking_->update(in);
  if (cmd.arm != arm_request_ || !arm_request_sent_) requestArm(cmd.arm);
  report_.v_mps = cmd.v_mps;
  report_.omega_radps = cmd.omega_radps;
  const navigation::DockStage st = docking_->stage();
  report_.dock_stage = navigation::toString(st);
  if (docking_->events().size() == events) return;
  const std::string& cause = docking_->events().back().cause;
  switch (st) {
    case navigation::DockStage::kDocked:
      return finishStep(t, cause);
    case navigation::DockStage::kFailed:
      return supervisor_.request(Mode::kDockFailed, t, cause);
    case navigation::DockStage::kCheck:
    case navigation::DockStage::kBackUp:
    case navigation::DockStage::kReapproach:
      return supervisor_.request(
          arm_request_ == navigation::ArmRequest::kDrive ? Mode::kPosition : Mode::kDock, t, cause);
    default:
      return supervisor_.request(Mode::kDock, t, cause);
  }
}

}  // namespace mmh::mission
