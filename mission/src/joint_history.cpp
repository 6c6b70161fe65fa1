#include "mmh/mission/joint_history.hpp"

#include "mmh/common/geometry.hpp"

namespace mmh::mission {

namespace {
constexpr std::size_t kJointHistory = 64;
}  // namespace

void JointHistory::add(const drivers::JointState& s) {
  if (!states_.empty() && s.stamp_s <= states_.back().stamp_s) states_.pop_back();
  states_.push_back(s);
  while (states_.size() > kJointHistory) states_.pop_front();
}

std::optional<Eigen::VectorXd> JointHistory::at(double t_s) const {
  if (states_.empty()) return std::nullopt;
  if (t_s <= states_.front().stamp_s) return states_.front().q;
  for (std::size_t i = 1; i < states_.size(); ++i) {
    const auto& a = states_[i - 1];
    const auto& b = states_[i];
    if (t_s <= b.stamp_s) {
      const double w = (t_s - a.stamp_s) / (b.stamp_s - a.stamp_s);
      return Eigen::VectorXd((1.0 - w) * a.q + w * b.q);
    }
  }
  return states_.back().q;
}

std::optional<Eigen::VectorXd> JointHistory::rateAt(double t_s) const {
  if (states_.size() < 2) return std::nullopt;
  std::size_t i = 1;
  while (i + 1 < states_.size() && states_[i].stamp_s < t_s) ++i;
  const auto& a = states_[i - 1];
  const auto& b = states_[i];
  return Eigen::VectorXd((b.q - a.q) / (b.stamp_s - a.stamp_s));
}

void PoseHistory::add(const drivers::Odometry& odom) {
  if (!readings_.empty() && odom.stamp_s <= readings_.back().stamp_s) readings_.pop_back();
  readings_.push_back(odom);
  while (readings_.size() > kJointHistory) readings_.pop_front();
}

std::optional<Pose2> PoseHistory::at(double t_s) const {
  if (readings_.empty()) return std::nullopt;
  if (t_s <= readings_.front().stamp_s) return readings_.front().X_OB;
  for (std::size_t i = 1; i < readings_.size(); ++i) {
    const drivers::Odometry& a = readings_[i - 1];
    const drivers::Odometry& b = readings_[i];
    if (t_s <= b.stamp_s) {
      const double w = (t_s - a.stamp_s) / (b.stamp_s - a.stamp_s);
      return Pose2{a.X_OB.x + w * (b.X_OB.x - a.X_OB.x), a.X_OB.y + w * (b.X_OB.y - a.X_OB.y),
                   wrapAngle(a.X_OB.yaw + w * wrapAngle(b.X_OB.yaw - a.X_OB.yaw))};
    }
  }
  return readings_.back().X_OB;
}

}  // namespace mmh::mission
