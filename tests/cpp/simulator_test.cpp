// Simulator step invariants: a hand-computed point-mass step, determinism, recording
// stride, divergence reporting (docs/guidance.md, docs/synchronization.md,
// docs/metrics.md).
#include <gtest/gtest.h>

#include <cmath>

#include "formation_test_support.hpp"
#include "uavform/simulation.hpp"

using namespace uavform;

namespace {
ScenarioSpec two_point_masses() {
  ScenarioSpec s;
  s.plant = SimPlant::kPointMass;
  s.uavs = {UavInit{{0, 0, 500}, 10.0, 0.0, 0.0}, UavInit{{10, 0, 500}, 10.0, 0.0, 0.0}};
  s.offsets = Eigen::Matrix3Xd::Zero(3, 2);
  s.topology = Topology(2, {{0, 1, 0.5}});  // UAV 1 hears UAV 0
  s.gamma = 2.0;
  s.duration = 1.0;
  s.dt = 0.1;
  return s;
}

ScenarioSpec linear_formation(double gamma, double sigma) {
  ScenarioSpec s = test::four_uav_formation(SimPlant::kLinear);
  s.gamma = gamma;
  s.noise.position_std = sigma;
  s.duration = 60.0;
  return s;
}
}  // namespace

TEST(Simulator, PointMassStepMatchesHandComputation) {
  const SimulationOutput o = simulate(two_point_masses(), 0);
  ASSERT_FALSE(o.diverged);
  ASSERT_EQ(o.records, 11);
  // a_1 = -0.5 [(10, 0, 0) + 2 (0, 0, 0)] = (-5, 0, 0); rho += v dt + a dt^2 / 2.
  EXPECT_DOUBLE_EQ(o.position(1, 3), 10.0 + 1.0 - 0.5 * 0.01 * 5.0);
  EXPECT_DOUBLE_EQ(o.position(1, 0), 1.0);  // UAV 0 hears nobody: straight on
  EXPECT_DOUBLE_EQ(o.position(1, 5), 500.0);
  EXPECT_NEAR(o.formation_error[0], 10.0, 1e-12);
  EXPECT_NEAR(o.slot_error(0, 0), 5.0, 1e-12);
}

TEST(Simulator, SameSeedSameRunDifferentSeedDifferentNoise) {
  const ScenarioSpec s = linear_formation(6.0, 1.0);
  const SimulationOutput a = simulate(s, 3), b = simulate(s, 3), c = simulate(s, 4),
                         d = simulate(s, 3, 1);
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.airspeed, b.airspeed);
  EXPECT_NE(a.position, c.position);
  EXPECT_NE(a.position, d.position);  // run index selects another stream
  EXPECT_FALSE(a.diverged);
}

TEST(Simulator, RecordingStrideDoesNotChangeTheRun) {
  ScenarioSpec s = linear_formation(6.0, 1.0);
  const SimulationOutput full = simulate(s, 9);
  s.record_every = 25;
  const SimulationOutput strided = simulate(s, 9);
  ASSERT_EQ(strided.records, (full.records - 1) / 25 + 1);
  for (Eigen::Index r = 0; r < strided.records; ++r) {
    EXPECT_EQ(strided.position.row(r), full.position.row(25 * r));
  }
}

TEST(Simulator, ConvergesWithPositiveGammaDivergesWithPrintedSign) {
  ScenarioSpec s = linear_formation(6.0, 0.0);
  s.duration = 200.0;
  const SimulationOutput ok = simulate(s, 0);
  ASSERT_FALSE(ok.diverged);
  EXPECT_LT(ok.formation_error[ok.records - 1], 0.05 * ok.formation_error[0]);
  s.gamma = -6.0;
  const SimulationOutput bad = simulate(s, 0);
  ASSERT_TRUE(bad.diverged);
  EXPECT_GE(bad.diverged_uav, 0);
  EXPECT_GT(bad.diverged_at, 0.0);
  EXPECT_LT(bad.diverged_at, 200.0);
  EXPECT_FALSE(bad.reason.empty());
  EXPECT_TRUE(bad.position.allFinite());
  EXPECT_TRUE(bad.formation_error.allFinite());
  EXPECT_FALSE(bad.settling_time.has_value());
}

TEST(Simulator, ValidationNamesTheField) {
  ScenarioSpec s = two_point_masses();
  s.dt = 0.0;
  try {
    validate(s);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("dt"), std::string::npos);
  }
  s = two_point_masses();
  s.record_every = 0;
  EXPECT_THROW(validate(s), std::invalid_argument);
  s = two_point_masses();
  s.offsets = Eigen::Matrix3Xd::Zero(3, 3);
  EXPECT_THROW(validate(s), std::invalid_argument);
  s = two_point_masses();
  s.noise.position_std = -1.0;
  EXPECT_THROW(validate(s), std::invalid_argument);
  for (double bad : {0.0, -0.1, 1.6, std::nan("")}) {
    s = two_point_masses();
    s.flight_path_max = bad;
    try {
      validate(s);
      ADD_FAILURE() << bad;
    } catch (const SpecError& e) {
      EXPECT_EQ(e.path(), "guidance.flight_path_max") << bad;
    }
  }
  s = two_point_masses();
  s.flight_path_max = std::numbers::pi / 2;
  EXPECT_NO_THROW(validate(s));
}
