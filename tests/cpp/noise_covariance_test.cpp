// Steady-state slot-error covariance (docs/synchronization.md): against an independent recursion of
// a two-UAV difference system, invariances, the consensus prediction, errors.
#include "uavform/noise_covariance.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "uavform/stability.hpp"

using namespace uavform;

namespace {

ScenarioSpec point_mass_pair(double weight, double gamma, double sigma) {
  ScenarioSpec s;
  s.plant = SimPlant::kPointMass;
  s.gamma = gamma;
  s.topology = Topology(2, {{0, 1, weight}, {1, 0, weight}});
  s.uavs = {UavInit{{0.0, 0.0, 500.0}, 38.0, 0.0, 0.3}, UavInit{{5.0, 0.0, 500.0}, 38.0, 0.0, 0.3}};
  s.offsets = Eigen::Matrix3Xd::Zero(3, 2);
  s.noise.position_std = sigma;
  return s;
}

}  // namespace

// Two point masses hearing each other with weight a: per axis the difference δ = ρ1 − ρ2,
// u = v1 − v2 obeys δ⁺ = δ + dt u + dt²/2 w, u⁺ = u + dt w with w = −2a(δ + m + γu),
// m = ñ1 − ñ2 ~ N(0, 2σ²); the slot error of each UAV is ±δ/2, so its covariance is
// Var(δ)/4 · I₃. Var(δ) by iterating the 2 × 2 covariance recursion to convergence.
TEST(NoiseCovariance, TwoPointMassesMatchTheDifferenceRecursion) {
  const double a = 0.05, gamma = 3.0, sigma = 0.7;
  const ScenarioSpec s = point_mass_pair(a, gamma, sigma);
  const double dt = s.dt;
  Eigen::Matrix2d F;
  F << 1.0 - a * dt * dt, dt - a * gamma * dt * dt, -2.0 * a * dt, 1.0 - 2.0 * a * gamma * dt;
  const Eigen::Vector2d g(-a * dt * dt, -2.0 * a * dt);
  const Eigen::Matrix2d Q = g * g.transpose() * (2.0 * sigma * sigma);
  Eigen::Matrix2d P = Eigen::Matrix2d::Zero();
  for (int k = 0; k < 400000; ++k) P = F * P * F.transpose() + Q;
  const double var = P(0, 0) / 4.0;
  // The pair's weights are symmetric: both methods apply.
  for (const auto method : {NoiseCovarianceMethod::kDense, NoiseCovarianceMethod::kDecomposed}) {
    NoiseCovarianceOptions opt;
    opt.method = method;
    const NoiseCovariance r = noise_covariance(s, opt);
    EXPECT_EQ(r.method, method);
    ASSERT_EQ(r.slot.rows(), 6);
    ASSERT_EQ(r.uav.rows(), 3);
    ASSERT_EQ(r.uav.cols(), 6);
    for (int i = 0; i < 2; ++i) {
      for (int x = 0; x < 3; ++x) {
        for (int y = 0; y < 3; ++y) {
          EXPECT_NEAR(r.slot(3 * i + x, 3 * i + y), x == y ? var : 0.0, 1e-9 * var);
          EXPECT_NEAR(r.uav(x, 3 * i + y), x == y ? var : 0.0, 1e-9 * var);
          // UAV 2's slot error is minus UAV 1's.
          EXPECT_NEAR(r.slot(x, 3 + y), x == y ? -var : 0.0, 1e-9 * var);
        }
      }
    }
    EXPECT_LT(r.residual, 1e-12);
    EXPECT_LT(r.spectral_radius, 1.0);
  }
  NoiseCovarianceOptions dense;
  dense.method = NoiseCovarianceMethod::kDense;
  EXPECT_EQ(noise_covariance(s, dense).states, 2 * 6 - kRigidMotionCount);
  // Without the joint covariance only the per-UAV blocks are returned.
  dense.joint = false;
  const NoiseCovariance r = noise_covariance(s, dense);
  EXPECT_EQ(r.slot.size(), 0);
  EXPECT_NEAR(r.uav(0, 0), var, 1e-9 * var);
  EXPECT_EQ(noise_covariance(s).method, NoiseCovarianceMethod::kDecomposed);  // auto
}

