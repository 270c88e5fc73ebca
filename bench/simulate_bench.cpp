// Google Benchmark of the formation simulator core (C++ only; the Python script
// bench/bench_simulate.py measures the same through the bindings on the shipped scenario).
// The 5-UAV case is the paper scenario of python/uavform/data/paper.toml, restated in
// tests/cpp/formation_test_support.hpp.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <string>

#include "formation_test_support.hpp"
#include "uavform/simulation.hpp"

namespace {
using namespace uavform;

// The sync of the benchmarks: the estimator, with the gains of the shipped scenarios.
SyncSpec estimator_sync() { return SyncSpec{SyncMode::kEstimator, 0.2, 0.3, 0.2, 0.01}; }

ScenarioSpec base_spec() {
  ScenarioSpec s;
  const AirframeParams p = paper_uav();
  s.servo.params = p;
  s.servo.trim = trim(p, 38.0, 500.0);
  s.linear = linearize(p, s.servo.trim);
  s.servo.gains = design_servo_place(s.linear, default_poles_lon(), default_poles_lat());
  s.noise.position_std = 1.0;
  s.sync = estimator_sync();
  return s;
}

// The paper scenario with its position noise and the estimator sync.
ScenarioSpec paper_spec() {
  ScenarioSpec s = test::paper_formation();
  s.noise.position_std = 1.0;
  s.sync = estimator_sync();
  return s;
}

// n UAVs in rows of 10 at 10 m spacing, flying at 38 m/s on the course 0.9 rad, each a
// ring neighbour of the two before and the two after it (4 neighbours). They start within
// a metre of their slots, so that the run measures the cost of flying the formation for its
// whole duration (noise and the estimator keep every term busy) and never diverges.
ScenarioSpec ring_spec(int n) {
  ScenarioSpec s = base_spec();
  std::vector<Edge> edges;
  for (int i = 0; i < n; ++i) {
    for (int k : {1, 2}) {
      edges.push_back({(i + k) % n, i, 0.02});
      edges.push_back({(i - k + n) % n, i, 0.02});
    }
  }
  s.topology = Topology(n, edges);
  const double course = 0.9;
  s.offsets.resize(3, n);
  for (int i = 0; i < n; ++i) {
    // Formation axes (x forward, y left, z up) turned to G by the course.
    const double fx = -10.0 * (i / 10), fy = 10.0 * (i % 10) - 45.0;
    s.offsets.col(i) << fx * std::cos(course) + fy * std::sin(course),
        fx * std::sin(course) - fy * std::cos(course), 0.0;
    const Eigen::Vector3d start =
        s.offsets.col(i) +
        Eigen::Vector3d(0.5 * (i % 3 - 1), 0.25 * (i % 5 - 2), 500.0 + 0.2 * (i % 4 - 1.5));
    s.uavs.push_back(UavInit{start, 38.0 + 0.01 * (i % 7), 0.0, course + 0.001 * (i % 11 - 5)});
  }
  s.duration = 20.0;
  s.record_every = 100;
  s.max_slot_error = 1e9;
  return s;
}

// Runs the ring, failing the benchmark loudly if the formation diverged: a run cut short
// would report a per-UAV-step cost of fewer steps than it claims.
void run_ring(benchmark::State& st, const ScenarioSpec& s, int n) {
  for (auto _ : st) {
    const SimulationOutput out = simulate(s, 1);
    if (out.diverged) {
      st.SkipWithError(
          ("the ring diverged at " + std::to_string(out.diverged_at) + " s: " + out.reason)
              .c_str());
      break;
    }
    benchmark::DoNotOptimize(out.formation_error.data());
  }
  st.counters["ns_per_uav_step"] = benchmark::Counter(
      static_cast<double>(n) * 1000,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_PaperRun(benchmark::State& st) {
  const ScenarioSpec s = paper_spec();
  std::uint64_t seed = 0;
  for (auto _ : st) benchmark::DoNotOptimize(simulate(s, ++seed));
  st.counters["ns_per_uav_step"] = benchmark::Counter(
      5.0 * 10000, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PaperRun)->Unit(benchmark::kMillisecond);

// The paper run in real-world conditions: moderate frozen Dryden turbulence and a Gauss–Markov
// position error (τ = 60 s, half of it common to the formation; docs/wind.md, docs/sensors.md).
// Compare its time with BM_PaperRun's (docs/performance.md, "Real-world conditions").
ScenarioSpec conditions_spec() {
  ScenarioSpec s = paper_spec();
  s.turbulence.model = TurbulenceModel::kDryden;
  s.turbulence.intensity = TurbulenceIntensity::kModerate;
  s.turbulence.correlation = TurbulenceCorrelation::kFrozen;
  s.noise.model = NoiseModel::kGaussMarkov;
  s.noise.correlation_time = 60.0;
  s.noise.common_fraction = 0.5;
  return s;
}

void BM_PaperConditions(benchmark::State& st) {
  const ScenarioSpec s = conditions_spec();
  std::uint64_t seed = 0;
  for (auto _ : st) benchmark::DoNotOptimize(simulate(s, ++seed));
  st.counters["ns_per_uav_step"] = benchmark::Counter(
      5.0 * 10000, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PaperConditions)->Unit(benchmark::kMillisecond);

// A run through the step API, one step per call, one workspace reset per run (the Monte Carlo
// workers' pattern): the loop's cost without the allocation and first touch of the output.
void run_steps(benchmark::State& st, const ScenarioSpec& s) {
  const auto model = make_simulation_model(s);
  std::uint64_t seed = 0;
  Simulation sim(model, seed);
  for (auto _ : st) {
    sim.reset(model, ++seed);
    while (sim.step(1)) {
    }
    benchmark::DoNotOptimize(sim.output().formation_error.data());
  }
  st.counters["ns_per_uav_step"] = benchmark::Counter(
      5.0 * 10000, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_PaperSteps(benchmark::State& st) { run_steps(st, paper_spec()); }
BENCHMARK(BM_PaperSteps)->Unit(benchmark::kMillisecond);

// The conditions run the same way (compare with BM_PaperSteps).
void BM_PaperConditionsSteps(benchmark::State& st) { run_steps(st, conditions_spec()); }
BENCHMARK(BM_PaperConditionsSteps)->Unit(benchmark::kMillisecond);

void BM_Ring(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  run_ring(st, ring_spec(n), n);
}
BENCHMARK(BM_Ring)->Arg(1000)->Unit(benchmark::kMillisecond);

// The same ring over a radio: 0.2 s delay, 30 % Bernoulli loss, the last message held
// (docs/network.md). Compare its ns_per_uav_step with BM_Ring's.
void BM_RingNetwork(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  ScenarioSpec s = ring_spec(n);
  s.comm.delay = 0.2;
  s.comm.loss = 0.3;
  s.comm.on_loss = OnLoss::kHold;
  run_ring(st, s, n);
}
BENCHMARK(BM_RingNetwork)->Arg(1000)->Unit(benchmark::kMillisecond);
}  // namespace
