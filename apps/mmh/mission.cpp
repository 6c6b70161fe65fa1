#include "mission.hpp"

#include <chrono>
#include <cmath>
#include <optional>

namespace mmh::app {

namespace {

using drivers::sim::FloorMark;

/// Ground-truth lateral error: the true strip mark nearest to the controller's active ray, and the
/// true robot pose.
bool trueLateralError(const drivers::sim::World& world, const Pose2& X_WO,
                      const navigation::PathRay& ray, const Pose2& X_WB, double* d) {
  const Eigen::Vector2d p_WK_est = X_WO.apply(ray.p_OK);
  const FloorMark* best = nullptr;
  double best_dist = 0.35;
  for (const FloorMark& m : world.marks) {
    if (m.shape != FloorMark::Shape::kStrip) continue;
    const double dist = (Eigen::Vector2d(m.X_WK.x, m.X_WK.y) - p_WK_est).norm();
    if (dist < best_dist) {
      best_dist = dist;
      best = &m;
    }
  }
  if (!best) return false;
  double theta = best->X_WK.yaw;
  if (std::abs(wrapAngle(theta - (X_WO.yaw + ray.theta_O_rad))) > 0.5 * kPi) theta += kPi;
  const Eigen::Vector2d L(std::cos(theta), std::sin(theta));
  const Eigen::Vector2d r(X_WB.x - best->X_WK.x, X_WB.y - best->X_WK.y);
  *d = L.x() * r.y() - L.y() * r.x();
  return true;
}

}  // namespace

MissionResult runMission(const Scenario& sc, const MissionOptions& options) {
  const auto wall0 = std::chrono::steady_clock::now();
  const SystemConfig& sys = sc.system;
  const Eigen::VectorXd q0 = sys.arm.namedPose(sc.arm_pose);
  drivers::sim::Simulator sim(sc.world, sys.base, sys.arm, sys.camera, sc.sim, sc.X_WB0, q0);
  drivers::Camera& camera = sim.camera();
  drivers::MobileBase& base = sim.base();
  drivers::Manipulator& arm = sim.arm();
  perception::LandmarkDetector detector(sys.landmarks);
  navigation::PathFollower follower(sys.path);

  MissionResult res;
  res.min_clearance_m = sim.clearance();
  const double dt = 1.0 / sys.camera.frame_rate_hz;
  drivers::Frame frame;
  std::optional<perception::GroundProjector> projector;
  Eigen::VectorXd projector_q;
  double projector_zoom = 0.0;
  double sum_sq = 0.0, sum_sq_settled = 0.0;
  int n_err = 0, n_settled = 0;
  double travelled_after_acq = 0.0;
  Pose2 last_true = sim.X_WB();
  res.outcome = "timeout";
  while (sim.time() < sc.max_time_s) {
    camera.grab(frame);
    ++res.frames;
    if (options.frame_every > 0 && options.on_frame && res.frames % options.frame_every == 0) {
      options.on_frame(res.frames, frame.bgr);
    }
    // The camera pose from the arm's nominal kinematics (the controllers never see the truth),
    // recomputed only when the joints or the zoom changed.
    const Eigen::VectorXd q = arm.joints();
    if (!projector || q != projector_q || frame.zoom != projector_zoom) {
      projector.emplace(camera.intrinsics(), arm.model().cameraPose(q), sys.projection);
      projector_q = q;
      projector_zoom = frame.zoom;
    }
    const auto landmarks = detector.detect(frame.bgr, *projector);
    std::vector<navigation::MarkObservation> obs;
    for (const auto& lm : landmarks) {
      navigation::MarkObservation o;
      o.type = lm.type == perception::LandmarkType::kRing
                   ? navigation::MarkObservation::Type::kRing
                   : navigation::MarkObservation::Type::kStrip;
      o.p_BK = lm.p_BK;
      o.orientation_B_rad = lm.orientation_B_rad;
      obs.push_back(o);
    }
    const drivers::Odometry odom = base.odometry();
    const navigation::NavCommand cmd = follower.update(odom.X_OB, obs);
    base.command(cmd.v_mps, cmd.omega_radps);

    Sample s;
    s.t_s = sim.time();
    s.X_WB_true = sim.X_WB();
    s.X_WB_est = sim.X_WO() * odom.X_OB;
    s.v_mps = cmd.v_mps;
    s.omega_radps = cmd.omega_radps;
    s.mode = cmd.mode;
    s.has_reference = cmd.has_reference;
    s.d_m = cmd.d_m;
    s.theta_err_rad = cmd.theta_err_rad;
    s.marks_in_view = static_cast<int>(landmarks.size());
    if (const auto* ray = follower.activeRay()) {
      s.has_truth = trueLateralError(sim.world(), sim.X_WO(), *ray, s.X_WB_true, &s.d_true_m);
    }
    if (follower.acquired()) {
      travelled_after_acq += std::hypot(s.X_WB_true.x - last_true.x, s.X_WB_true.y - last_true.y);
    }
    last_true = s.X_WB_true;
    if (s.has_truth) {
      sum_sq += s.d_true_m * s.d_true_m;
      ++n_err;
      res.max_lateral_error_m = std::max(res.max_lateral_error_m, std::abs(s.d_true_m));
      if (travelled_after_acq > 2.0) {
        sum_sq_settled += s.d_true_m * s.d_true_m;
        ++n_settled;
      }
    }
    res.samples.push_back(s);
    if (options.on_cycle) options.on_cycle(s, res);

    if (cmd.mode == navigation::NavMode::kArrived) {
      res.outcome = "arrived";
      break;
    }
    if (cmd.mode == navigation::NavMode::kLost) {
      res.outcome = "lost";
      break;
    }
    sim.step(dt);
    res.collisions = sim.collisionCount();
    if (res.frames % 10 == 0) res.min_clearance_m = std::min(res.min_clearance_m, sim.clearance());
  }
  // Let the base come to rest before measuring where it stopped.
  base.command(0.0, 0.0);
  sim.step(0.5);
  res.collisions = sim.collisionCount();
  res.collided_with = sim.collidedWith();
  res.sim_time_s = sim.time();
  res.final_pose = sim.X_WB();
  res.marks_seen = static_cast<int>(follower.rays().size()) + (follower.ringO() ? 1 : 0);
  res.rms_lateral_error_m = n_err ? std::sqrt(sum_sq / n_err) : 0.0;
  res.settled_rms_lateral_error_m = n_settled ? std::sqrt(sum_sq_settled / n_settled) : 0.0;
  const FloorMark* ring = sc.world.findMark(sc.goal_ring);
  const Eigen::Vector2d p_BR = res.final_pose.inverse().apply({ring->X_WK.x, ring->X_WK.y});
  res.stop_distance_m = p_BR.x() - sys.base.frontEdgeX();
  res.stop_error_m = res.stop_distance_m - sys.path.stop_distance_m;
  res.stop_lateral_offset_m = p_BR.y();
  if (res.collisions > 0) res.outcome = "collision";
  res.success = res.outcome == "arrived";
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace mmh::app
