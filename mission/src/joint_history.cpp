#include "mmh/mission/joint_history.hpp"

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

}  // namespace mmh::mission
