#include "mmh/drivers/arm.hpp"

#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <stdexcept>
#include <string>

#include "mmh/common/geometry.hpp"

namespace mmh::drivers {

struct ArmModel::Chain {
  KDL::Chain chain;
};

namespace {
KDL::Frame toKdl(const Eigen::Isometry3d& X) {
  KDL::Frame f;
  for (int r = 0; r < 3; ++r) {
    f.p(r) = X.translation()(r);
    for (int c = 0; c < 3; ++c) f.M(r, c) = X.linear()(r, c);
  }
  return f;
}
Eigen::Isometry3d fromKdl(const KDL::Frame& f) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    X.translation()(r) = f.p(r);
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = f.M(r, c);
  }
  return X;
}
}  // namespace

ArmModel::ArmModel() : chain_(std::make_unique<Chain>()) {}
ArmModel::~ArmModel() = default;
ArmModel::ArmModel(const ArmModel& o)
    : chain_(std::make_unique<Chain>(*o.chain_)),
      X_EC_(o.X_EC_),
      lower_(o.lower_),
      upper_(o.upper_),
      max_speed_(o.max_speed_),
      named_(o.named_) {}
ArmModel& ArmModel::operator=(const ArmModel& o) {
  if (this != &o) {
    ArmModel copy(o);
    *this = std::move(copy);
  }
  return *this;
}
ArmModel::ArmModel(ArmModel&&) noexcept = default;
ArmModel& ArmModel::operator=(ArmModel&&) noexcept = default;

namespace {

Eigen::Isometry3d fromUrdf(const urdf::Pose& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  X.linear() =
      Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).toRotationMatrix();
  return X;
}

/// The joints from `base` down to `tip` (parent first); InputError naming `key` when the links
/// are not in the model or `tip` is not below `base`.
std::vector<urdf::JointConstSharedPtr> urdfPath(const urdf::ModelInterface& model,
                                                const std::string& base, const std::string& tip,
                                                const ConfigNode& node, const std::string& key) {
  if (!model.getLink(base)) node.fail(key, "no link '" + base + "' in the URDF");
  urdf::LinkConstSharedPtr link = model.getLink(tip);
  if (!link) node.fail(key, "no link '" + tip + "' in the URDF");
  std::vector<urdf::JointConstSharedPtr> path;
  while (link->name != base) {
    if (!link->parent_joint) node.fail(key, "'" + tip + "' is not below '" + base + "'");
    path.push_back(link->parent_joint);
    link = model.getLink(link->parent_joint->parent_link_name);
  }
  std::reverse(path.begin(), path.end());
  return path;
}

/// The fixed transform from link `from` to link `to` below it (fixed joints only).
Eigen::Isometry3d urdfFixed(const urdf::ModelInterface& model, const std::string& from,
                            const std::string& to, const ConfigNode& node, const std::string& key) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (const auto& j : urdfPath(model, from, to, node, key)) {
    if (j->type != urdf::Joint::FIXED) {
      node.fail(key, "joint '" + j->name + "' between '" + from + "' and '" + to +
                         "' moves (a fixed mount is asked for)");
    }
    X = X * fromUrdf(j->parent_to_joint_origin_transform);
  }
  return X;
}

urdf::ModelInterfaceSharedPtr readUrdf(const ConfigNode& node) {
  const std::string path = node.pathOf("urdf");
  std::ifstream in(path);
  if (!in) node.fail("urdf", path + ": cannot open file");
  const std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  if (!model) node.fail("urdf", path + ": not a valid URDF (check_urdf says why)");
  return model;
}

}  // namespace

