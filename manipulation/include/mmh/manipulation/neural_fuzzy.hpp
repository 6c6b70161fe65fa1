#pragma once

#include <string>
#include <vector>

namespace mmh::manipulation {

/// One of the six neural fuzzy controllers of §IV: one image-feature error in, one degree of
/// freedom of the camera's motion out (in the camera frame).
///
/// Inference (zero-order Takagi-Sugeno): the error, divided by `input_scale` and clamped to
/// [-1, 1], is fuzzified by `sets` triangular sets with centres evenly spread over [-1, 1] (a
/// partition of unity: at most two sets fire, their grades sum to 1); rule i says "if the error is
/// A_i then the motion is w_i"; the output is sum(mu_i w_i) / sum(mu_i).
///
/// Learning (the paper's back-propagation, consequents only): after the move, the error e' that
/// is left is observed. With the nominal plant e' = e - G u (G: feature change per unit of motion,
/// from the nominal camera model), the gradient of E = e'^2 / 2 with respect to w_i is
/// -G e' mu_i; each consequent steps along it, scaled by 1/G^2 so that the learning rate is
/// dimensionless: w_i += eta e' mu_i / G. A plant that moves the feature less than nominal (a
/// hand-eye error, a wrong depth) leaves e' of the sign of e, and the rules that fired grow.
/// Residuals within `dead_zone` teach nothing, and each consequent stays within a factor
/// `bound_factor` of its initial value (the projection of adaptive control).
struct NeuralFuzzyOptions {
  int sets = 7;               ///< triangular input sets (odd: one is centred on zero error)
  double input_scale = 1.0;   ///< the error at which the outer sets saturate (feature units)
  double plant_gain = 1.0;    ///< G: nominal feature change per unit of output
  double initial_step = 0.6;  ///< initial consequents: this share of the error removed per step
  double learning_rate = 0.5;
  double max_output = 1e9;  ///< |output| clamp (the arm's step limit)
  /// Errors left within this are noise (or another controller's doing): no learning from them.
  double dead_zone = 0.0;
  /// Each consequent stays within [1/k, k] times its initial value (its sign kept; the rule for
  /// zero error keeps zero motion): a bounded adaptation cannot turn a controller round.
  double bound_factor = 4.0;

  std::string validate() const;
};

class NeuralFuzzyController {
 public:
  explicit NeuralFuzzyController(const NeuralFuzzyOptions& options);

  /// The motion for this error; remembers the rules' grades for learn().
  double infer(double error);
  /// One back-propagation step on the consequents from the error left after the last infer()'s
  /// motion; a no-op before the first infer() or when learning is off.
  void learn(double error_after);

  /// Grades of the rules for an error (a partition of unity).
  std::vector<double> memberships(double error) const;
  const std::vector<double>& consequents() const { return w_; }
  const std::vector<double>& centres() const { return c_; }
  void setLearning(bool on) { learning_ = on; }
  bool learning() const { return learning_; }

 private:
  NeuralFuzzyOptions o_;
  std::vector<double> c_, w_, last_mu_;
  bool learning_ = true;
};

}  // namespace mmh::manipulation
