#pragma once

#include <functional>
#include <string>
#include <vector>

#include "scenario.hpp"

namespace mmh::app {

/// One control cycle of a run, for the CSV log and the plots.
struct Sample {
  double t_s = 0.0;
  Pose2 X_WB_true, X_WB_est;
  double v_mps = 0.0, omega_radps = 0.0;
  navigation::NavMode mode = navigation::NavMode::kSearch;
  bool has_reference = false;
  double d_m = 0.0, theta_err_rad = 0.0;  ///< as the controller estimated them (eq. 5)
  bool has_truth = false;
  double d_true_m = 0.0;  ///< the same lateral error from ground truth: true pose, true mark
  int marks_in_view = 0;
};

struct MissionResult {
  bool success = false;
  std::string outcome;  ///< "arrived", "lost", "timeout", "collision"
  int collisions = 0;
  std::vector<std::string> collided_with;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  int frames = 0;
  int marks_seen = 0;                ///< distinct marks remembered (strips and the ring)
  double rms_lateral_error_m = 0.0;  ///< ground truth, after the first mark was acquired
  double max_lateral_error_m = 0.0;
  double settled_rms_lateral_error_m = 0.0;  ///< the same after the first 2 m of travel
  Pose2 final_pose;
  double stop_distance_m = 0.0;        ///< true distance, front edge to the goal ring centre
  double stop_error_m = 0.0;           ///< stop_distance_m minus the designated distance
  double stop_lateral_offset_m = 0.0;  ///< goal ring centre's offset from the robot's x axis
  double min_clearance_m = 0.0;
  std::vector<Sample> samples;
};

struct MissionOptions {
  /// Called after every control cycle (progress display).
  std::function<void(const Sample&, const MissionResult&)> on_cycle;
  /// Every N-th frame is handed to on_frame (0: never).
  int frame_every = 0;
  std::function<void(int, const cv::Mat&)> on_frame;
};

/// Runs the scenario's mission in the simulator: camera -> landmarks -> path following -> base.
MissionResult runMission(const Scenario& scenario, const MissionOptions& options = {});

}  // namespace mmh::app