ArmModel ArmModel::loadUrdfChain(const ConfigNode& node) {
  const urdf::ModelInterfaceSharedPtr model = readUrdf(node);
  const std::string base = node.string("base_link"), tip = node.string("tip_link");
  ArmModel m;
  Eigen::Isometry3d fixed = Eigen::Isometry3d::Identity();  // since the last moving joint
  bool first = true;
  std::vector<double> lower, upper, speed;
  for (const auto& j : urdfPath(*model, base, tip, node, "tip_link")) {
    const Eigen::Isometry3d origin = fromUrdf(j->parent_to_joint_origin_transform);
    if (j->type == urdf::Joint::FIXED) {
      fixed = fixed * origin;
      continue;
    }
    if (j->type != urdf::Joint::REVOLUTE) {
      node.fail("tip_link", "joint '" + j->name + "' is not revolute or fixed (mmh's arm turns)");
    }
    const Eigen::Vector3d axis(j->axis.x, j->axis.y, j->axis.z);
    int k = -1;
    for (int a = 0; a < 3; ++a) {
      if ((axis - Eigen::Vector3d::Unit(a)).norm() < 1e-9) k = a;
    }
    if (k < 0) {
      node.fail("tip_link", "joint '" + j->name +
                                "': the axis must be +x, +y or +z of its frame (turn the joint's "
                                "origin so that it is)");
    }
    if (!j->limits || j->limits->upper <= j->limits->lower || j->limits->velocity <= 0.0) {
      node.fail("tip_link", "joint '" + j->name + "' needs limits (lower < upper, velocity > 0)");
    }
    // The fixed joints before a moving one fold into its origin (the first's: the mount).
    if (first) {
      m.chain_->chain.addSegment(KDL::Segment("mount", KDL::Joint(KDL::Joint::None), toKdl(fixed)));
      fixed = Eigen::Isometry3d::Identity();
      first = false;
    }
    m.chain_->chain.addSegment(
        KDL::Segment(j->name + "_origin", KDL::Joint(KDL::Joint::None), toKdl(fixed * origin)));
    const auto type = k == 0 ? KDL::Joint::RotX : k == 1 ? KDL::Joint::RotY : KDL::Joint::RotZ;
    m.chain_->chain.addSegment(KDL::Segment(j->name, KDL::Joint(j->name, type)));
    fixed = Eigen::Isometry3d::Identity();
    lower.push_back(j->limits->lower);
    upper.push_back(j->limits->upper);
    speed.push_back(j->limits->velocity);
  }
  if (first) node.fail("tip_link", "no moving joint between '" + base + "' and '" + tip + "'");
  m.chain_->chain.addSegment(KDL::Segment("flange", KDL::Joint(KDL::Joint::None), toKdl(fixed)));
  const int n = static_cast<int>(lower.size());
  m.lower_ = Eigen::Map<Eigen::VectorXd>(lower.data(), n);
  m.upper_ = Eigen::Map<Eigen::VectorXd>(upper.data(), n);
  m.max_speed_ = Eigen::Map<Eigen::VectorXd>(speed.data(), n);
  m.X_EC_ = urdfFixed(*model, tip, node.string("camera_link"), node, "camera_link");
  return m;
}

namespace {
/// The gripper's tool point from the arm's URDF: the fixed transform from tip_link to tool_link.
Eigen::Isometry3d urdfToolPoint(const ConfigNode& arm, const ConfigNode& gripper) {
  const urdf::ModelInterfaceSharedPtr model = readUrdf(arm);
  return urdfFixed(*model, arm.string("tip_link"), gripper.string("tool_link"), gripper,
                   "tool_link");
}
}  // namespace

