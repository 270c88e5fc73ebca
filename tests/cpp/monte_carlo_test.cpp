// Monte Carlo batches: independence of the worker count and of the chunking, metrics
// against a direct simulate() per run, cancellation and input checks (docs/synchronization.md,
// docs/metrics.md, docs/montecarlo.md).
#include "uavform/monte_carlo.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "uavform/servo.hpp"
#include "uavform/trim.hpp"

using namespace uavform;

namespace {

// Three point masses in a line, noisy measurements: cheap runs whose metrics vary.
ScenarioSpec noisy_point_masses(double sigma = 0.5) {
  ScenarioSpec s;
  s.plant = SimPlant::kPointMass;
  s.uavs = {UavInit{{0, 0, 500}, 20.0, 0.0, 0.3}, UavInit{{8, 3, 498}, 21.0, 0.02, 0.35},
            UavInit{{-6, 9, 503}, 19.5, -0.01, 0.25}};
  s.offsets = Eigen::Matrix3Xd::Zero(3, 3);
  s.offsets.col(1) << -5, 5, 0;
  s.offsets.col(2) << -5, -5, 0;
  s.topology = Topology(3, {{0, 1, 0.1}, {1, 0, 0.1}, {0, 2, 0.1}, {2, 1, 0.1}});
  s.gamma = 3.0;
  s.noise.position_std = sigma;
  s.duration = 30.0;
  s.dt = 0.05;
  s.record_every = 4;
  s.settle_threshold = 2.0;
  return s;
}

// The linear plant with the paper UAV's inner loop and estimator sync.
ScenarioSpec linear_with_sync() {
  ScenarioSpec s;
  s.plant = SimPlant::kLinear;
  const AirframeParams p = paper_uav();
  s.servo.params = p;
  s.servo.trim = trim(p, 38.0, 500.0);
  s.linear = linearize(p, s.servo.trim);
  s.servo.gains = design_servo_place(s.linear, default_poles_lon(), default_poles_lat());
  for (int i = 0; i < 3; ++i) {
    s.uavs.push_back(UavInit{{6.0 * i, -4.0 * i, 500.0 + i}, 38.0 + 0.5 * i, 0.0, 0.9 + 0.03 * i});
  }
  s.offsets = Eigen::Matrix3Xd::Zero(3, 3);
  s.offsets.col(1) << -5, 5, 0;
  s.offsets.col(2) << -5, -5, 0;
  s.topology = Topology(3, {{0, 1, 0.02}, {1, 0, 0.02}, {0, 2, 0.02}, {1, 2, 0.02}});
  s.noise.position_std = 1.0;
  s.sync.mode = SyncMode::kEstimator;
  s.sync.K3 = 0.2;
  s.sync.K4 = 0.01;
  s.duration = 20.0;
  s.record_every = 10;
  return s;
}

// Bitwise equality of every output (NaN == NaN where both are NaN).
void expect_same(const BatchResult& a, const BatchResult& b) {
  ASSERT_EQ(a.variants, b.variants);
  ASSERT_EQ(a.runs, b.runs);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.diverged_uav, b.diverged_uav);
  auto same = [](const auto& x, const auto& y) {
    ASSERT_EQ(x.rows(), y.rows());
    ASSERT_EQ(x.cols(), y.cols());
    for (Eigen::Index r = 0; r < x.rows(); ++r) {
      for (Eigen::Index c = 0; c < x.cols(); ++c) {
        const double p = x(r, c), q = y(r, c);
        if (std::isnan(p) || std::isnan(q)) {
          EXPECT_TRUE(std::isnan(p) && std::isnan(q)) << r << "," << c;
        } else {
          EXPECT_EQ(p, q) << r << "," << c;
        }
      }
    }
  };
  same(a.diverged_at, b.diverged_at);
  same(a.settling_time, b.settling_time);
  same(a.steady_state_error, b.steady_state_error);
  same(a.peak_formation_error, b.peak_formation_error);
  same(a.final_formation_error, b.final_formation_error);
  same(a.rms_slot_error, b.rms_slot_error);
  same(a.series_time, b.series_time);
  same(a.formation_error_series, b.formation_error_series);
  same(a.slot_error_series, b.slot_error_series);
}

}  // namespace

TEST(MonteCarlo, WorkerCountDoesNotChangeResults) {
  ScenarioSpec off = linear_with_sync();
  off.sync.mode = SyncMode::kOff;
  const std::vector<ScenarioSpec> specs{linear_with_sync(), off};
  BatchOptions o;
  o.series_stride = 3;
  o.workers = 1;
  const BatchResult one = run_batch(specs, 42, 0, 7, o);
  o.workers = 2;
  const BatchResult two = run_batch(specs, 42, 0, 7, o);
  o.workers = 3;
  const BatchResult three = run_batch(specs, 42, 0, 7, o);
  EXPECT_EQ(one.completed, 14);
  EXPECT_FALSE(one.cancelled);
  expect_same(one, two);
  expect_same(one, three);
  // The runs are different noise realizations, not copies.
  EXPECT_NE(one.steady_state_error[0], one.steady_state_error[1]);
  EXPECT_NE(one.steady_state_error[0], one.steady_state_error[7]);  // other variant
}

