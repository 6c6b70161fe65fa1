#include "mmh/navigation/steering.hpp"

#include <gtest/gtest.h>

#include "mmh/common/geometry.hpp"

namespace mmh::navigation {
namespace {

SteeringOptions opts() {
  SteeringOptions o;
  o.d_max_m = 0.3;
  o.steer_max_rad = deg2rad(40);
  o.steer_gamma = 2.0;
  o.v_max_mps = 0.4;
  o.v_min_mps = 0.05;
  o.speed_gamma = 2.0;
  return o;
}

TEST(Steering, Eq6HandValues) {
  const auto o = opts();
  // d = 0.15 (half of d_max), gamma 2: -theta_err - 40 deg * 0.25 = -theta_err - 10 deg.
  EXPECT_NEAR(steeringAngle(0.15, deg2rad(5), o), deg2rad(-15), 1e-12);
  EXPECT_NEAR(steeringAngle(-0.15, deg2rad(5), o), deg2rad(5), 1e-12);
  EXPECT_NEAR(steeringAngle(0.0, deg2rad(-7), o), deg2rad(7), 1e-12);
}

TEST(Steering, Eq6SaturatesAtDmax) {
  const auto o = opts();
  EXPECT_NEAR(steeringAngle(0.2999999, 0, o), -deg2rad(40) * std::pow(0.2999999 / 0.3, 2), 1e-12);
  EXPECT_NEAR(steeringAngle(0.3, 0, o), -deg2rad(40), 1e-12);
  EXPECT_NEAR(steeringAngle(5.0, 0, o), -deg2rad(40), 1e-12);
  EXPECT_NEAR(steeringAngle(-5.0, deg2rad(10), o), deg2rad(30), 1e-12);
}

TEST(Steering, Eq7HandValuesAndSaturation) {
  const auto o = opts();
  EXPECT_NEAR(headingSpeed(0.0, o), 0.4, 1e-12);
  // Half the maximum steering: (0.35) (0.5)^2 + 0.05 = 0.1375.
  EXPECT_NEAR(headingSpeed(deg2rad(20), o), 0.1375, 1e-12);
  EXPECT_NEAR(headingSpeed(deg2rad(-20), o), 0.1375, 1e-12);
  EXPECT_NEAR(headingSpeed(deg2rad(40), o), 0.05, 1e-12);
  EXPECT_NEAR(headingSpeed(deg2rad(80), o), 0.05, 1e-12);
  EXPECT_GT(headingSpeed(deg2rad(39.99), o), 0.05);
}

TEST(Steering, TurnRateIsClamped) {
  auto o = opts();
  o.turn_gain_per_s = 2.0;
  o.omega_max_radps = 0.5;
  EXPECT_NEAR(turnRate(0.1, o), 0.2, 1e-12);
  EXPECT_NEAR(turnRate(1.0, o), 0.5, 1e-12);
  EXPECT_NEAR(turnRate(-1.0, o), -0.5, 1e-12);
}

}  // namespace
}  // namespace mmh::navigation