ArmModel ArmModel::load(const ConfigNode& node) {
  if (node.has("urdf")) {
    ArmModel m = loadUrdfChain(node);
    m.readNamedPoses(node);
    return m;
  }
  ArmModel m;
  m.chain_->chain.addSegment(
      KDL::Segment("mount", KDL::Joint(KDL::Joint::None), toKdl(node.pose("mount"))));
  const auto joints = node.list("joints");
  if (joints.empty()) node.fail("joints", "needs at least one joint");
  const int n = static_cast<int>(joints.size());
  m.lower_.resize(n);
  m.upper_.resize(n);
  m.max_speed_.resize(n);
  for (int i = 0; i < n; ++i) {
    const ConfigNode& j = joints[i];
    const std::string name = j.string("name");
    const std::string axis = j.choice("axis", {"x", "y", "z"});
    const auto type = axis == "x"   ? KDL::Joint::RotX
                      : axis == "y" ? KDL::Joint::RotY
                                    : KDL::Joint::RotZ;
    m.chain_->chain.addSegment(
        KDL::Segment(name + "_origin", KDL::Joint(KDL::Joint::None), toKdl(j.pose("origin"))));
    m.chain_->chain.addSegment(KDL::Segment(name, KDL::Joint(name, type)));
    const auto lim = j.numbers("limits_deg", 2, -360.0, 360.0);
    if (lim[1] <= lim[0]) j.fail("limits_deg", "upper limit must exceed lower limit");
    m.lower_[i] = deg2rad(lim[0]);
    m.upper_[i] = deg2rad(lim[1]);
    m.max_speed_[i] = deg2rad(j.number("max_speed_deg_s", 0.1, 1000.0));
  }
  m.chain_->chain.addSegment(
      KDL::Segment("flange", KDL::Joint(KDL::Joint::None), toKdl(node.pose("flange"))));
  m.X_EC_ = node.pose("camera_mount");
  m.readNamedPoses(node);
  return m;
}

void ArmModel::readNamedPoses(const ConfigNode& node) {
  ArmModel& m = *this;
  const int n = dof();
  const ConfigNode named = node.child("named_poses");
  for (const char* pose_name : {"navigate"}) {
    if (!named.has(pose_name)) named.fail(pose_name, "missing required named pose");
  }
  for (const std::string& key : named.keys()) {
    const auto q = named.numbers(key, n, -360.0, 360.0);
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) {
      v[i] = deg2rad(q[i]);
      if (v[i] < m.lower_[i] - 1e-9 || v[i] > m.upper_[i] + 1e-9) {
        named.fail(key, "joint " + std::to_string(i + 1) + " outside its limits");
      }
    }
    m.named_[key] = v;
  }
}

int ArmModel::dof() const { return static_cast<int>(chain_->chain.getNrOfJoints()); }

void ArmModel::checkSize(const Eigen::VectorXd& q, const char* what) const {
  if (q.size() != dof()) {
    throw std::invalid_argument(std::string(what) + ": joint vector has " +
                                std::to_string(q.size()) + " values, the arm has " +
                                std::to_string(dof()) + " joints");
  }
}

Eigen::Isometry3d ArmModel::forward(const Eigen::VectorXd& q) const {
  checkSize(q, "ArmModel::forward");
  KDL::ChainFkSolverPos_recursive fk(chain_->chain);
  KDL::JntArray jq(chain_->chain.getNrOfJoints());
  for (unsigned i = 0; i < jq.rows(); ++i) jq(i) = q[i];
  KDL::Frame f;
  fk.JntToCart(jq, f);
  return fromKdl(f);
}