TEST(MonteCarlo, ChunkedBatchesEqualTheWholeBatch) {
  const std::vector<ScenarioSpec> specs{noisy_point_masses(0.5), noisy_point_masses(2.0)};
  BatchOptions o;
  o.workers = 2;
  o.series_stride = 2;
  const BatchResult whole = run_batch(specs, 7, 0, 10, o);
  const std::int64_t cuts[] = {0, 3, 4, 10};
  for (int c = 0; c < 3; ++c) {
    const BatchResult part = run_batch(specs, 7, cuts[c], cuts[c + 1] - cuts[c], o);
    ASSERT_EQ(part.first_run, static_cast<std::uint64_t>(cuts[c]));
    for (int v = 0; v < 2; ++v) {
      for (std::int64_t k = 0; k < part.runs; ++k) {
        const Eigen::Index p = v * part.runs + k, w = v * whole.runs + cuts[c] + k;
        EXPECT_EQ(part.status[p], whole.status[w]);
        EXPECT_EQ(part.steady_state_error[p], whole.steady_state_error[w]);
        EXPECT_EQ(part.peak_formation_error[p], whole.peak_formation_error[w]);
        EXPECT_EQ(part.rms_slot_error.row(p), whole.rms_slot_error.row(w));
        EXPECT_EQ(part.formation_error_series.row(p), whole.formation_error_series.row(w));
        EXPECT_EQ(part.slot_error_series.row(p), whole.slot_error_series.row(w));
      }
    }
  }
}

TEST(MonteCarlo, MetricsMatchADirectSimulationOfEachRun) {
  const ScenarioSpec s = linear_with_sync();
  BatchOptions o;
  o.workers = 2;
  o.series_stride = 4;
  const BatchResult b = run_batch({s}, 3, 5, 4, o);
  ASSERT_EQ(b.n, 3);
  for (std::int64_t k = 0; k < 4; ++k) {
    const SimulationOutput out = simulate(s, 3, 5 + static_cast<std::uint64_t>(k));
    ASSERT_FALSE(out.diverged);
    EXPECT_EQ(b.status[k], static_cast<std::int8_t>(RunStatus::kOk));
    EXPECT_TRUE(std::isnan(b.diverged_at[k]));
    EXPECT_EQ(b.diverged_uav[k], -1);
    EXPECT_EQ(b.steady_state_error[k], out.steady_state_error);
    if (out.settling_time) {
      EXPECT_EQ(b.settling_time[k], *out.settling_time);
    } else {
      EXPECT_TRUE(std::isnan(b.settling_time[k]));
    }
    const Eigen::Index N = out.records;
    EXPECT_EQ(b.peak_formation_error[k], out.formation_error.maxCoeff());
    EXPECT_EQ(b.final_formation_error[k], out.formation_error[N - 1]);
    // RMS slot error over the last quarter: 20 s recorded every 0.2 s gives samples
    // 15.0, 15.2, ..., 20.0 s (26 of them).
    ASSERT_EQ(N, 101);
    for (int i = 0; i < 3; ++i) {
      double acc = 0.0;
      for (Eigen::Index r = 75; r < N; ++r) acc += out.slot_error(r, i) * out.slot_error(r, i);
      EXPECT_NEAR(b.rms_slot_error(k, i), std::sqrt(acc / 26.0), 1e-12 * (1.0 + acc));
    }
    // The steady-state error uses the same window of the formation error.
    double fe = 0.0;
    for (Eigen::Index r = 75; r < N; ++r) fe += out.formation_error[r] * out.formation_error[r];
    EXPECT_NEAR(b.steady_state_error[k], std::sqrt(fe / 26.0), 1e-12);
    // Series: every 4th record.
    ASSERT_EQ(b.series_time.size(), 26);
    EXPECT_DOUBLE_EQ(b.series_time[25], 20.0);
    for (Eigen::Index q = 0; q < 26; ++q) {
      EXPECT_EQ(b.series_time[q], out.time[4 * q]);
      EXPECT_EQ(b.formation_error_series(k, q), out.formation_error[4 * q]);
      for (int i = 0; i < 3; ++i)
        EXPECT_EQ(b.slot_error_series(k, 3 * q + i), out.slot_error(4 * q, i));
    }
  }
}

