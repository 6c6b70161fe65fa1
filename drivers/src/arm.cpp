#include "mmh/drivers/arm.hpp"

#include <algorithm>
#include <cmath>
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

ArmModel ArmModel::load(const ConfigNode& node) {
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
  return m;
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
  g.X_EG = node.pose("tcp");
  g.max_opening_m = node.number("max_opening_m", 0.001, 1.0);
  g.close_time_s = node.number("close_time_s", 0.0, 10.0);
  return g;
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
