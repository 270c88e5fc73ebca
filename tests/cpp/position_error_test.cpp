// Gauss–Markov and common-mode position error (docs/sensors.md) through the public API: the
// paper's white noise untouched when the model is off, a common-only error invisible to the
// formation, the realization fixed by (seed, run), and the analytic covariance's closed-form
// property that the common part does not reach the slot errors.
#include <gtest/gtest.h>

#include <cmath>

#include "formation_test_support.hpp"
#include "uavform/noise_covariance.hpp"
#include "uavform/simulation.hpp"

using namespace uavform;

namespace {

ScenarioSpec noisy(SimPlant plant, double duration) {
  ScenarioSpec s = test::four_uav_formation(plant);
  s.duration = duration;
  s.noise.position_std = 1.0;
  return s;
}

}  // namespace

TEST(PositionError, WhiteWithoutCommonPartIgnoresCorrelationTime) {
  ScenarioSpec s = noisy(SimPlant::kLinear, 20.0);
  const SimulationOutput a = simulate(s, 4);
  s.noise.correlation_time = 3.0;  // unused by white noise
  const SimulationOutput b = simulate(s, 4);
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.formation_error, b.formation_error);
}

TEST(PositionError, CommonOnlyErrorIsInvisibleToTheFormation) {
  ScenarioSpec s = noisy(SimPlant::kLinear, 100.0);
  s.noise.position_std = 0.0;
  const SimulationOutput quiet = simulate(s, 2);
  s.noise.position_std = 2.0;
  s.noise.model = NoiseModel::kGaussMarkov;
  s.noise.correlation_time = 30.0;
  s.noise.common_fraction = 1.0;
  const SimulationOutput common = simulate(s, 2);
  ASSERT_FALSE(common.diverged);
  EXPECT_LT((common.formation_error - quiet.formation_error).cwiseAbs().maxCoeff(), 1e-9);
  s.noise.common_fraction = 0.5;
  const SimulationOutput half = simulate(s, 2);
  EXPECT_GT((half.formation_error - quiet.formation_error).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(PositionError, RealizationDependsOnlyOnSeedAndRun) {
  ScenarioSpec s = noisy(SimPlant::kPointMass, 30.0);
  s.noise.model = NoiseModel::kGaussMarkov;
  s.noise.common_fraction = 0.3;
  const SimulationOutput a = simulate(s, 7, 3), b = simulate(s, 7, 3), c = simulate(s, 7, 4);
  EXPECT_EQ(a.position, b.position);
  EXPECT_NE(a.position, c.position);
}

TEST(PositionError, CommonPartAddsNothingToTheSlotCovariance) {
  // Linearized loop: c σ² common + (1 − c) σ² independent gives the covariance of the
  // independent part alone, (1 − c) σ² (no velocity noise).
  ScenarioSpec s = test::four_uav_formation(SimPlant::kPointMass);
  for (auto& u : s.uavs) {
    u.airspeed = 38.0;
    u.flight_path_angle = 0.0;
    u.course = 0.9;
  }
  s.noise.model = NoiseModel::kGaussMarkov;
  s.noise.correlation_time = 10.0;
  s.noise.position_std = 1.0;
  s.noise.common_fraction = 0.75;
  NoiseCovarianceOptions opt;
  opt.course = 0.9;
  const NoiseCovariance with_common = noise_covariance(s, opt);
  s.noise.position_std = 0.5;
  s.noise.common_fraction = 0.0;
  const NoiseCovariance indep = noise_covariance(s, opt);
  ASSERT_GT(indep.uav.norm(), 0.0);
  EXPECT_LT((with_common.uav - indep.uav).norm(), 1e-8 * indep.uav.norm());
  EXPECT_EQ(with_common.states, 4 * 6 - 6 + 3 * 4 + 3);
  EXPECT_EQ(indep.states, 4 * 6 - 6 + 3 * 4);
}