TEST(MonteCarlo, DivergedRunsReportStatusAndNaNSteadyState) {
  ScenarioSpec s = noisy_point_masses();
  s.gamma = -3.0;  // positive velocity feedback (the paper's printed sign): diverges
  s.max_slot_error = 50.0;
  BatchOptions o;
  o.series_stride = 1;
  const BatchResult b = run_batch({s}, 1, 0, 3, o);
  for (int k = 0; k < 3; ++k) {
    const SimulationOutput out = simulate(s, 1, static_cast<std::uint64_t>(k));
    ASSERT_TRUE(out.diverged);
    EXPECT_EQ(b.status[k], static_cast<std::int8_t>(RunStatus::kDiverged));
    EXPECT_EQ(b.diverged_at[k], out.diverged_at);
    EXPECT_EQ(b.diverged_uav[k], out.diverged_uav);
    EXPECT_TRUE(std::isnan(b.steady_state_error[k]));
    EXPECT_TRUE(std::isnan(b.settling_time[k]));
    EXPECT_TRUE(std::isnan(b.rms_slot_error(k, 0)));
    // The series holds the recorded samples, then NaN.
    const Eigen::Index N = out.records;
    ASSERT_LT(N, b.series_time.size());
    EXPECT_EQ(b.formation_error_series(k, N - 1), out.formation_error[N - 1]);
    EXPECT_TRUE(std::isnan(b.formation_error_series(k, N)));
  }
}

TEST(MonteCarlo, CancellationStopsBetweenRunsAndKeepsFinishedOnes) {
  const std::vector<ScenarioSpec> specs{linear_with_sync()};
  BatchControl control;
  control.cancel = true;
  BatchOptions o;
  o.workers = 2;
  o.control = &control;
  const BatchResult none = run_batch(specs, 0, 0, 6, o);
  EXPECT_EQ(none.completed, 0);
  EXPECT_TRUE(none.cancelled);
  for (auto st : none.status) EXPECT_EQ(st, static_cast<std::int8_t>(RunStatus::kNotRun));

  // Cancel from another thread once some runs are done: every finished run is complete
  // and equal to the uncancelled batch.
  BatchControl c2;
  o.control = &c2;
  std::jthread stopper([&c2] {
    while (c2.completed.load() < 2) std::this_thread::yield();
    c2.cancel = true;
  });
  const BatchResult part = run_batch(specs, 0, 0, 200, o);
  stopper.join();
  EXPECT_TRUE(part.cancelled);
  EXPECT_GE(part.completed, 2);
  EXPECT_LT(part.completed, 200);
  EXPECT_EQ(c2.completed.load(), part.completed);
  BatchOptions plain;
  std::int64_t finished = 0;
  for (std::int64_t k = 0; k < 200; ++k) {
    if (part.status[k] == static_cast<std::int8_t>(RunStatus::kNotRun)) {
      EXPECT_TRUE(std::isnan(part.peak_formation_error[k]));
      continue;
    }
    ++finished;
    if (finished <= 4) {  // spot-check a few against a fresh batch of that run
      const BatchResult one = run_batch(specs, 0, static_cast<std::uint64_t>(k), 1, plain);
      EXPECT_EQ(one.steady_state_error[0], part.steady_state_error[k]);
    }
  }
  EXPECT_EQ(finished, part.completed);
}

TEST(MonteCarlo, BadInputIsRejectedWithTheArgumentName) {
  const ScenarioSpec s = noisy_point_masses();
  EXPECT_THROW(run_batch({}, 0, 0, 1), std::invalid_argument);
  EXPECT_THROW(run_batch({s}, 0, 0, -1), std::invalid_argument);
  BatchOptions o;
  o.workers = -1;
  EXPECT_THROW(run_batch({s}, 0, 0, 1, o), std::invalid_argument);
  ScenarioSpec bad = s;
  bad.dt = -1.0;
  try {
    run_batch({s, bad}, 0, 0, 1);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("specs[1]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("dt"), std::string::npos) << e.what();
  }
  ScenarioSpec longer = s;
  longer.duration = 2 * s.duration;
  EXPECT_NO_THROW(run_batch({s, longer}, 0, 0, 1));  // without series any grid is fine
  o.workers = 1;
  o.series_stride = 1;
  EXPECT_THROW(run_batch({s, longer}, 0, 0, 1, o), std::invalid_argument);
  ScenarioSpec two = s;
  two.uavs.pop_back();
  two.offsets = s.offsets.leftCols(2);
  two.topology = Topology(2, {{0, 1, 0.1}});
  EXPECT_THROW(run_batch({s, two}, 0, 0, 1), std::invalid_argument);
  const BatchResult empty = run_batch({s}, 0, 0, 0);
  EXPECT_EQ(empty.completed, 0);
  EXPECT_FALSE(empty.cancelled);
}
