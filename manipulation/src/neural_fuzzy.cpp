#include "mmh/manipulation/neural_fuzzy.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mmh::manipulation {

std::string NeuralFuzzyOptions::validate() const {
  if (sets < 3 || sets % 2 == 0) return "sets must be odd and at least 3";
  if (!(input_scale > 0.0)) return "input_scale must be positive";
  if (plant_gain == 0.0 || !std::isfinite(plant_gain)) return "plant_gain must be finite, not 0";
  if (!(initial_step > 0.0 && initial_step <= 1.0)) return "initial_step must be in (0, 1]";
  if (!(learning_rate >= 0.0 && learning_rate <= 1.0)) return "learning_rate must be in [0, 1]";
  if (!(max_output > 0.0)) return "max_output must be positive";
  if (!(dead_zone >= 0.0)) return "dead_zone must not be negative";
  if (!(bound_factor >= 1.0)) return "bound_factor must be at least 1";
  return {};
}

NeuralFuzzyController::NeuralFuzzyController(const NeuralFuzzyOptions& options) : o_(options) {
  if (const std::string e = o_.validate(); !e.empty()) {
    throw std::invalid_argument("NeuralFuzzyController: " + e);
  }
  const int n = o_.sets;
  for (int i = 0; i < n; ++i) {
    const double c = -1.0 + 2.0 * i / (n - 1);
    c_.push_back(c);
    // The rule's motion removes initial_step of its centre's error on the nominal plant.
    w_.push_back(o_.initial_step * c * o_.input_scale / o_.plant_gain);
  }
}

std::vector<double> NeuralFuzzyController::memberships(double error) const {
  const double x = std::clamp(error / o_.input_scale, -1.0, 1.0);
  const double width = c_[1] - c_[0];
  std::vector<double> mu(c_.size(), 0.0);
  for (std::size_t i = 0; i < c_.size(); ++i) {
    mu[i] = std::max(0.0, 1.0 - std::abs(x - c_[i]) / width);
  }
  return mu;
}

double NeuralFuzzyController::infer(double error) {
  last_mu_ = memberships(error);
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < c_.size(); ++i) {
    num += last_mu_[i] * w_[i];
    den += last_mu_[i];
  }
  // Beyond the outer centres the error is clamped: the outer rule's motion, no extrapolation.
  return std::clamp(num / den, -o_.max_output, o_.max_output);
}

void NeuralFuzzyController::learn(double error_after) {
  if (!learning_ || last_mu_.empty() || std::abs(error_after) <= o_.dead_zone) return;
  for (std::size_t i = 0; i < c_.size(); ++i) {
    w_[i] += o_.learning_rate * error_after * last_mu_[i] / o_.plant_gain;
    const double w0 = o_.initial_step * c_[i] * o_.input_scale / o_.plant_gain;
    const double lo = std::min(w0 / o_.bound_factor, w0 * o_.bound_factor);
    const double hi = std::max(w0 / o_.bound_factor, w0 * o_.bound_factor);
    w_[i] = std::clamp(w_[i], lo, hi);
  }
}

}  // namespace mmh::manipulation
