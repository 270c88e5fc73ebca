// Wind, gusts and Dryden turbulence in the formation simulator (docs/wind.md), against
// independent references: the filters' stationary variance σ², still-air runs translated by
// the wind (Galilean invariance), the 1 − cosine formula, and the correlation structure
// across the formation.
#include "../../cpp/src/air.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "../../cpp/src/simulation_loop.hpp"
#include "formation_test_support.hpp"
#include "uavform/dryden.hpp"
#include "uavform/simulation.hpp"

namespace uavform {
namespace {

using test::four_uav_formation;

double wrap(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

TEST(AirDryden, TablesAtTheEndsAndBetween) {
  const DrydenParameters lo = dryden_parameters(TurbulenceIntensity::kLight, 10.0);
  EXPECT_DOUBLE_EQ(lo.sigma[0], 1.06);
  EXPECT_DOUBLE_EQ(lo.sigma[2], 0.7);
  EXPECT_DOUBLE_EQ(lo.length[2], 50.0);
  const DrydenParameters hi = dryden_parameters(TurbulenceIntensity::kModerate, 2000.0);
  EXPECT_DOUBLE_EQ(hi.sigma[1], 3.0);
  EXPECT_DOUBLE_EQ(hi.length[0], 533.0);
  // Halfway between 50 m and 600 m: the mean of the two rows.
  const DrydenParameters mid = dryden_parameters(TurbulenceIntensity::kModerate, 325.0);
  EXPECT_NEAR(mid.sigma[0], 0.5 * (2.12 + 3.0), 1e-12);
  EXPECT_NEAR(mid.sigma[2], 0.5 * (1.4 + 3.0), 1e-12);
  EXPECT_NEAR(mid.length[2], 0.5 * (50.0 + 533.0), 1e-12);
  EXPECT_THROW(dryden_parameters(TurbulenceIntensity::kExplicit, 100.0), SpecError);
  EXPECT_THROW(dryden_parameters(TurbulenceIntensity::kLight, NAN), SpecError);
}

// The sample variance of each component over a long run, at a coarse and at a fine step:
// σ² within 2% (the estimate's own spread is below 0.5% at these lengths).
TEST(AirDryden, StationaryVarianceIsSigmaSquaredWhateverTheStep) {
  const Eigen::Vector3d sigma(1.5, 2.0, 0.8), length(40.0, 30.0, 20.0);
  const double V = 38.0;
  for (double dt : {0.25, 0.02}) {
    const air::DrydenStep d = air::DrydenStep::make(sigma, length, V, dt);
    air::DrydenState x;
    x.start(d, 12345);
    const auto steps = static_cast<long>(3.0e5 * (length.maxCoeff() / V) / dt);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
    for (long k = 0; k < steps; ++k) {
      x.advance(d);
      const Eigen::Vector3d y = x.output(d);
      sum += y;
      sum2 += y.cwiseProduct(y);
    }
    const Eigen::Vector3d mean = sum / static_cast<double>(steps);
    const Eigen::Vector3d var = sum2 / static_cast<double>(steps) - mean.cwiseProduct(mean);
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(var[a] / (sigma[a] * sigma[a]), 1.0, 0.02) << "dt " << dt << " component " << a;
    }
  }
}

ScenarioSpec quiet(SimPlant plant, double duration) {
  ScenarioSpec s = four_uav_formation(plant);
  s.noise = NoiseSpec{};
  s.duration = duration;
  return s;
}

// A steady crosswind of 10 m/s changes only the ground track: the still-air run translated
// by w t. The formation error matches, the airspeed is the still-air one, the heading is the
// course of the air-relative velocity (crab), the positions drift by w t.
// With the `integrated` conversion the same holds through the UAVs' wind estimates.
TEST(AirSteadyWind, CrosswindOnlyTranslatesTheFormation) {
  for (int run = 0; run < 5; ++run) {
    const SimPlant plant =
        run < 3 ? std::array{SimPlant::kLinear, SimPlant::kNonlinear, SimPlant::kPointMass}[run]
                : std::array{SimPlant::kLinear, SimPlant::kNonlinear}[run - 3];
    SCOPED_TRACE(run);
    ScenarioSpec still = quiet(plant, 150.0);
    if (run >= 3) still.conversion = Conversion::kIntegrated;
    ScenarioSpec windy = still;
    const double chi = 0.975;
    windy.wind.steady = 10.0 * Eigen::Vector3d(-std::sin(chi), std::cos(chi), 0.0);
    Simulation a(still, 1, 0), b(windy, 1, 0);
    a.run();
    b.run();
    const SimulationOutput& oa = a.output();
    const SimulationOutput& ob = b.output();
    ASSERT_FALSE(oa.diverged);
    ASSERT_FALSE(ob.diverged);
    const Eigen::Index N = ob.records;
    EXPECT_NEAR(ob.formation_error[N - 1], oa.formation_error[N - 1], 0.01);
    EXPECT_EQ(oa.wind.size(), 0);  // still air records no wind
    ASSERT_EQ(ob.wind.cols(), 12);
    const FleetState sa = a.state(), sb = b.state();
    const double T = oa.time[N - 1];
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d w = ob.wind.row(N - 1).segment<3>(3 * i).transpose();
      EXPECT_NEAR((w - windy.wind.steady).norm(), 0.0, 1e-12);
      const Eigen::Vector3d va = sb.velocity.col(i) - w;
      EXPECT_NEAR(va.norm(), sa.airspeed[i], 1e-6);
      EXPECT_NEAR(sb.airspeed[i], sa.airspeed[i], 1e-6);
      EXPECT_NEAR(ob.ground_speed(N - 1, i), sb.velocity.col(i).norm(), 1e-12);
      // (The point mass's heading is by definition the course of v_g − w: no check there.)
      const double crab_course = std::atan2(va.y(), va.x());
      if (plant != SimPlant::kPointMass) {
        EXPECT_LT(std::abs(wrap(sb.heading[i] - crab_course)), 0.2 * std::numbers::pi / 180);
      }
      // The crab: the ground course differs from the heading by about asin(10/38).
      EXPECT_GT(std::abs(wrap(sb.course[i] - sb.heading[i])), 0.2);
      const Eigen::Vector3d drift = sb.position.col(i) - sa.position.col(i);
      EXPECT_NEAR((drift - T * windy.wind.steady).norm(), 0.0, 0.05);
    }
  }
}

// The wind estimate of the `integrated` conversion (docs/wind.md): a first-order low-pass with
// time constant 2 s of measured ground velocity minus air-relative velocity. Held input:
// after k steps ŵ = target + (ŵ_0 − target) e^{−k dt / 2 s}, the closed form.
TEST(AirWindEstimate, IsTheFirstOrderLowPassOfTwoSeconds) {
  ScenarioSpec s = quiet(SimPlant::kLinear, 10.0);
  s.conversion = Conversion::kIntegrated;
  s.wind.steady = Eigen::Vector3d(1.0, 2.0, 0.0);
  const auto model = make_simulation_model(s);
  loop::UavWork u;
  u.vel = Eigen::Vector3d(30.0, 20.0, 1.0);
  u.air.wind = Eigen::Vector3d(4.0, -3.0, 0.5);
  u.meas_v = u.vel + Eigen::Vector3d(0.3, -0.2, 0.1);  // a GPS velocity error, held
  const Eigen::Vector3d start(-1.0, 0.5, 2.0);
  u.air.estimate = start;
  const Eigen::Vector3d target = u.meas_v - (u.vel - u.air.wind);
  for (int k = 1; k <= 500; ++k) {
    air::estimate_wind(*model, u);
    if (k % 50 == 0) {
      const double decay = std::exp(-k * s.dt / 2.0);
      const Eigen::Vector3d expected = target + (start - target) * decay;
      EXPECT_LT((u.air.estimate - expected).norm(), 1e-12) << k;
    }
  }
}

// A vertical 1 − cosine gust met by a point-mass UAV: A/2 (1 − cos(π s / d)) with s the
// path flown through the (mean, here still) air since the start, integrated here from the
// recorded ground speed.
TEST(AirGust, OneMinusCosineShapeAtOneUav) {
  ScenarioSpec s = quiet(SimPlant::kPointMass, 30.0);
  GustSpec g;
  g.start = 5.0;
  g.length = 120.0;
  g.amplitude = Eigen::Vector3d(0.0, 0.0, 5.0);
  s.wind.gusts = {g};
  const SimulationOutput out = simulate(s, 1, 0);
  ASSERT_FALSE(out.diverged);
  double path = 0.0, peak = 0.0;
  for (Eigen::Index r = 0; r < out.records; ++r) {
    const double t = out.time[r];
    if (r > 0 && out.time[r - 1] >= g.start) {
      path += 0.5 * (out.ground_speed(r - 1, 0) + out.ground_speed(r, 0)) * (t - out.time[r - 1]);
    }
    const double expect = t < g.start || path > 2 * g.length
                              ? 0.0
                              : 2.5 * (1.0 - std::cos(std::numbers::pi * path / g.length));
    EXPECT_NEAR(out.wind(r, 2), expect, 0.05) << "t = " << t;
    EXPECT_EQ(out.wind(r, 0), 0.0);
    peak = std::max(peak, out.wind(r, 2));
  }
  EXPECT_NEAR(peak, 5.0, 1e-3);
  EXPECT_GT(path, 2 * g.length);  // the whole gust was flown through
}

// Two point-mass UAVs in line, the follower `gap` metres behind the leader on their course.
ScenarioSpec pair_in_line(double gap, TurbulenceCorrelation c, double duration) {
  ScenarioSpec s = quiet(SimPlant::kPointMass, duration);
  const double chi = 0.6;
  const Eigen::Vector3d ahead(std::cos(chi), std::sin(chi), 0.0);
  s.uavs = {UavInit{{0.0, 0.0, 500.0}, 38.0, 0.0, chi},
            UavInit{Eigen::Vector3d(0.0, 0.0, 500.0) - gap * ahead, 38.0, 0.0, chi}};
  s.offsets = Eigen::Matrix3Xd::Zero(3, 2);
  s.offsets.col(1) = -gap * ahead;
  s.topology = Topology(2, {{0, 1, 0.02}, {1, 0, 0.02}});
  s.turbulence.model = TurbulenceModel::kDryden;
  s.turbulence.intensity = TurbulenceIntensity::kModerate;
  s.turbulence.correlation = c;
  return s;
}

double correlation(const SimulationOutput& o, int col_a, int col_b, Eigen::Index lag) {
  const Eigen::Index n = o.records - lag;
  const Eigen::VectorXd a = o.wind.col(col_a).head(n), b = o.wind.col(col_b).segment(lag, n);
  const Eigen::VectorXd da = a.array() - a.mean(), db = b.array() - b.mean();
  return da.dot(db) / std::sqrt(da.squaredNorm() * db.squaredNorm());
}

TEST(AirCorrelation, CommonGivesTheSameWindEverywhere) {
  ScenarioSpec s = quiet(SimPlant::kLinear, 20.0);
  s.turbulence.model = TurbulenceModel::kDryden;
  s.turbulence.intensity = TurbulenceIntensity::kLight;
  s.turbulence.correlation = TurbulenceCorrelation::kCommon;
  const SimulationOutput out = simulate(s, 3, 0);
  ASSERT_FALSE(out.diverged);
  EXPECT_GT(out.wind.col(0).cwiseAbs().maxCoeff(), 0.1);
  for (int i = 1; i < 4; ++i) {
    EXPECT_EQ((out.wind.middleCols(3 * i, 3) - out.wind.leftCols(3)).cwiseAbs().maxCoeff(), 0.0);
  }
}

// Frozen: the follower meets the leader's turbulence Δs / V later (Taylor's hypothesis): the
// cross-correlation of their series peaks at that lag, ± one step. Δs is their along-track
// separation and V their speed through the air, both measured from the recorded positions
// and ground speeds (the turbulence at t = 0 enters the point masses' ground velocity, and
// the consensus takes a while to restore the gap), after the first 100 s.
TEST(AirCorrelation, FrozenDelaysTheFollowerByGapOverAirspeed) {
  const double gap = 60.0;
  const ScenarioSpec s = pair_in_line(gap, TurbulenceCorrelation::kFrozen, 500.0);
  SimulationOutput full = simulate(s, 5, 0);
  ASSERT_FALSE(full.diverged);
  const Eigen::Index skip = 5000, N = full.records - skip;
  SimulationOutput out;
  out.records = N;
  out.wind = full.wind.bottomRows(N);
  double sep = 0.0, speed = 0.0;
  for (Eigen::Index r = skip; r < full.records; ++r) {
    const Eigen::Vector2d d =
        (full.position.row(r).segment<2>(0) - full.position.row(r).segment<2>(3)).transpose();
    const Eigen::Vector2d v(full.position(r, 0) - full.position(r - 1, 0),
                            full.position(r, 1) - full.position(r - 1, 1));
    sep += d.dot(v.normalized());
    speed += 0.5 * (full.ground_speed(r, 0) + full.ground_speed(r, 1));
  }
  sep /= static_cast<double>(N);
  speed /= static_cast<double>(N);
  EXPECT_NEAR(sep, gap, 10.0);
  const auto expected = static_cast<Eigen::Index>(std::lround(sep / speed / s.dt));
  for (int c = 0; c < 3; ++c) {
    Eigen::Index best = -1;
    double best_r = -2.0;
    for (Eigen::Index lag = 0; lag <= 3 * expected; ++lag) {
      const double r = correlation(out, c, 3 + c, lag);
      if (r > best_r) {
        best_r = r;
        best = lag;
      }
    }
    EXPECT_LE(std::abs(best - expected), 1) << "component " << c;
    EXPECT_GT(best_r, 0.99) << "component " << c;
    EXPECT_LT(correlation(out, c, 3 + c, 0), best_r - 0.01);
  }
}

TEST(AirCorrelation, IndependentStreamsAreUncorrelated) {
  ScenarioSpec s = pair_in_line(20.0, TurbulenceCorrelation::kIndependent, 600.0);
  s.turbulence.intensity = TurbulenceIntensity::kExplicit;
  s.turbulence.sigma = Eigen::Vector3d(2.0, 2.0, 1.0);
  s.turbulence.length = Eigen::Vector3d(20.0, 20.0, 10.0);
  const SimulationOutput out = simulate(s, 7, 0);
  ASSERT_FALSE(out.diverged);
  // The estimate's spread is about 0.04 at this length (correlation time ~0.5 s, 600 s). No
  // peak at any lag either, in particular none at the frozen field's gap / V = 26 steps.
  for (int c = 0; c < 3; ++c) {
    for (Eigen::Index lag : {0, 13, 26, 52}) {
      EXPECT_LT(std::abs(correlation(out, c, 3 + c, lag)), 0.2) << c << " " << lag;
    }
  }
}

// Every plant flies light and moderate turbulence with each correlation, and a gust, at the
// paper's step and noise, without divergence; the realization depends on the seed only.
// Moderate turbulence drawn independently per UAV is the exception: it breaks the paper's law
// in a share of the runs (docs/conditions.md), so there the run must only end cleanly, flown
// or stopped with its reason and finite series up to the stop.
// `law`: 0 the paper's (reference anti-windup off), 1 the default (unset: on in turbulence),
// 2 both protections of the references (docs/guidance.md).
TEST(AirConditions, EveryPlantFliesEveryCondition) {
  for (int law : {0, 1, 2})
    for (SimPlant plant : {SimPlant::kLinear, SimPlant::kNonlinear, SimPlant::kPointMass}) {
      for (auto intensity : {TurbulenceIntensity::kLight, TurbulenceIntensity::kModerate}) {
        for (auto corr : {TurbulenceCorrelation::kIndependent, TurbulenceCorrelation::kCommon,
                          TurbulenceCorrelation::kFrozen}) {
          ScenarioSpec s = four_uav_formation(plant);
          s.noise.position_std = 1.0;
          s.duration = 100.0;
          s.turbulence.model = TurbulenceModel::kDryden;
          s.turbulence.intensity = intensity;
          s.turbulence.correlation = corr;
          s.wind.steady = Eigen::Vector3d(3.0, -4.0, 0.0);
          GustSpec g;
          g.start = 40.0;
          g.length = 100.0;
          g.amplitude = Eigen::Vector3d(2.0, 3.0, 1.5);
          s.wind.gusts = {g};
          if (law == 0) s.reference_anti_windup = false;
          if (law == 2) {
            s.flight_path_max = 5.0 * test::kDeg;
            s.reference_anti_windup = true;
          }
          const SimulationOutput out = simulate(s, 11, 2);
          const std::string which = std::to_string(static_cast<int>(plant)) + " " +
                                    std::to_string(static_cast<int>(intensity)) + " " +
                                    std::to_string(static_cast<int>(corr)) + " " +
                                    std::to_string(law);
          const Eigen::Index rows = out.records;
          EXPECT_TRUE(out.wind.topRows(rows).allFinite()) << which;
          EXPECT_TRUE(out.position.topRows(rows).allFinite()) << which;
          // The paper's law may lose a UAV in independent moderate turbulence
          // (docs/conditions.md); it must then say so.
          const bool breaks_the_law = law == 0 && intensity == TurbulenceIntensity::kModerate &&
                                      corr == TurbulenceCorrelation::kIndependent &&
                                      plant != SimPlant::kPointMass;
          if (breaks_the_law) {
            EXPECT_EQ(out.diverged, !out.reason.empty()) << which;
          } else {
            EXPECT_FALSE(out.diverged) << which << ": " << out.reason;
            EXPECT_LT(out.formation_error[rows - 1], 150.0) << which;
            if (corr != TurbulenceCorrelation::kIndependent) {
              EXPECT_LT(out.formation_error[rows - 1], 60.0) << which;
            }
          }
          const SimulationOutput again = simulate(s, 11, 2);
          ASSERT_EQ(again.records, rows) << which;
          EXPECT_EQ(
              (again.position.topRows(rows) - out.position.topRows(rows)).cwiseAbs().maxCoeff(),
              0.0)
              << which;
        }
      }
    }
}

// The protections of the references, on the law's own numbers: a UAV 60 m below its slot
// climbs at flight_path_max (the reference is held there, the aircraft follows it with the
// inner loop's overshoot), where without the limit it climbs at over 10°; with
// both conversions. Reference anti-windup alone changes nothing while no command is clipped
// (saturation off: nothing can clip), bit for bit.
TEST(ReferenceProtections, FlightPathLimitBoundsTheClimb) {
  for (Conversion conv : {Conversion::kKinematic, Conversion::kIntegrated}) {
    for (SimPlant plant : {SimPlant::kLinear, SimPlant::kNonlinear}) {
      SCOPED_TRACE(static_cast<int>(conv) * 10 + static_cast<int>(plant));
      ScenarioSpec s = quiet(plant, 60.0);
      s.conversion = conv;
      s.offsets.col(3) << -10, 0, 60;  // the last UAV's slot 60 m up
      // The steepest climb of any UAV from row `from` on.
      const auto max_climb = [](const SimulationOutput& o, Eigen::Index from = 0) {
        return o.flight_path_angle.middleRows(from, o.records - from).maxCoeff();
      };
      const SimulationOutput free = simulate(s, 1, 1);
      ScenarioSpec lim = s;
      lim.flight_path_max = 3.0 * test::kDeg;
      const SimulationOutput held = simulate(lim, 1, 1);
      ASSERT_FALSE(free.diverged) << free.reason;
      ASSERT_FALSE(held.diverged) << held.reason;
      EXPECT_GT(max_climb(free), 8.0 * test::kDeg);
      // The inner loop's overshoot of the first ramp of γ_ref (about 4.1° at 2 s), then at
      // the limit: after 10 s (row 500) within 0.3° of it.
      EXPECT_LT(max_climb(held), 1.5 * 3.0 * test::kDeg);
      EXPECT_LT(max_climb(held, 500), 3.3 * test::kDeg);
      EXPECT_GT(max_climb(held, 500), 2.5 * test::kDeg);  // it did climb, at the limit
      ScenarioSpec unclipped = s;
      unclipped.servo.saturation = false;
      ScenarioSpec aw = unclipped;
      aw.reference_anti_windup = true;
      const SimulationOutput a = simulate(unclipped, 1, 1), b = simulate(aw, 1, 1);
      EXPECT_EQ((a.position - b.position).cwiseAbs().maxCoeff(), 0.0);
    }
  }
}

// The turbulence stream is keyed apart from the measurement noise's. The point-mass plant's
// ground motion is linear in its initial state and the noise and does not feel the wind
// after the start (ρ̈ = a), so turbulence changes its positions only through v_g(0) = v_a(0)
// + w(0): (noisy, turbulent) − (noisy, still) = (quiet, turbulent) − (quiet, still), which
// fails if switching turbulence on changed the noise realization.
TEST(AirConditions, TurbulenceLeavesTheNoiseRealizationUnchanged) {
  ScenarioSpec still = quiet(SimPlant::kPointMass, 20.0);
  ScenarioSpec turbulent = still;
  turbulent.turbulence.model = TurbulenceModel::kDryden;
  turbulent.turbulence.intensity = TurbulenceIntensity::kModerate;
  ScenarioSpec noisy_still = still, noisy_turbulent = turbulent;
  noisy_still.noise.position_std = noisy_turbulent.noise.position_std = 1.0;
  const auto pos = [](const ScenarioSpec& s) { return simulate(s, 9, 1).position; };
  const SimulationOutput::Series d_noisy = pos(noisy_turbulent) - pos(noisy_still);
  const SimulationOutput::Series d_quiet = pos(turbulent) - pos(still);
  EXPECT_GT(d_quiet.cwiseAbs().maxCoeff(), 1.0);  // the turbulence did move them
  EXPECT_LT((d_noisy - d_quiet).cwiseAbs().maxCoeff(), 1e-6);
  // And another seed gives another turbulence.
  const SimulationOutput b = simulate(turbulent, 9, 1), c = simulate(turbulent, 10, 1);
  EXPECT_GT((c.wind - b.wind).cwiseAbs().maxCoeff(), 1e-3);
}

}  // namespace
}  // namespace uavform