std::optional<Eigen::VectorXd> ArmModel::inverse(const Eigen::Isometry3d& X_BE,
                                                 const Eigen::VectorXd& q_seed) const {
  checkSize(q_seed, "ArmModel::inverse");
  const KDL::Chain& chain = chain_->chain;
  const unsigned n = chain.getNrOfJoints();
  KDL::JntArray lo(n), hi(n), seed(n), out(n);
  for (unsigned i = 0; i < n; ++i) {
    lo(i) = lower_[i];
    hi(i) = upper_[i];
    seed(i) = std::clamp(q_seed[i], lower_[i], upper_[i]);
  }
  const KDL::Frame target = toKdl(X_BE);
  const auto accept = [&](const KDL::JntArray& q) -> std::optional<Eigen::VectorXd> {
    Eigen::VectorXd v(n);
    for (unsigned i = 0; i < n; ++i) {
      // Revolute joints: of the solution's angle plus whole turns, the one within the limits
      // nearest the seed.
      double best = 0.0, best_d = 1e9;
      for (int turns = -2; turns <= 2; ++turns) {
        const double a = q(i) + 2 * kPi * turns;
        if (a < lower_[i] - 1e-9 || a > upper_[i] + 1e-9) continue;
        if (std::abs(a - seed(i)) < best_d) best = a, best_d = std::abs(a - seed(i));
      }
      if (best_d > 1e8) return std::nullopt;
      v[i] = std::clamp(best, lower_[i], upper_[i]);
    }
    const Eigen::Isometry3d X = forward(v);
    const double dp = (X.translation() - X_BE.translation()).norm();
    const double da = Eigen::AngleAxisd(X.linear().transpose() * X_BE.linear()).angle();
    if (dp > 1e-4 || da > deg2rad(0.01)) return std::nullopt;
    return v;
  };
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainIkSolverVel_pinv vel(chain);
  KDL::ChainIkSolverPos_NR_JL nr(chain, lo, hi, fk, vel, 500, 1e-9);
  nr.CartToJnt(seed, target, out);  // the pose check below decides, not the return code
  if (auto v = accept(out)) return v;
  KDL::ChainIkSolverPos_LMA lma(chain, 1e-9, 1000);
  KDL::JntArray middle(n);
  for (unsigned i = 0; i < n; ++i) middle(i) = 0.5 * (lo(i) + hi(i));
  for (const KDL::JntArray* start : {&seed, &middle}) {
    lma.CartToJnt(*start, target, out);
    if (auto v = accept(out)) return v;
  }
  // Near a singularity (a wrist stretched straight) both can stall: seeds nudged off it.
  for (int k = 1; k <= 6; ++k) {
    KDL::JntArray nudged = seed;
    for (unsigned i = 0; i < n; ++i) {
      const double d = 0.05 * k * ((i + static_cast<unsigned>(k)) % 2 == 0 ? 1.0 : -1.0);
      nudged(i) = std::clamp(seed(i) + d, lo(i), hi(i));
    }
    nr.CartToJnt(nudged, target, out);
    if (auto v = accept(out)) return v;
    lma.CartToJnt(nudged, target, out);
    if (auto v = accept(out)) return v;
  }
  return std::nullopt;
}

std::vector<Eigen::Isometry3d> ArmModel::jointFrames(const Eigen::VectorXd& q) const {
  checkSize(q, "ArmModel::jointFrames");
  const KDL::Chain& chain = chain_->chain;
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::JntArray jq(chain.getNrOfJoints());
  for (unsigned i = 0; i < jq.rows(); ++i) jq(i) = q[i];
  std::vector<Eigen::Isometry3d> out;
  for (unsigned s = 0; s < chain.getNrOfSegments(); ++s) {
    if (chain.getSegment(s).getJoint().getType() == KDL::Joint::None) continue;
    // The frame at the segment's root: the tip of the one before it (the joint turns about it).
    KDL::Frame f = KDL::Frame::Identity();
    if (s > 0) fk.JntToCart(jq, f, static_cast<int>(s));
    out.push_back(fromKdl(f));
  }
  return out;
}

std::vector<int> ArmModel::axes() const {
  std::vector<int> out;
  for (const KDL::Segment& s : chain_->chain.segments) {
    switch (s.getJoint().getType()) {
      case KDL::Joint::RotX:
        out.push_back(0);
        break;
      case KDL::Joint::RotY:
        out.push_back(1);
        break;
      case KDL::Joint::RotZ:
        out.push_back(2);
        break;
      default:
        break;
    }
  }
  return out;
}

