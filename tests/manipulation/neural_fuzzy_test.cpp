#include "mmh/manipulation/neural_fuzzy.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace mmh::manipulation {
namespace {

NeuralFuzzyOptions handOptions() {
  NeuralFuzzyOptions o;
  o.sets = 5;  // centres -1, -0.5, 0, 0.5, 1
  o.input_scale = 2.0;
  o.plant_gain = 0.5;
  o.initial_step = 0.6;  // consequents 0.6 c 2 / 0.5 = 2.4 c
  o.learning_rate = 0.5;
  return o;
}

TEST(NeuralFuzzy, InferenceMatchesHandComputedRuleOutputs) {
  NeuralFuzzyController c(handOptions());
  ASSERT_EQ(c.consequents().size(), 5u);
  const double w[5] = {-2.4, -1.2, 0.0, 1.2, 2.4};
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(c.consequents()[i], w[i], 1e-12);
  // e = 0.7: x = 0.35, between the sets at 0 (grade 1 - 0.35/0.5 = 0.3) and 0.5 (0.7).
  const auto mu = c.memberships(0.7);
  EXPECT_NEAR(mu[2], 0.3, 1e-12);
  EXPECT_NEAR(mu[3], 0.7, 1e-12);
  EXPECT_NEAR(mu[0] + mu[1] + mu[4], 0.0, 1e-12);
  EXPECT_NEAR(c.infer(0.7), 0.3 * 0.0 + 0.7 * 1.2, 1e-12);
  // On a centre only its rule fires; beyond the outer one the error is clamped.
  EXPECT_NEAR(c.infer(-1.0), -1.2, 1e-12);
  EXPECT_NEAR(c.infer(50.0), 2.4, 1e-12);
  EXPECT_NEAR(c.infer(0.0), 0.0, 1e-12);
}

TEST(NeuralFuzzy, OneBackPropagationStepMatchesTheHandComputedUpdate) {
  NeuralFuzzyController c(handOptions());
  c.infer(0.7);  // grades 0.3 (rule 2) and 0.7 (rule 3)
  c.learn(0.2);  // 0.2 left: w_i += 0.5 * 0.2 * mu_i / 0.5 = 0.2 mu_i
  EXPECT_NEAR(c.consequents()[3], 1.2 + 0.14, 1e-12);
  // The zero-error rule's 0 + 0.06 is projected back onto its bound: no error, no motion.
  EXPECT_NEAR(c.consequents()[2], 0.0, 1e-12);
  EXPECT_NEAR(c.consequents()[1], -1.2, 1e-12);  // rules that did not fire are untouched
  EXPECT_NEAR(c.infer(0.7), 0.3 * 0.0 + 0.7 * 1.34, 1e-12);
}

TEST(NeuralFuzzy, ConsequentsStayWithinTheirBoundsAndResidualsInTheDeadZoneTeachNothing) {
  NeuralFuzzyOptions o = handOptions();
  o.dead_zone = 0.05;
  NeuralFuzzyController c(o);
  c.infer(1.0);   // only the rule at 0.5 fires
  c.learn(0.04);  // within the dead zone
  EXPECT_NEAR(c.consequents()[3], 1.2, 1e-12);
  for (int k = 0; k < 100; ++k) {
    c.infer(1.0);
    c.learn(5.0);  // a plant that never moves: the rule would grow without bound
  }
  EXPECT_NEAR(c.consequents()[3], 4.0 * 1.2, 1e-12);
}

TEST(NeuralFuzzy, LearningCompensatesAPlantWeakerThanNominal) {
  // The plant moves the feature by 0.2 per unit where the controller was told 0.5 (a hand-eye
  // error, a wrong depth): e' = e - 0.2 u. With the consequents tuned online the error falls
  // below 1% of its start in fewer steps than without.
  const auto stepsTo1Percent = [](bool learn) {
    NeuralFuzzyController c(handOptions());
    c.setLearning(learn);
    double e = 1.5;
    for (int k = 1; k <= 200; ++k) {
      e -= 0.2 * c.infer(e);
      c.learn(e);
      if (std::abs(e) < 0.015) return k;
    }
    return 1000;
  };
  const int with = stepsTo1Percent(true), without = stepsTo1Percent(false);
  EXPECT_LT(with, without);
  EXPECT_LE(4 * with, 3 * without);  // a quarter fewer steps at least (here 12 against 17)
  RecordProperty("steps_with_learning", with);
  RecordProperty("steps_without_learning", without);
}

TEST(NeuralFuzzy, LearningOffLeavesTheConsequents) {
  NeuralFuzzyController c(handOptions());
  c.setLearning(false);
  c.infer(0.7);
  c.learn(0.5);
  EXPECT_NEAR(c.consequents()[3], 1.2, 1e-12);
}

TEST(NeuralFuzzy, BadOptionsAreRefused) {
  NeuralFuzzyOptions o = handOptions();
  o.sets = 4;
  EXPECT_THROW(NeuralFuzzyController{o}, std::invalid_argument);
  o = handOptions();
  o.plant_gain = 0.0;
  EXPECT_THROW(NeuralFuzzyController{o}, std::invalid_argument);
}

}  // namespace
}  // namespace mmh::manipulation
