#include "mmh/sim/simulator.hpp"

#include <fcl/geometry/shape/capsule.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <thread>

namespace mmh::sim {

namespace {
RenderEffects effectsOf(const SimOptions& o) {
  RenderEffects fx;
  fx.supersampling = o.sensor.supersampling;
  fx.vignetting = o.sensor.vignetting;
  fx.soft_shadows = o.sensor.soft_shadows;
  fx.reference = o.reference_renderer;
  fx.response_gamma = o.plant.camera.response_gamma;
  return fx;
}
}  // namespace

class Simulator::SimCamera final : public drivers::Camera {
 public:
  explicit SimCamera(Simulator& s) : s_(s), zoom_(s.cam_cfg_.zoom_min) {}
  bool grab(drivers::Frame& frame) override { return s_.grabFrame(frame, zoom_); }
  /// The calibration, as a real camera's driver reports it (not the plant's lens).
  CameraIntrinsics intrinsics() const override { return s_.cam_cfg_.atZoom(zoom_); }
  void setZoom(double z) override {
    const double next = std::clamp(z, s_.cam_cfg_.zoom_min, s_.cam_cfg_.zoom_max);
    const double rep = s_.options_.plant.camera.zoom_repeatability;
    if (next != zoom_ && rep > 0.0) {
      s_.zoom_focal_error_ = std::uniform_real_distribution<double>(-rep, rep)(s_.camera_rng_);
    }
    zoom_ = next;
  }
  double zoom() const override { return zoom_; }

 private:
  Simulator& s_;
  double zoom_;
};

class Simulator::SimBase final : public drivers::MobileBase {
 public:
  explicit SimBase(Simulator& s) : s_(s) {}
  void command(double v, double w) override {
    s_.cmd_v_ = v;
    s_.cmd_w_ = w;
  }
  drivers::Odometry odometry() const override {
    drivers::Odometry o;
    o.X_OB = s_.X_OB_;
    o.v_mps = 0.5 * (s_.wheel_l_ + s_.wheel_r_);
    o.omega_radps = (s_.wheel_r_ - s_.wheel_l_) / s_.base_cfg_.wheel_separation_m;
    o.stamp_s = s_.t_;
    return o;
  }

 private:
  Simulator& s_;
};

class Simulator::SimArm final : public drivers::Manipulator {
 public:
  explicit SimArm(Simulator& s) : s_(s) {}
  /// The encoders: motor angles, quantised to the plant's resolution.
  drivers::JointState state() const override {
    const double res = s_.options_.plant.arm.encoder_resolution_rad;
    if (res <= 0.0) return {s_.q_, s_.t_};
    Eigen::VectorXd q = s_.q_;
    for (int i = 0; i < q.size(); ++i) q[i] = res * std::round(q[i] / res);
    return {q, s_.t_};
  }
  void commandJoints(const Eigen::VectorXd& q) override {
    s_.arm_model_.checkSize(q, "Simulator arm: commandJoints");
    s_.q_target_ = q.cwiseMax(s_.arm_model_.lower()).cwiseMin(s_.arm_model_.upper());
  }
  bool moving() const override { return (s_.q_target_ - s_.q_).cwiseAbs().maxCoeff() > 1e-6; }
  const drivers::ArmModel& model() const override { return s_.arm_model_; }

 private:
  Simulator& s_;
};

class Simulator::SimGripper final : public drivers::Gripper {
 public:
  explicit SimGripper(Simulator& s) : s_(s) {}
  void open() override { command(false); }
  void close() override { command(true); }
  drivers::GripperState state() const override { return s_.gripper_state_; }