TEST(NoiseCovariance, DecomposedNeedsSymmetricWeights) {
  ScenarioSpec s = point_mass_pair(0.05, 3.0, 1.0);
  s.topology = Topology(2, {{0, 1, 0.05}, {1, 0, 0.04}});
  NoiseCovarianceOptions opt;
  opt.method = NoiseCovarianceMethod::kDecomposed;
  EXPECT_THROW(noise_covariance(s, opt), std::invalid_argument);
  EXPECT_EQ(noise_covariance(s).method, NoiseCovarianceMethod::kDense);  // auto
}

TEST(NoiseCovariance, ScalesWithTheVarianceAndZeroNoiseIsZero) {
  ScenarioSpec s = point_mass_pair(0.05, 3.0, 1.0);
  const Eigen::MatrixXd P1 = noise_covariance(s).slot;
  s.noise.position_std = 3.0;
  EXPECT_TRUE(noise_covariance(s).slot.isApprox(9.0 * P1, 1e-12));
  s.noise.position_std = 0.0;
  const NoiseCovariance z = noise_covariance(s);
  EXPECT_TRUE(z.slot.isZero(0.0));
  EXPECT_EQ(z.iterations, 0);
}

TEST(NoiseCovariance, VelocityNoiseAddsVariance) {
  ScenarioSpec s = point_mass_pair(0.05, 3.0, 0.5);
  const double p_only = noise_covariance(s).slot(0, 0);
  s.noise.velocity_std = 0.2;
  EXPECT_GT(noise_covariance(s).slot(0, 0), p_only);
}

TEST(NoiseCovariance, UnstableOrTreelessLoopsHaveNoSteadyState) {
  ScenarioSpec s = point_mass_pair(0.05, -3.0, 1.0);
  EXPECT_THROW(noise_covariance(s), NotStableError);
  s.gamma = 3.0;
  s.topology = Topology(2, {});
  try {
    noise_covariance(s);
    FAIL() << "expected NotStableError";
  } catch (const NotStableError& e) {
    EXPECT_NE(std::string(e.what()).find("spanning tree"), std::string::npos) << e.what();
  }
  EXPECT_THROW(consensus_state(s), std::invalid_argument);
}

TEST(NoiseCovariance, UnsupportedScenariosAndOptionsThrow) {
  ScenarioSpec s = point_mass_pair(0.05, 3.0, 1.0);
  NoiseCovarianceOptions opt;
  opt.course = std::nan("");
  EXPECT_THROW(noise_covariance(s, opt), std::invalid_argument);
  opt.course = 0.0;
  opt.max_iterations = 0;
  EXPECT_THROW(noise_covariance(s, opt), std::invalid_argument);
  s.sync.mode = SyncMode::kAcceleration;
  EXPECT_THROW(noise_covariance(s), std::invalid_argument);
}

TEST(NoiseCovariance, TooFewSquaringsIsReported) {
  const ScenarioSpec s = point_mass_pair(0.05, 3.0, 1.0);
  NoiseCovarianceOptions opt;
  opt.max_iterations = 3;  // horizon of 8 steps: Φ̄⁸ is nowhere near zero
  EXPECT_THROW(noise_covariance(s, opt), NotStableError);
}

// A chain 0 → 1 → 2 (i hears i − 1): only the root's initial state counts.
TEST(NoiseCovariance, ConsensusStateWeighsTheRootComponent) {
  ScenarioSpec s;
  s.plant = SimPlant::kPointMass;
  s.topology = Topology(3, {{0, 1, 1.0}, {1, 2, 0.5}});
  s.uavs = {UavInit{{0, 0, 500}, 37.0, 0.01, 3.1}, UavInit{{0, 0, 500}, 40.0, 0.0, -3.1},
            UavInit{{0, 0, 500}, 39.0, 0.0, 0.0}};
  Eigen::Vector3d c = consensus_state(s);
  EXPECT_NEAR(c[0], 37.0, 1e-12);
  EXPECT_NEAR(c[1], 0.01, 1e-12);
  EXPECT_NEAR(c[2], 3.1, 1e-12);
  // Two UAVs hearing each other with different weights: w ∝ (a10, a01), the courses
  // averaged across the ±π seam.
  s.topology = Topology(2, {{0, 1, 1.0}, {1, 0, 3.0}});
  s.uavs.pop_back();
  c = consensus_state(s);
  // wᵀL = 0 with L = [[3, −3], [−1, 1]] ⇒ w = (1/4, 3/4).
  EXPECT_NEAR(c[0], 0.25 * 37.0 + 0.75 * 40.0, 1e-12);
  const double d = std::remainder(-3.1 - 3.1, 2.0 * M_PI);
  EXPECT_NEAR(c[2], 3.1 + 0.75 * d, 1e-12);
}