ArmModel ArmModel::withLinkLengthErrors(const std::vector<double>& length_error_m) const {
  if (static_cast<int>(length_error_m.size()) != dof()) {
    throw std::invalid_argument(
        "ArmModel::withLinkLengthErrors: " + std::to_string(length_error_m.size()) +
        " errors for " + std::to_string(dof()) + " joints");
  }
  ArmModel m(*this);
  KDL::Chain chain;
  const auto& segs = chain_->chain.segments;
  std::size_t joint = 0;
  for (std::size_t s = 0; s < segs.size(); ++s) {
    KDL::Frame f = segs[s].getFrameToTip();
    // The fixed origin segment right before a joint carries that joint's offset.
    const bool origin = segs[s].getJoint().getType() == KDL::Joint::None && s + 1 < segs.size() &&
                        segs[s + 1].getJoint().getType() != KDL::Joint::None;
    if (origin) {
      const double len = f.p.Norm();
      if (len > 1e-9) f.p = f.p * ((len + length_error_m[joint]) / len);
      ++joint;
    }
    chain.addSegment(KDL::Segment(segs[s].getName(), segs[s].getJoint(), f));
  }
  m.chain_->chain = chain;
  return m;
}

Eigen::VectorXd ArmModel::namedPose(const std::string& name) const {
  const auto it = named_.find(name);
  if (it == named_.end()) throw InputError("arm: unknown named pose '" + name + "'");
  return it->second;
}

GripperConfig loadGripperConfig(const ConfigNode& node) {
  GripperConfig g;
  // The tool point from the URDF's tool_link (loadRobotFile), else the pose given here.
  if (!node.has("tool_link")) g.X_EG = node.pose("tcp");
  g.max_opening_m = node.number("max_opening_m", 0.001, 1.0);
  g.close_time_s = node.number("close_time_s", 0.0, 10.0);
  if (node.has("fingers")) {
    const ConfigNode f = node.child("fingers");
    const auto size = f.numbers("size_m", 3, 0.001, 0.5);
    g.finger_size_m = {size[0], size[1], size[2]};
    g.finger_tip_m = f.number("tip_m", -0.2, 0.2);
  }
  return g;
}

std::array<GripperConfig::FingerBox, 2> GripperConfig::fingers(double opening_m) const {
  std::array<FingerBox, 2> out;
  const double half = 0.5 * std::max(0.0, opening_m) + 0.5 * finger_size_m.x();
  for (int i = 0; i < 2; ++i) {
    out[static_cast<std::size_t>(i)].X_GF =
        Eigen::Translation3d(i == 0 ? half : -half, 0.0, finger_tip_m - finger_size_m.z()) *
        Eigen::Isometry3d::Identity();
    out[static_cast<std::size_t>(i)].size_m = finger_size_m;
  }
  return out;
}

const char* toString(GripperState s) {
  switch (s) {
    case GripperState::kOpen:
      return "open";
    case GripperState::kMoving:
      return "moving";
    case GripperState::kClosed:
      return "closed";
    case GripperState::kHolding:
      return "holding";
  }
  return "?";
}

RobotDescription loadRobotFile(const std::string& path) {
  const ConfigNode root = ConfigNode::loadFile(path);
  RobotDescription r;
  r.base = loadBaseConfig(root.child("base"));
  r.arm = ArmModel::load(root.child("arm"));
  r.gripper = loadGripperConfig(root.child("gripper"));
  if (root.child("gripper").has("tool_link")) {
    if (!root.child("arm").has("urdf")) {
      root.child("gripper").fail("tool_link", "needs the arm from a URDF (arm.urdf)");
    }
    r.gripper.X_EG = urdfToolPoint(root.child("arm"), root.child("gripper"));
  }
  if (root.has("body")) {
    const ConfigNode b = root.child("body");
    r.body.link_radius_m = b.number("link_radius_m", 0.0, 0.5);
    const auto h = b.numbers("tool_housing_size_m", 3, 0.0, 1.0);
    r.body.tool_housing_size_m = {h[0], h[1], h[2]};
  }
  root.finish();
  return r;
}

}  // namespace mmh::drivers