 private:
  void command(bool close) {
    s_.gripper_opening_from_m_ = s_.fingerOpening();
    s_.gripper_closing_ = close;
    s_.gripper_busy_s_ = s_.gripper_cfg_.close_time_s;
    s_.gripper_state_ = drivers::GripperState::kMoving;
    if (!close) s_.releaseWorkpiece();
  }
  Simulator& s_;
};

Eigen::Isometry3d Simulator::toolPose() const {
  return X_WB_.to3d() * trueFlangeInBase() * gripper_cfg_.X_EG * options_.plant.tool_error;
}

Eigen::Isometry3d Simulator::trueFlangeInBase() const { return flangeAt(q_link_); }

Simulator::GraspTruth Simulator::graspNow() const {
  GraspTruth g;
  if (world_.workpieces.empty()) return g;
  const Workpiece& wp = world_.workpieces.front();
  const Eigen::Isometry3d X_err = wp.X_WGrasp().inverse() * toolPose();
  g.p_error_m = X_err.translation();
  const Eigen::Vector3d z = X_err.linear().col(2);
  g.tilt_error_rad = std::acos(std::clamp(z.z(), -1.0, 1.0));
  double yaw = std::atan2(X_err.linear()(1, 0), X_err.linear()(0, 0));
  while (yaw > 0.5 * kPi) yaw -= kPi;
  while (yaw <= -0.5 * kPi) yaw += kPi;
  g.yaw_error_rad = yaw;
  // The fingers close around the workpiece when they straddle its length and reach around its
  // sides: within 8 mm, 5 deg, and opening wide enough.
  const bool fits = gripper_cfg_.max_opening_m > wp.size_m.x() + 0.005;
  g.holding = fits && std::abs(g.p_error_m.x()) < 0.008 && std::abs(g.p_error_m.y()) < 0.008 &&
              std::abs(g.p_error_m.z()) < 0.008 && g.tilt_error_rad < deg2rad(5.0) &&
              std::abs(g.yaw_error_rad) < deg2rad(5.0);
  return g;
}

double Simulator::fingerOpening() const {
  const double full = gripper_cfg_.max_opening_m;
  const double held = world_.workpieces.empty() ? 0.0 : world_.workpieces.front().size_m.x();
  switch (gripper_state_) {
    case drivers::GripperState::kOpen:
      return full;
    case drivers::GripperState::kClosed:
      return 0.0;
    case drivers::GripperState::kHolding:
      return held;
    case drivers::GripperState::kMoving:
      break;
  }
  const double T = std::max(gripper_cfg_.close_time_s, 1e-9);
  const double done = std::clamp(1.0 - gripper_busy_s_ / T, 0.0, 1.0);
  if (!gripper_closing_) return gripper_opening_from_m_ + done * (full - gripper_opening_from_m_);
  const double o = gripper_opening_from_m_ * (1.0 - done);
  // Closing on the workpiece: the fingers stop at its sides.
  return graspNow().holding ? std::max(o, held) : o;
}

std::vector<Workpiece> Simulator::fingersInCamera() const {
  const GripperPlant& gp = options_.plant.gripper;
  if (!gp.fingers_in_view) return {};
  // The true camera on the flange (its mount's error, a knock) and the true tool point.
  Eigen::Isometry3d X_EC = arm_model_.X_EC() * options_.hand_eye_error;
  if (options_.camera_knock && t_ >= options_.camera_knock->at_s) {
    X_EC = X_EC * options_.camera_knock->error;
  }
  const Eigen::Isometry3d X_CG = X_EC.inverse() * gripper_cfg_.X_EG * options_.plant.tool_error;
  drivers::GripperConfig g = gripper_cfg_;
  g.finger_size_m += gp.finger_size_error_m;
  std::vector<Workpiece> out;
  for (const auto& f : g.fingers(fingerOpening())) {
    Workpiece box;
    box.name = "finger";
    box.X_WP = X_CG * f.X_GF;
    box.size_m = f.size_m;
    box.color = box.top_color = gp.finger_rgb;
    out.push_back(box);
  }
  return out;
}

Eigen::Isometry3d Simulator::suspensionTilt(const Eigen::Isometry3d& X_BE) const {
  const double k = options_.plant.base.tilt_rad_per_m;
  if (k == 0.0) return Eigen::Isometry3d::Identity();
  const Eigen::Vector3d& p_mount = p_B_mount_;
  Eigen::Vector3d r = X_BE.translation() - p_mount;
  r.z() = 0.0;
  const double reach = r.norm();
  if (reach < 1e-9) return Eigen::Isometry3d::Identity();
  // About z x r: a positive turn takes the reach's side down.
  const Eigen::Vector3d axis = Eigen::Vector3d::UnitZ().cross(r / reach);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(k * reach, axis).toRotationMatrix();
  X.translation() = p_mount - X.linear() * p_mount;
  return X;
}

Eigen::Isometry3d Simulator::flangeAt(const Eigen::VectorXd& q_link) const {
  const Eigen::Isometry3d X_BE = arm_true_.forward(trueAngles(q_link));
  return suspensionTilt(X_BE) * X_BE;
}

Eigen::VectorXd Simulator::trueAngles(const Eigen::VectorXd& q_link) const {
  const ArmPlant& p = options_.plant.arm;
  Eigen::VectorXd q = q_link;
  for (std::size_t i = 0; i < p.joint_zero_offset_rad.size(); ++i) {
    q[static_cast<int>(i)] += p.joint_zero_offset_rad[i];
  }
  if (p.sag_rad_per_m != 0.0) q += gravitySag(arm_true_, q, p.sag_rad_per_m);
  return q;
}

bool Simulator::placeFlange(const Eigen::Isometry3d& X_BE) {
  const ArmPlant& p = options_.plant.arm;
  // Solve on the true geometry for the true angles, then take off the zero offsets and the sag
  // (the sag at the solution: the person holds the flange there, the gears settle at it).
  // The suspension's tilt depends on where the flange is: a few fixed-point steps.
  Eigen::Isometry3d target = X_BE;
  std::optional<Eigen::VectorXd> q_true;
  for (int it = 0; it < 4; ++it) {
    q_true = arm_true_.inverse(target, q_true ? *q_true : trueAngles(q_link_));
    if (!q_true) return false;
    target = suspensionTilt(arm_true_.forward(*q_true)).inverse() * X_BE;
  }
  q_true = arm_true_.inverse(target, *q_true);
  if (!q_true) return false;
  Eigen::VectorXd q = *q_true;
  if (p.sag_rad_per_m != 0.0) q -= gravitySag(arm_true_, *q_true, p.sag_rad_per_m);
  for (std::size_t i = 0; i < p.joint_zero_offset_rad.size(); ++i) {
    q[static_cast<int>(i)] -= p.joint_zero_offset_rad[i];
  }
  q_ = q_target_ = q_link_ = q_link_prev_ = q_follow_ = q_play_ = q;
  ring_amp_.setZero();
  return true;
}

void Simulator::stepGripper(double dt) {
  if (gripper_state_ == drivers::GripperState::kMoving) {
    gripper_busy_s_ -= dt;
    if (gripper_busy_s_ <= 0.0) {
      gripper_state_ = drivers::GripperState::kOpen;
      if (gripper_closing_) {
        gripper_state_ = drivers::GripperState::kClosed;
        grasp_ = GraspTruth{};
        grasp_.closed = true;
        if (!world_.workpieces.empty()) {
          const Workpiece& wp = world_.workpieces.front();
          grasp_ = graspNow();
          grasp_.closed = true;
          grasp_history_.push_back(grasp_);
          if (grasp_.holding) {
            on_deck_ = false;
            gripper_state_ = drivers::GripperState::kHolding;
            X_GP_ = toolPose().inverse() * wp.X_WP;
            workpiece_z0_ = wp.X_WP.translation().z();
          }
        }
      }
    }
  }
  if (grasp_.holding && !world_.workpieces.empty()) {
    Workpiece& wp = world_.workpieces.front();
    wp.X_WP = toolPose() * X_GP_;
    grasp_.lifted_m = wp.X_WP.translation().z() - workpiece_z0_;
  } else if (on_deck_ && !world_.workpieces.empty()) {
    Workpiece& wp = world_.workpieces.front();
    wp.X_WP = X_WB_.to3d() * X_BP_;
    if (options_.workpiece_falls_off_at_s && t_ >= *options_.workpiece_falls_off_at_s) {
      // Off the deck's left edge onto the floor, 10 cm clear of the base (the stations stand on
      // its right).
      const double yaw = std::atan2(wp.X_WP.linear()(1, 0), wp.X_WP.linear()(0, 0));
      const Eigen::Vector2d p =
          X_WB_.apply({base_cfg_.footprint_center_x_m, 0.5 * base_cfg_.width_m + 0.10});
      wp.X_WP = makePose({p.x(), p.y(), 0.0}, 0.0, 0.0, yaw);
      releases_.push_back({t_, "floor", wp.X_WP, base_cfg_.height_m});
      on_deck_ = false;
      options_.workpiece_falls_off_at_s.reset();
    }
  }
}

void Simulator::releaseWorkpiece() {
  const bool held = grasp_.holding;
  grasp_.holding = false;
  if (!held || world_.workpieces.empty()) return;
  Workpiece& wp = world_.workpieces.front();
  const Eigen::Vector3d p = wp.X_WP.translation();  // the bottom face's centre
  const auto inside = [&](const Eigen::Vector2d& p_local, double lx, double ly) {
    return std::abs(p_local.x()) <= 0.5 * lx && std::abs(p_local.y()) <= 0.5 * ly;
  };
  // The highest support top below the workpiece's centre (within a centimetre above it: it may
  // be let go resting on it).
  Release r;
  r.t_s = t_;
  r.support = "floor";
  double z = 0.0;
  const auto consider = [&](double top, const std::string& name) {
    if (top <= p.z() + 0.01 && top > z) z = top, r.support = name;
  };
  for (const PlaceFixture& f : world_.fixtures) {
    const Eigen::Vector3d q = f.plate.X_WP.inverse() * p;
    if (inside(q.head<2>(), f.plate.size_m.x(), f.plate.size_m.y())) {
      consider(f.plate.X_WTop().translation().z(), f.name);
    }
  }
  for (const Solid& s : world_.solids) {
    if (s.shape != Solid::Shape::kBox) continue;
    if (inside(s.X_WS.inverse().apply(p.head<2>()), s.size_m.x(), s.size_m.y())) {
      consider(s.size_m.z(), s.name);
    }
  }
  const Eigen::Vector2d p_B = X_WB_.inverse().apply(p.head<2>());
  if (inside({p_B.x() - base_cfg_.footprint_center_x_m, p_B.y()}, base_cfg_.length_m,
             base_cfg_.width_m)) {
    consider(base_cfg_.height_m, "deck");
  }
  const double yaw = std::atan2(wp.X_WP.linear()(1, 0), wp.X_WP.linear()(0, 0));
  wp.X_WP = makePose({p.x(), p.y(), z}, 0.0, 0.0, yaw);
  r.X_WP = wp.X_WP;
  r.drop_m = p.z() - z;
  releases_.push_back(r);
  on_deck_ = r.support == "deck";
  if (on_deck_) X_BP_ = X_WB_.to3d().inverse() * wp.X_WP;
}

Simulator::GraspTruth Simulator::graspTruth() const { return grasp_; }

struct Simulator::Collision {
  std::shared_ptr<fcl::CollisionGeometryd> robot_geom;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> solids;
  std::vector<std::string> names;
  std::vector<fcl::AABBd> boxes;  ///< each solid's, in W
  /// The arm's links (capsules between successive joint origins of the true arm; the last to the
  /// flange), their lengths, the tool housing and the workpiece's box.
  std::vector<std::shared_ptr<fcl::Capsuled>> links;
  std::vector<std::string> link_names;  ///< "arm link N", made once (the check runs every step)
  std::shared_ptr<fcl::Boxd> tool, workpiece;
  double reach_m = 0.0;  ///< from the mount, farthest any arm part gets
};

struct Simulator::BodyPart {
  std::string name;
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  fcl::Transform3d X_W;
};

namespace {
/// The world with a solid per walker at its end (at the walker's start, upright cylinders).
World withWalkerSolids(World w) {
  for (const Walker& k : w.walkers) {
    Solid s;
    s.shape = Solid::Shape::kCylinder;
    s.name = k.name;
    s.X_WS = {k.from_W.x(), k.from_W.y(), 0.0};
    s.radius_m = k.radius_m;
    s.height_m = k.height_m;
    s.color = k.color;
    w.solids.push_back(s);
  }
  return w;
}

bool active(double t_s, double at_s, double duration_s) {
  return t_s >= at_s && t_s < at_s + duration_s;
}
}  // namespace

Simulator::Simulator(World world, const drivers::BaseConfig& base, const drivers::ArmModel& arm,
                     const CameraConfig& camera, const SimOptions& options, const Pose2& X_WB0,
                     const Eigen::VectorXd& q0)
    : world_(wornMarks(withWalkerSolids(std::move(world)), options.seed)),
      base_cfg_(base),
      arm_model_(arm),
      arm_true_(trueArm(arm, options.plant.arm)),
      cam_cfg_(camera),
      cam_true_(trueCamera(camera, options.plant.camera)),
      options_(options),
      renderer_(world_, effectsOf(options)),
      rng_(options.seed),
      X_WB_(X_WB0),
      X_WO_(X_WB0),
      q_(q0),
      q_target_(q0),
      q_link_(q0),
      q_link_prev_(q0),
      q_follow_(q0),
      q_play_(q0),
      ring_amp_(Eigen::VectorXd::Zero(q0.size())),
      ring_t0_(Eigen::VectorXd::Zero(q0.size())),
      moving_dq_(Eigen::VectorXd::Zero(q0.size())),
      X_WB_prev_(X_WB0),
      camera_rng_(options.seed ^ 0x63616d657261ULL),
      camera_(std::make_unique<SimCamera>(*this)),
      base_(std::make_unique<SimBase>(*this)),
      arm_(std::make_unique<SimArm>(*this)),
      gripper_(std::make_unique<SimGripper>(*this)),
      collision_(std::make_unique<Collision>()) {
  arm_model_.checkSize(q0, "Simulator: q0");
  render_thread_ = options_.render_thread.value_or(std::thread::hardware_concurrency() >= 4);
  p_B_mount_ = arm_true_.jointFrames(Eigen::VectorXd::Zero(q0.size())).front().translation();
  const ArmPlant& ap = options_.plant.arm;
  if (!ap.joint_zero_offset_rad.empty() &&
      static_cast<int>(ap.joint_zero_offset_rad.size()) != arm_model_.dof()) {
    throw std::invalid_argument("Simulator: plant.arm.joint_zero_offset_rad has " +
                                std::to_string(ap.joint_zero_offset_rad.size()) +
                                " values, the arm has " + std::to_string(arm_model_.dof()) +
                                " joints");
  }
  collision_->robot_geom =
      std::make_shared<fcl::Boxd>(base_cfg_.length_m, base_cfg_.width_m, base_cfg_.height_m);
  for (const Solid& s : world_.solids) {
    std::shared_ptr<fcl::CollisionGeometryd> g;
    double h = 0.0;
    if (s.shape == Solid::Shape::kBox) {
      g = std::make_shared<fcl::Boxd>(s.size_m.x(), s.size_m.y(), s.size_m.z());
      h = s.size_m.z();
    } else {
      g = std::make_shared<fcl::Cylinderd>(s.radius_m, s.height_m);
      h = s.height_m;
    }
    fcl::Transform3d X = fcl::Transform3d::Identity();
    X.linear() = Eigen::AngleAxisd(s.X_WS.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    X.translation() = Eigen::Vector3d(s.X_WS.x, s.X_WS.y, 0.5 * h);  // FCL shapes are centred
    collision_->solids.push_back(std::make_unique<fcl::CollisionObjectd>(g, X));
    collision_->solids.back()->computeAABB();
    collision_->boxes.push_back(collision_->solids.back()->getAABB());
    collision_->names.push_back(s.name.empty() ? (s.is_station ? "station" : "obstacle") : s.name);
  }
  walker_solid0_ = world_.solids.size() - world_.walkers.size();
  if (options_.deck_plate) {
    Workpiece plate;
    plate.name = "check plate";
    plate.size_m = options_.deck_plate->size_m;
    plate.color = plate.top_color = options_.deck_plate->color;
    world_.on_base.push_back(plate);
    moveOnBase();
  }
  walker_start_s_.assign(world_.walkers.size(), std::nullopt);
  for (const JointStall& j : options_.joint_stalls) {
    if (j.joint < 0 || j.joint >= arm_model_.dof()) {
      throw std::invalid_argument("Simulator: joint_stalls: joint " + std::to_string(j.joint) +
                                  " (the arm has " + std::to_string(arm_model_.dof()) +
                                  " joints, from 0)");
    }
  }
  buildBody();
  in_contact_.assign(collision_->solids.size(), false);
  checkCollision();
}

Simulator::~Simulator() {
  for (InFlight& f : in_flight_) {
    if (f.drawing.valid()) f.drawing.wait();  // the render thread uses the renderer and f
  }
}

drivers::Camera& Simulator::camera() { return *camera_; }
drivers::MobileBase& Simulator::base() { return *base_; }
drivers::Manipulator& Simulator::arm() { return *arm_; }
drivers::Gripper& Simulator::gripper() { return *gripper_; }

bool Simulator::inCollision() const {
  for (const bool c : in_contact_) {
    if (c) return true;
  }
  return false;
}

Eigen::Isometry3d Simulator::X_WC() const { return cameraPoseAt(0.0); }

Eigen::Isometry3d Simulator::cameraPoseAt(double ago) const {
  // Back along the last physics step's motion (the exposure is shorter than a frame).
  Pose2 X_WB = X_WB_;
  Eigen::VectorXd q = q_link_;
  if (ago > 0.0 && step_dt_ > 0.0) {
    const double w = ago / step_dt_;
    const Pose2 step = X_WB_prev_.inverse() * X_WB_;
    X_WB = X_WB_ * Pose2{-w * step.x, -w * step.y, -w * step.yaw};
    q = q_link_ - w * (q_link_ - q_link_prev_);
  }
  Eigen::Isometry3d X_WC = X_WB.to3d() * flangeAt(q) * arm_model_.X_EC() * options_.hand_eye_error;
  if (options_.camera_knock && t_ - ago >= options_.camera_knock->at_s) {
    X_WC = X_WC * options_.camera_knock->error;
  }
  return X_WC;
}

bool Simulator::exposureLost() {
  const SensorOptions& so = options_.sensor;
  for (const CameraStall& st : so.stalls) {
    if (t_ >= st.at_s && t_ < st.at_s + st.duration_s) return true;
  }
  return so.frame_drop_rate > 0.0 &&
         std::uniform_real_distribution<double>(0.0, 1.0)(camera_rng_) < so.frame_drop_rate;
}

RenderRequest Simulator::exposureRequest(double zoom, uint64_t index) const {
  const SensorOptions& so = options_.sensor;
  RenderRequest r;
  r.X_WC = X_WC();
  if (so.exposure_s > 0.0) r.X_WC_start = cameraPoseAt(so.exposure_s);
  if (const double readout = options_.plant.camera.rolling_shutter_s; readout > 0.0) {
    // The last row's exposure ends now, the first's `readout` before: each band of rows at the
    // pose of its middle row's exposure.
    constexpr int kBands = 8;
    const int H = cam_true_.wide.height;
    for (int b = 0; b < kBands; ++b) {
      RenderRequest::RowBand band;
      band.v_end = (b + 1) * H / kBands;
      const double ago = readout * (1.0 - (b + 0.5) / kBands);
      band.X_WC = cameraPoseAt(ago);
      if (so.exposure_s > 0.0) band.X_WC_start = cameraPoseAt(ago + so.exposure_s);
      r.bands.push_back(band);
    }
  }
  r.k = cam_true_.atZoom(zoom);  // the plant's lens, not the calibration
  if (zoom_focal_error_ != 0.0) {
    r.k.fx *= 1.0 + zoom_focal_error_;
    r.k.fy *= 1.0 + zoom_focal_error_;
  }
  r.gain = world_.illuminationAt(t_) * exposure_gain_;
  r.noise_sigma = options_.camera_noise_sigma;
  r.seed = options_.seed;
  r.frame_index = index;
  r.p_W_pivot = {X_WB_.x, X_WB_.y};
  r.attached_C = fingersInCamera();
  return r;
}

void Simulator::adaptExposure(const cv::Mat& bgr) {
  const SensorOptions& so = options_.sensor;
  if (so.auto_exposure_tau_s <= 0.0) return;
  // First-order lag in log exposure towards the gain that gives the target mean intensity.
  double sum = 0.0;
  int n = 0;
  for (int v = 4; v < bgr.rows; v += 8) {
    const uint8_t* row = bgr.ptr<uint8_t>(v);
    for (int u = 4; u < bgr.cols; u += 8, ++n) sum += row[3 * u + 1];
  }
  const double mean = n ? sum / n / 255.0 : 0.5;
  const double dt = 1.0 / cam_cfg_.frame_rate_hz;
  const double want = exposure_gain_ * so.auto_exposure_target / std::max(mean, 0.02);
  const double a = 1.0 - std::exp(-dt / so.auto_exposure_tau_s);
  exposure_gain_ =
      std::clamp(std::exp((1.0 - a) * std::log(exposure_gain_) + a * std::log(want)), 0.1, 10.0);
}

bool Simulator::grabFrame(drivers::Frame& frame, double zoom) {
  const SensorOptions& so = options_.sensor;
  const uint64_t index = frames_++;
  const std::size_t latency = static_cast<std::size_t>(options_.plant.camera.latency_frames);
  if (latency == 0) {
    if (exposureLost()) {
      ++frames_dropped_;
      return false;
    }
    renderer_.render(exposureRequest(zoom, index), frame.bgr);
    frame.stamp_s =
        t_ - 0.5 * (so.exposure_s + options_.plant.camera.rolling_shutter_s);  // mid-exposure
    frame.zoom = zoom;
    adaptExposure(frame.bgr);
    return true;
  }
  // A camera with latency: the frame exposed now arrives `latency` grabs later. It is drawn on
  // the render thread while the robot works on the frames before it; the exposure control sees
  // each frame as it is read out, before the next exposure starts (as without latency).
  if (!in_flight_.empty() && in_flight_.back().drawing.valid()) {
    in_flight_.back().drawing.get();
    adaptExposure(in_flight_.back().bgr);
  }
  in_flight_.emplace_back();
  InFlight& f = in_flight_.back();
  f.lost = exposureLost();
  if (f.lost) {
    ++frames_dropped_;
  } else {
    f.stamp_s = t_ - 0.5 * (so.exposure_s + options_.plant.camera.rolling_shutter_s);
    f.zoom = zoom;
    f.job = renderer_.begin(exposureRequest(zoom, index));
    if (render_thread_) {
      f.drawing = std::async(std::launch::async, [this, &f] { renderer_.finish(*f.job, f.bgr); });
    } else {
      renderer_.finish(*f.job, f.bgr);
      adaptExposure(f.bgr);
    }
  }
  if (in_flight_.size() <= latency) return false;  // nothing has arrived yet
  InFlight arrived = std::move(in_flight_.front());
  in_flight_.pop_front();
  if (arrived.lost) return false;
  if (arrived.drawing.valid()) arrived.drawing.get();
  frame.bgr = arrived.bgr;
  frame.stamp_s = arrived.stamp_s;
  frame.zoom = arrived.zoom;
  return true;
}

void Simulator::stepBase(double dt) {
  const BasePlant& plant = options_.plant.base;
  // The base's controller turns the command into wheel speeds by the nominal geometry; a wheel
  // commanded below the deadband does not turn.
  const double half = 0.5 * base_cfg_.wheel_separation_m;
  double target_l = cmd_v_ - cmd_w_ * half;
  double target_r = cmd_v_ + cmd_w_ * half;
  if (std::abs(target_l) < plant.deadband_mps) target_l = 0.0;
  if (std::abs(target_r) < plant.deadband_mps) target_r = 0.0;
  bool stuck_l = false, stuck_r = false;
  for (const StuckWheel& f : options_.stuck_wheels) {
    if (!active(t_, f.at_s, f.duration_s)) continue;
    (f.left ? stuck_l : stuck_r) = true;
  }
  // Saturate both wheels by the same factor so the commanded curvature is kept.
  const double peak = std::max(std::abs(target_l), std::abs(target_r));
  if (peak > base_cfg_.max_wheel_speed_mps) {
    const double k = base_cfg_.max_wheel_speed_mps / peak;
    target_l *= k;
    target_r *= k;
  }
  const double dv = base_cfg_.max_wheel_accel_mps2 * dt;
  wheel_l_ = stuck_l ? 0.0 : wheel_l_ + std::clamp(target_l - wheel_l_, -dv, dv);
  wheel_r_ = stuck_r ? 0.0 : wheel_r_ + std::clamp(target_r - wheel_r_, -dv, dv);
  // Encoders see the wheel speeds (odometry by the nominal radii and separation); the floor sees
  // them by the true radii and separation, with slip.
  const auto integrate = [&](Pose2& X, double vl, double vr, double separation) {
    const double v = 0.5 * (vl + vr), w = (vr - vl) / separation;
    const double mid = X.yaw + 0.5 * w * dt;
    X.x += v * dt * std::cos(mid);
    X.y += v * dt * std::sin(mid);
    X.yaw = wrapAngle(X.yaw + w * dt);
  };
  integrate(X_OB_, wheel_l_, wheel_r_, base_cfg_.wheel_separation_m);
  double sigma = options_.wheel_slip_sigma;
  for (const SlipBurst& b : options_.slip_bursts) {
    if (active(t_, b.at_s, b.duration_s)) sigma = b.sigma;
  }
  const double sl = (1.0 + plant.wheel_radius_error_left) * (1.0 + sigma * slip_(rng_));
  const double sr = (1.0 + plant.wheel_radius_error_right) * (1.0 + sigma * slip_(rng_));
  integrate(X_WB_, wheel_l_ * sl, wheel_r_ * sr,
            base_cfg_.wheel_separation_m * (1.0 + plant.wheel_separation_error));
  // The casters swivel round after a reversal, dragging the base's heading with them.
  const double v = 0.5 * (wheel_l_ + wheel_r_);
  if (std::abs(v) > 1e-4) {
    const int sign = v > 0.0 ? 1 : -1;
    if (travel_sign_ != 0 && sign != travel_sign_) swivel_left_m_ = plant.caster_swivel_m;
    travel_sign_ = sign;
  }
  if (swivel_left_m_ > 0.0 && plant.caster_swivel_rad != 0.0) {
    const double ds = std::min(std::abs(v) * dt, swivel_left_m_);
    X_WB_.yaw = wrapAngle(X_WB_.yaw + plant.caster_swivel_rad * ds / plant.caster_swivel_m);
    swivel_left_m_ -= ds;
  }
}

void Simulator::stepArm(double dt) {
  // The arm's controller moves point to point with its joints synchronised, as an industrial
  // arm's does: a straight line in joint space, each joint at the speed that makes it arrive with
  // the slowest (a joint at its own top speed would bend the tool's path: a 10 cm lift dipped
  // 6 mm into the table first).
  for (const JointStall& j : options_.joint_stalls) {
    if (active(t_, j.at_s, j.duration_s)) return;  // the move halts; the links rest
  }
  const Eigen::VectorXd d = q_target_ - q_;
  double steps = 0.0;  // periods of dt the slowest joint needs
  for (int i = 0; i < d.size(); ++i) {
    steps = std::max(steps, std::abs(d[i]) / (arm_model_.maxSpeed()[i] * dt));
  }
  const Eigen::VectorXd step = steps > 1.0 ? Eigen::VectorXd(d / steps) : d;
  q_ += step;
  const ArmPlant& p = options_.plant.arm;
  // The links behind the motors by the drives' following error, ringing after a stop.
  if (p.tracking_lag_s > 0.0) {
    // The first-order lag's exact step for a motor moving at a constant speed through the step
    // (it does: point to point at constant joint speeds): a ramp is followed speed * lag behind.
    const double a = std::exp(-dt / p.tracking_lag_s);
    const Eigen::VectorXd lead = step * (p.tracking_lag_s / dt);
    q_follow_ = q_ - lead + (q_follow_ - (q_ - step) + lead) * a;
  } else {
    q_follow_ = q_;
  }
  const double t_end = t_ + dt;
  for (int i = 0; i < q_.size(); ++i) {
    if (step[i] != 0.0) {
      if (steps > 1.0) moving_dq_[i] = std::abs(step[i]) / dt;
    } else if (moving_dq_[i] > 0.0) {  // stopped in the step before
      ring_amp_[i] = p.ring_rad * std::min(1.0, moving_dq_[i] / arm_model_.maxSpeed()[i]);
      ring_t0_[i] = t_;
      moving_dq_[i] = 0.0;
    }
  }
  // The link follows once the play between them is taken up; the ring is the link's own.
  const double half = 0.5 * p.backlash_rad;
  for (int i = 0; i < q_.size(); ++i) {
    double ring = 0.0;
    if (ring_amp_[i] != 0.0) {
      const double age = t_end - ring_t0_[i];
      ring = ring_amp_[i] * std::exp(-age / p.ring_decay_s) * std::sin(2.0 * kPi * p.ring_hz * age);
      if (age > 20.0 * p.ring_decay_s) ring_amp_[i] = 0.0;
    }
    q_play_[i] = std::clamp(q_play_[i], q_follow_[i] - half, q_follow_[i] + half);
    q_link_[i] = q_play_[i] + ring;
  }
}

void Simulator::moveOnBase() {
  if (world_.on_base.empty()) return;
  Eigen::Isometry3d X_BP = Eigen::Isometry3d::Identity();
  X_BP.translation() = options_.deck_plate->p_B;
  world_.on_base.front().X_WP = X_WB_.to3d() * X_BP;
}

void Simulator::step(double dt_s) {
  double left = dt_s;
  while (left > 1e-12) {
    const double dt = std::min(options_.physics_dt_s, left);
    X_WB_prev_ = X_WB_;
    q_link_prev_ = q_link_;
    step_dt_ = dt;
    stepBase(dt);
    moveOnBase();
    stepArm(dt);
    stepGripper(dt);
    t_ += dt;
    left -= dt;
    stepWalkers();
    checkCollision();
  }
}

namespace {
/// A walker is hit by the robot when the robot closes on it faster than this at the contact.
constexpr double kClosingMps = 0.02;

fcl::Transform3d robotTransform(const Pose2& X_WB, const drivers::BaseConfig& b) {
  fcl::Transform3d X = fcl::Transform3d::Identity();
  X.linear() = Eigen::AngleAxisd(X_WB.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(X_WB.x, X_WB.y, 0.5 * b.height_m) +
                    X.linear() * Eigen::Vector3d(b.footprint_center_x_m, 0, 0);
  return X;
}
}  // namespace

void Simulator::buildBody() {
  Collision& c = *collision_;
  const BodyOptions& b = options_.body;
  c.tool = std::make_shared<fcl::Boxd>(b.geometry.tool_housing_size_m.x(),
                                       b.geometry.tool_housing_size_m.y(),
                                       b.geometry.tool_housing_size_m.z());
  if (!world_.workpieces.empty()) {
    const Eigen::Vector3d s =
        (world_.workpieces.front().size_m.array() - 2.0 * b.workpiece_skin_m).cwiseMax(1e-4);
    c.workpiece = std::make_shared<fcl::Boxd>(s.x(), s.y(), s.z());
  }
  if (!b.arm) return;
  // Successive joint origins are fixed transforms apart: the links' lengths do not change.
  const std::vector<Eigen::Isometry3d> F = arm_true_.jointFrames(Eigen::VectorXd::Zero(q_.size()));
  const Eigen::Isometry3d X_BE = arm_true_.forward(Eigen::VectorXd::Zero(q_.size()));
  for (std::size_t i = 0; i < F.size(); ++i) {
    const Eigen::Vector3d next = i + 1 < F.size() ? F[i + 1].translation() : X_BE.translation();
    const double len = (next - F[i].translation()).norm();
    c.link_names.push_back("arm link " + std::to_string(i + 1));
    c.links.push_back(len > 1e-6 ? std::make_shared<fcl::Capsuled>(b.geometry.link_radius_m, len)
                                 : nullptr);
    c.reach_m += len;
  }
  c.reach_m += b.geometry.tool_housing_size_m.norm() + b.geometry.link_radius_m;
}

namespace {
/// The pose of an FCL capsule (centred, along its z) from a to b.
fcl::Transform3d segmentTransform(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  fcl::Transform3d X = fcl::Transform3d::Identity();
  X.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), (b - a).normalized())
                   .toRotationMatrix();
  X.translation() = 0.5 * (a + b);
  return X;
}

double distanceToBox(const Eigen::Vector3d& p, const fcl::AABBd& box) {
  return (p.cwiseMax(box.min_).cwiseMin(box.max_) - p).norm();
}
}  // namespace

void Simulator::bodyParts(bool arm_near, std::vector<BodyPart>& parts) const {
  const Collision& c = *collision_;
  parts.push_back({"base", c.robot_geom, robotTransform(X_WB_, base_cfg_)});
  const Eigen::Isometry3d X_WB3 = X_WB_.to3d();
  if (arm_near && !c.links.empty()) {
    const Eigen::VectorXd q = trueAngles(q_link_);
    const std::vector<Eigen::Isometry3d> F = arm_true_.jointFrames(q);
    const Eigen::Isometry3d X_BE = arm_true_.forward(q);
    const Eigen::Isometry3d X_WA = X_WB3 * suspensionTilt(X_BE);  // the tilted arm's base
    const Eigen::Isometry3d X_WE = X_WA * X_BE;
    for (std::size_t i = 0; i < F.size(); ++i) {
      if (!c.links[i]) continue;
      const Eigen::Vector3d a = X_WA * F[i].translation();
      const Eigen::Vector3d b =
          i + 1 < F.size() ? Eigen::Vector3d(X_WA * F[i + 1].translation()) : X_WE.translation();
      parts.push_back({c.link_names[i], c.links[i], segmentTransform(a, b)});
    }
    fcl::Transform3d X_tool = X_WE;
    X_tool.translate(Eigen::Vector3d(0, 0, 0.5 * options_.body.geometry.tool_housing_size_m.z()));
    parts.push_back({"tool", c.tool, X_tool});
  }
  if (c.workpiece && (grasp_.holding || on_deck_)) {
    const Workpiece& wp = world_.workpieces.front();
    fcl::Transform3d X = wp.X_WP;  // the bottom face's centre: the box's centre is half up
    X.translate(Eigen::Vector3d(0, 0, 0.5 * wp.size_m.z()));
    parts.push_back({"workpiece", c.workpiece, X});
  }
}

void Simulator::checkCollision() {
  const Collision& c = *collision_;
  // The arm's parts only where a solid is within the arm's reach of its mount.
  const Eigen::Vector3d p_W_mount = X_WB_.to3d() * p_B_mount_;
  bool arm_near = false;
  for (const fcl::AABBd& box : c.boxes) arm_near |= distanceToBox(p_W_mount, box) < c.reach_m;
  std::vector<BodyPart> parts;
  bodyParts(arm_near, parts);
  for (std::size_t i = 0; i < c.solids.size(); ++i) {
    std::string part;
    Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
    const bool walker = i >= walker_solid0_;
    for (const BodyPart& bp : parts) {
      const fcl::CollisionObjectd robot(bp.geometry, bp.X_W);
      fcl::CollisionRequestd request;
      request.enable_contact = walker && !in_contact_[i];  // where, to tell who closed the gap
      fcl::CollisionResultd result;
      fcl::collide(&robot, c.solids[i].get(), request, result);
      if (result.isCollision()) {
        part = bp.name;
        if (result.numContacts() > 0) p_W = result.getContact(0).pos;
        break;
      }
    }
    const bool now = !part.empty();
    if (now && !in_contact_[i]) {
      const std::string& n = c.names[i];
      Contact contact{t_, n, part};
      if (walker) {
        const auto [robot, person] = closingSpeeds(i, p_W);
        contact.robot_closing_mps = robot;
        contact.walker_closing_mps = person;
        contact.by_robot = robot > kClosingMps && robot >= person;
      }
      contacts_.push_back(contact);
      if (contact.by_robot) {
        ++collisions_;
        if (std::find(collided_with_.begin(), collided_with_.end(), n) == collided_with_.end()) {
          collided_with_.push_back(n);
        }
      } else {
        ++walked_into_;
        walked_into_moving_ += contact.robot_closing_mps > kClosingMps;
      }
    }
    in_contact_[i] = now;
  }
}

std::pair<double, double> Simulator::closingSpeeds(std::size_t i,
                                                   const Eigen::Vector3d& p_W) const {
  // The base's velocity over the last physics step, at the contact point; towards the walker's
  // axis (horizontal).
  const double dt = std::max(1e-9, step_dt_);
  const Eigen::Vector2d v_B((X_WB_.x - X_WB_prev_.x) / dt, (X_WB_.y - X_WB_prev_.y) / dt);
  const double w = wrapAngle(X_WB_.yaw - X_WB_prev_.yaw) / dt;
  const Eigen::Vector2d r(p_W.x() - X_WB_.x, p_W.y() - X_WB_.y);
  const Eigen::Vector2d v_p = v_B + w * Eigen::Vector2d(-r.y(), r.x());
  const Pose2& X_WS = world_.solids[i].X_WS;
  Eigen::Vector2d n(X_WS.x - p_W.x(), X_WS.y - p_W.y());
  if (n.norm() < 1e-6) n = Eigen::Vector2d(X_WS.x - X_WB_.x, X_WS.y - X_WB_.y);
  n.normalize();
  // The walker's own velocity, while it walks.
  const std::size_t k = i - walker_solid0_;
  const Walker& wk = world_.walkers[k];
  Eigen::Vector2d v_w = Eigen::Vector2d::Zero();
  if (walker_start_s_[k]) {
    const double walked = t_ - *walker_start_s_[k];
    const Eigen::Vector2d d = wk.to_W - wk.from_W;
    if (d.norm() > 1e-9 && wk.speed_mps * walked < d.norm()) v_w = wk.speed_mps * d.normalized();
  }
  return {v_p.dot(n), -v_w.dot(n)};
}

void Simulator::stepWalkers() {
  for (std::size_t k = 0; k < world_.walkers.size(); ++k) {
    const Walker& wk = world_.walkers[k];
    if (!walker_start_s_[k]) {
      const bool go = wk.trigger_W ? (Eigen::Vector2d(X_WB_.x, X_WB_.y) - *wk.trigger_W).norm() <=
                                         wk.trigger_radius_m
                                   : t_ >= wk.start_s;
      if (!go) continue;
      walker_start_s_[k] = t_;
    }
    const Eigen::Vector2d p = wk.at(t_ - *walker_start_s_[k]);
    const Eigen::Vector2d d = wk.to_W - wk.from_W;
    const std::size_t i = walker_solid0_ + k;
    world_.solids[i].X_WS = {p.x(), p.y(), std::atan2(d.y(), d.x())};
    fcl::CollisionObjectd& o = *collision_->solids[i];
    o.setTranslation(Eigen::Vector3d(p.x(), p.y(), 0.5 * wk.height_m));
    o.computeAABB();
    collision_->boxes[i] = o.getAABB();
  }
}

std::vector<Eigen::Vector2d> Simulator::walkerPositions() const {
  std::vector<Eigen::Vector2d> out;
  for (std::size_t k = 0; k < world_.walkers.size(); ++k) {
    const Pose2& X = world_.solids[walker_solid0_ + k].X_WS;
    out.emplace_back(X.x, X.y);
  }
  return out;
}

double Simulator::clearance() const {
  const fcl::CollisionObjectd robot(collision_->robot_geom, robotTransform(X_WB_, base_cfg_));
  double best = 1e9;
  for (std::size_t i = 0; i < walker_solid0_; ++i) {  // the solids that stand still
    const auto& s = collision_->solids[i];
    fcl::DistanceRequestd request;
    fcl::DistanceResultd result;
    fcl::distance(&robot, s.get(), request, result);
    best = std::min(best, result.min_distance);
  }
  return best;
}

}  // namespace mmh::sim
