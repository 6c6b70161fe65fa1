// The option structs' inline defaults are the values the shipped config files hold, so a user who
// builds options in code gets the same robot as one who loads config/.
#include <gtest/gtest.h>

#include <cmath>

#include "mmh/common/geometry.hpp"
#include "mmh/mission/robot_config.hpp"

namespace mmh::mission {
namespace {

RobotConfig shipped() {
  const std::string d = std::string(MMH_CONFIG_DIR) + "/";
  RobotFiles f{d + "robot.yaml",      d + "camera.yaml",      d + "perception.yaml",
               d + "navigation.yaml", d + "site.yaml",        d + "mission.yaml",
               d + "mapping.yaml",    d + "manipulation.yaml"};
  return loadRobotConfig(f);
}

TEST(ConfigDefaults, NavigationStructsMatchNavigationYaml) {
  const RobotConfig c = shipped();
  const navigation::SteeringOptions d, &y = c.navigation.tracking.steering;
  EXPECT_DOUBLE_EQ(y.d_max_m, d.d_max_m);
  EXPECT_DOUBLE_EQ(y.steer_max_rad, d.steer_max_rad);
  EXPECT_DOUBLE_EQ(y.steer_gamma, d.steer_gamma);
  EXPECT_DOUBLE_EQ(y.v_max_mps, d.v_max_mps);
  EXPECT_DOUBLE_EQ(y.v_min_mps, d.v_min_mps);
  EXPECT_DOUBLE_EQ(y.speed_gamma, d.speed_gamma);
  EXPECT_DOUBLE_EQ(y.turn_gain_per_s, d.turn_gain_per_s);
  EXPECT_DOUBLE_EQ(y.omega_max_radps, d.omega_max_radps);
  const navigation::PathTrackerOptions t, &yt = c.navigation.tracking;
  EXPECT_DOUBLE_EQ(yt.merge_radius_m, t.merge_radius_m);
  EXPECT_DOUBLE_EQ(yt.switch_lead_m, t.switch_lead_m);
  EXPECT_DOUBLE_EQ(yt.search_speed_mps, t.search_speed_mps);
  EXPECT_DOUBLE_EQ(yt.lost_distance_m, t.lost_distance_m);
  const navigation::StationApproachOptions a, &ya = c.navigation.approach;
  EXPECT_DOUBLE_EQ(ya.stop_distance_m, a.stop_distance_m);
  EXPECT_DOUBLE_EQ(ya.front_edge_x_m, a.front_edge_x_m);
  EXPECT_DOUBLE_EQ(ya.decel_mps2, a.decel_mps2);
  EXPECT_DOUBLE_EQ(ya.creep_speed_mps, a.creep_speed_mps);
  EXPECT_DOUBLE_EQ(ya.ring_merge_radius_m, a.ring_merge_radius_m);
  EXPECT_EQ(ya.min_sightings, a.min_sightings);
  EXPECT_DOUBLE_EQ(c.site.ring_code_tolerance_m, navigation::Site{}.ring_code_tolerance_m);
}

TEST(ConfigDefaults, DockingStructsMatchNavigationAndSiteYaml) {
  const RobotConfig c = shipped();
  const navigation::DockingOptions d, &y = c.navigation.docking;
  EXPECT_DOUBLE_EQ(y.settle_s, d.settle_s);
  EXPECT_EQ(y.frames, d.frames);
  EXPECT_DOUBLE_EQ(y.lateral_check_tolerance_m, d.lateral_check_tolerance_m);
  EXPECT_DOUBLE_EQ(y.lateral_tolerance_m, d.lateral_tolerance_m);
  EXPECT_EQ(y.max_retries, d.max_retries);
  EXPECT_DOUBLE_EQ(y.back_up_m, d.back_up_m);
  EXPECT_DOUBLE_EQ(y.approach_speed_mps, d.approach_speed_mps);
  EXPECT_DOUBLE_EQ(y.decel_mps2, d.decel_mps2);
  EXPECT_DOUBLE_EQ(y.look_down_height_m, d.look_down_height_m);
  EXPECT_DOUBLE_EQ(y.look_down_zoom, d.look_down_zoom);
  EXPECT_DOUBLE_EQ(y.calibration_move_m, d.calibration_move_m);
  EXPECT_NEAR(y.yaw_tolerance_rad, d.yaw_tolerance_rad, 1e-15);
  EXPECT_DOUBLE_EQ(y.longitudinal_tolerance_m, d.longitudinal_tolerance_m);
  EXPECT_NEAR(y.turn_rate_max_radps, d.turn_rate_max_radps, 1e-15);
  EXPECT_NEAR(y.turn_accel_radps2, d.turn_accel_radps2, 1e-15);
  EXPECT_DOUBLE_EQ(y.align_speed_mps, d.align_speed_mps);
  EXPECT_DOUBLE_EQ(y.min_speed_mps, d.min_speed_mps);
  EXPECT_NEAR(y.min_turn_rate_radps, d.min_turn_rate_radps, 1e-15);
  EXPECT_DOUBLE_EQ(y.stall_s, d.stall_s);
  EXPECT_DOUBLE_EQ(y.align_accel_mps2, d.align_accel_mps2);
  EXPECT_EQ(y.max_alignments, d.max_alignments);
  EXPECT_DOUBLE_EQ(y.mark_timeout_s, d.mark_timeout_s);
  const navigation::DockingLayout l, &yl = c.site.docking;
  EXPECT_DOUBLE_EQ(yl.ring_ahead_m, l.ring_ahead_m);
  EXPECT_TRUE(yl.p_BD.isApprox(l.p_BD));
  EXPECT_DOUBLE_EQ(yl.mark_length_m, l.mark_length_m);
  EXPECT_DOUBLE_EQ(yl.mark_width_m, l.mark_width_m);
  // The stop behind the positioning mark is the docking location.
  EXPECT_NEAR(yl.ring_ahead_m,
              c.navigation.approach.front_edge_x_m + c.navigation.approach.stop_distance_m, 1e-9);
}

TEST(ConfigDefaults, TheLookDownPoseIsSolvedByKdlWithinTheLimits) {
  // The camera 1.40 m above the docking mark's designated spot, looking straight down with image
  // x along x_B; and the same turned half a turn about the optical axis.
  const RobotConfig c = shipped();
  const auto p = lookDownPoses(c);
  ASSERT_TRUE(p);
  for (const Eigen::VectorXd* q : {&p->q, &p->q_reversed}) {
    for (int i = 0; i < c.arm.dof(); ++i) {
      EXPECT_GE((*q)[i], c.arm.lower()[i] - 1e-9);
      EXPECT_LE((*q)[i], c.arm.upper()[i] + 1e-9);
    }
    const Eigen::Isometry3d X_BC = c.arm.cameraPose(*q);
    EXPECT_NEAR(X_BC.translation().x(), c.site.docking.p_BD.x(), 1e-4);
    EXPECT_NEAR(X_BC.translation().y(), c.site.docking.p_BD.y(), 1e-4);
    EXPECT_NEAR(X_BC.translation().z(), 1.40, 1e-4);
    EXPECT_NEAR(X_BC.linear().col(2).z(), -1.0, 1e-8);  // straight down
  }
  EXPECT_NEAR(c.arm.cameraPose(p->q).linear().col(0).x(), 1.0, 1e-8);
  EXPECT_NEAR(c.arm.cameraPose(p->q_reversed).linear().col(0).x(), -1.0, 1e-8);
}

TEST(ConfigDefaults, PerceptionStructsMatchPerceptionYaml) {
  const RobotConfig c = shipped();
  const perception::LandmarkOptions d, &y = c.perception.landmarks;
  EXPECT_DOUBLE_EQ(y.band.hue_min_deg, d.band.hue_min_deg);
  EXPECT_DOUBLE_EQ(y.band.hue_max_deg, d.band.hue_max_deg);
  EXPECT_DOUBLE_EQ(y.band.sat_min, d.band.sat_min);
  EXPECT_DOUBLE_EQ(y.band.int_min, d.band.int_min);
  EXPECT_DOUBLE_EQ(y.band.int_max, d.band.int_max);
  EXPECT_EQ(y.weighted_average, d.weighted_average);
  EXPECT_EQ(y.morph_kernel_px, d.morph_kernel_px);
  EXPECT_EQ(y.blobs.min_area_px, d.blobs.min_area_px);
  EXPECT_EQ(y.blobs.min_hole_area_px, d.blobs.min_hole_area_px);
  EXPECT_DOUBLE_EQ(y.blobs.min_hole_share, d.blobs.min_hole_share);
  EXPECT_DOUBLE_EQ(y.ring_roundness_min, d.ring_roundness_min);
  EXPECT_DOUBLE_EQ(y.strip_aspect_min, d.strip_aspect_min);
  EXPECT_DOUBLE_EQ(y.axis_offset_fraction, d.axis_offset_fraction);
  EXPECT_EQ(y.reject_border_blobs, d.reject_border_blobs);
  EXPECT_DOUBLE_EQ(y.max_mark_area_m2, d.max_mark_area_m2);
  EXPECT_EQ(y.validation.enabled, d.validation.enabled);
  EXPECT_DOUBLE_EQ(y.validation.strip_length_tolerance, d.validation.strip_length_tolerance);
  EXPECT_DOUBLE_EQ(y.validation.strip_width_tolerance, d.validation.strip_width_tolerance);
  EXPECT_DOUBLE_EQ(y.validation.ring_radius_tolerance_m, d.validation.ring_radius_tolerance_m);
  EXPECT_DOUBLE_EQ(y.validation.ring_inner_ratio_tolerance,
                   d.validation.ring_inner_ratio_tolerance);
  EXPECT_DOUBLE_EQ(y.validation.max_range_m, d.validation.max_range_m);
  EXPECT_DOUBLE_EQ(y.validation.surround_intensity_sigma_max,
                   d.validation.surround_intensity_sigma_max);
  EXPECT_DOUBLE_EQ(y.validation.surround_chroma_sigma_max, d.validation.surround_chroma_sigma_max);
  const perception::MarkGeometry g, &gy = y.geometry;
  EXPECT_DOUBLE_EQ(gy.strip_length_m, g.strip_length_m);
  EXPECT_DOUBLE_EQ(gy.strip_width_m, g.strip_width_m);
  EXPECT_DOUBLE_EQ(gy.ring_inner_ratio, g.ring_inner_ratio);
  EXPECT_EQ(gy.ring_outer_radii_m.size(), 3u);
  EXPECT_EQ(c.perception.projection, perception::PerceptionConfig{}.projection);
  const perception::ObstacleOptions od, &oy = c.perception.obstacles;
  EXPECT_DOUBLE_EQ(oy.floor.chroma_sat_min, od.floor.chroma_sat_min);
  EXPECT_DOUBLE_EQ(oy.floor.k_sigma, od.floor.k_sigma);
  EXPECT_DOUBLE_EQ(oy.floor.min_sigma_hue_deg, od.floor.min_sigma_hue_deg);
  EXPECT_DOUBLE_EQ(oy.floor.min_sigma_sat, od.floor.min_sigma_sat);
  EXPECT_DOUBLE_EQ(oy.floor.min_sigma_int, od.floor.min_sigma_int);
  EXPECT_DOUBLE_EQ(oy.floor.min_class_fraction, od.floor.min_class_fraction);
  EXPECT_EQ(oy.floor.max_classes, od.floor.max_classes);
  EXPECT_DOUBLE_EQ(oy.floor.adapt_rate, od.floor.adapt_rate);
  EXPECT_DOUBLE_EQ(oy.floor.light_tolerance, od.floor.light_tolerance);
  EXPECT_DOUBLE_EQ(oy.floor.glare_white, od.floor.glare_white);
  EXPECT_DOUBLE_EQ(oy.reference.u_min, od.reference.u_min);
  EXPECT_DOUBLE_EQ(oy.reference.u_max, od.reference.u_max);
  EXPECT_DOUBLE_EQ(oy.reference.v_min, od.reference.v_min);
  EXPECT_DOUBLE_EQ(oy.reference.v_max, od.reference.v_max);
  EXPECT_DOUBLE_EQ(oy.reference.core_u_min, od.reference.core_u_min);
  EXPECT_DOUBLE_EQ(oy.reference.core_u_max, od.reference.core_u_max);
  EXPECT_EQ(oy.reference_step_px, od.reference_step_px);
  EXPECT_EQ(oy.min_reference_px, od.min_reference_px);
  EXPECT_EQ(oy.adapt_every_frames, od.adapt_every_frames);
  EXPECT_DOUBLE_EQ(oy.relearn_below, od.relearn_below);
  EXPECT_DOUBLE_EQ(oy.adapt_below, od.adapt_below);
  EXPECT_EQ(oy.min_run_px, od.min_run_px);
  EXPECT_EQ(oy.mark_margin_px, od.mark_margin_px);
  EXPECT_DOUBLE_EQ(oy.max_range_m, od.max_range_m);
  EXPECT_DOUBLE_EQ(oy.silhouette_angle_deg, od.silhouette_angle_deg);
}

TEST(ConfigDefaults, MappingStructMatchesMappingYaml) {
  const RobotConfig c = shipped();
  const mapping::ObstacleMapOptions d, &y = c.map;
  EXPECT_EQ(y.frame_id, d.frame_id);
  EXPECT_DOUBLE_EQ(y.resolution_m, d.resolution_m);
  EXPECT_DOUBLE_EQ(y.prob_hit, d.prob_hit);
  EXPECT_DOUBLE_EQ(y.prob_miss, d.prob_miss);
  EXPECT_DOUBLE_EQ(y.clamp_min, d.clamp_min);
  EXPECT_DOUBLE_EQ(y.clamp_max, d.clamp_max);
  EXPECT_DOUBLE_EQ(y.cloud_voxel_m, d.cloud_voxel_m);
  EXPECT_DOUBLE_EQ(y.slice_z_min_m, d.slice_z_min_m);
  EXPECT_DOUBLE_EQ(y.slice_z_max_m, d.slice_z_max_m);
}

TEST(ConfigDefaults, RobotCameraAndSupervisorStructsMatchTheirYaml) {
  const RobotConfig c = shipped();
  const drivers::BaseConfig b;
  EXPECT_DOUBLE_EQ(c.base.wheel_separation_m, b.wheel_separation_m);
  EXPECT_DOUBLE_EQ(c.base.length_m, b.length_m);
  EXPECT_DOUBLE_EQ(c.base.width_m, b.width_m);
  EXPECT_DOUBLE_EQ(c.base.height_m, b.height_m);
  EXPECT_DOUBLE_EQ(c.base.footprint_center_x_m, b.footprint_center_x_m);
  EXPECT_DOUBLE_EQ(c.base.max_wheel_speed_mps, b.max_wheel_speed_mps);
  EXPECT_DOUBLE_EQ(c.base.max_wheel_accel_mps2, b.max_wheel_accel_mps2);
  const CameraConfig k;
  EXPECT_DOUBLE_EQ(c.camera.zoom_min, k.zoom_min);
  EXPECT_DOUBLE_EQ(c.camera.zoom_max, k.zoom_max);
  EXPECT_DOUBLE_EQ(c.camera.frame_rate_hz, k.frame_rate_hz);
  EXPECT_EQ(c.camera.wide.width, k.wide.width);
  EXPECT_EQ(c.camera.wide.height, k.wide.height);
  const SupervisorOptions s;
  EXPECT_DOUBLE_EQ(c.supervisor.max_blind_s, s.max_blind_s);
  EXPECT_DOUBLE_EQ(c.supervisor.camera_timeout_s, s.camera_timeout_s);
}

TEST(ConfigDefaults, PickStructMatchesManipulationYaml) {
  const RobotConfig c = shipped();
  const PickOptions d, &y = c.pick;
  EXPECT_DOUBLE_EQ(y.target_offset_m, d.target_offset_m);
  EXPECT_DOUBLE_EQ(y.grasp_depth_m, d.grasp_depth_m);
  EXPECT_DOUBLE_EQ(y.settle_s, d.settle_s);
  EXPECT_NEAR(y.dither_roll_min_rad, d.dither_roll_min_rad, 1e-12);
  EXPECT_NEAR(y.dither_roll_max_rad, d.dither_roll_max_rad, 1e-12);
  EXPECT_EQ(y.max_iterations, d.max_iterations);
  EXPECT_DOUBLE_EQ(y.lift_m, d.lift_m);
  EXPECT_DOUBLE_EQ(y.top_zoom, d.top_zoom);
  const manipulation::ServoOptions sd, &sy = c.servo;
  EXPECT_NEAR(sy.max_roll_rad, sd.max_roll_rad, 1e-12);
  EXPECT_DOUBLE_EQ(sy.max_translation_m, sd.max_translation_m);
}

TEST(ConfigDefaults, CarryAndPlaceStructsMatchManipulationYaml) {
  const RobotConfig c = shipped();
  const CarryOptions d, &y = c.carry;
  EXPECT_TRUE(y.p_B_deck_slot.isApprox(d.p_B_deck_slot));
  EXPECT_DOUBLE_EQ(y.workpiece_height_m, d.workpiece_height_m);
  EXPECT_DOUBLE_EQ(y.drop_clearance_m, d.drop_clearance_m);
  EXPECT_DOUBLE_EQ(y.approach_m, d.approach_m);
  EXPECT_DOUBLE_EQ(y.deck_look_height_m, d.deck_look_height_m);
  EXPECT_DOUBLE_EQ(y.deck_view_tolerance, d.deck_view_tolerance);
  const PlaceOptions pd, &py = c.place;
  EXPECT_DOUBLE_EQ(py.top_drop_m, pd.top_drop_m);
  EXPECT_DOUBLE_EQ(py.retreat_m, pd.retreat_m);
  EXPECT_DOUBLE_EQ(py.fixture_band.hue_min_deg, pd.fixture_band.hue_min_deg);
  EXPECT_DOUBLE_EQ(py.fixture_band.hue_max_deg, pd.fixture_band.hue_max_deg);
  // The shipped robot reaches every pose of the transfer job.
  EXPECT_TRUE(placeTopPose(c));
  EXPECT_TRUE(deckPoses(c));
}

// Every pose the pick, the carry and the place start from or servo around keeps every joint well
// inside its limits (robot.yaml's limits_deg): a servo's millimetre moves around a pose on a
// limit would make the joint go the long way round (measured: the forearm at -180 deg turned a
// whole turn for a 0.02 deg move, and the place servo never settled).
TEST(ConfigDefaults, TheManipulationPosesKeepEveryJointAwayFromItsLimits) {
  const RobotConfig c = shipped();
  const auto top = pickTopPose(c), place = placeTopPose(c);
  const auto deck = deckPoses(c);
  const auto look = lookDownPoses(c);
  ASSERT_TRUE(top && place && deck && look);
  const std::vector<std::pair<std::string, Eigen::VectorXd>> poses = {
      {"pick top", *top},
      {"place top", *place},
      {"deck above", deck->q_above},
      {"deck drop", deck->q_drop},
      {"deck look", deck->q_look},
      {"look down", look->q},
      {"look down reversed", look->q_reversed}};
  const double margin = deg2rad(10.0);
  for (const auto& [name, q] : poses) {
    for (int i = 0; i < q.size(); ++i) {
      EXPECT_GT(q[i] - c.arm.lower()[i], margin) << name << " joint " << i << " " << rad2deg(q[i]);
      EXPECT_GT(c.arm.upper()[i] - q[i], margin) << name << " joint " << i << " " << rad2deg(q[i]);
    }
  }
}

}  // namespace
TEST(ConfigDefaults, TheDrivingOutlineHoldsTheArmAndItsToolBeyondTheBasesFrontEdge) {
  const RobotConfig c = shipped();
  // By hand from config/robot.yaml's 'navigate' pose: the shoulder at (x 0.15, z 0.90), the upper
  // arm 0.55 m straight up, the forearm 0.50 m leaning 20.79 deg forward to (0.327, 1.917), the
  // wrist bent 131.21 deg: the flange 0.10 m on along 152.0 deg from the vertical at (0.374,
  // 1.829), the tool point 0.20 m further along it at x 0.374 + 0.20 sin 28.0 deg = 0.468. With
  // the fingers' half opening (0.04 m) the outline's front is at 0.508, 0.108 m ahead of the
  // base's (0.40); swung +-40 deg by the gaze the tool stays within the base's half width (0.318
  // sin 40 deg + 0.04 = 0.244 < 0.30), and nothing reaches behind the base.
  const double front = 0.15 + 0.5 * std::sin(deg2rad(20.790543)) +
                       0.30 * std::sin(deg2rad(180.0 - 152.0)) + 0.5 * c.gripper.max_opening_m;
  EXPECT_NEAR(front, 0.508, 1e-3);
  const mapping::Footprint f = footprintOf(c);
  EXPECT_NEAR(f.center_x_m + 0.5 * f.length_m, front, 1e-3);
  EXPECT_NEAR(f.center_x_m - 0.5 * f.length_m, -0.40, 1e-9);
  EXPECT_NEAR(f.width_m, 0.60, 1e-9);
  // The deck's slot (carry.deck_slot_xyz_m) lies inside the base's box, a 6 x 4 cm workpiece on it
  // too: the carried workpiece adds nothing to the outline.
  const Eigen::Vector3d& slot = c.carry.p_B_deck_slot;
  EXPECT_LT(std::abs(slot.x()) + 0.03, 0.40);
  EXPECT_LT(std::abs(slot.y()) + 0.03, 0.30);
}

}  // namespace mmh::mission
