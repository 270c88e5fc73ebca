// Monte Carlo batches of the formation simulator (docs/montecarlo.md): R noise realizations
// of V scenario variants on a thread pool, reduced to per-run metrics in C++.
//
// Run k of variant v is simulate(specs[v], seed, first_run + k): its noise comes from
// the streams of (seed, run index, UAV) alone, so a batch gives bit-identical numbers
// whatever the worker count, the split into chunks or the machine that runs a chunk.
// Parameters (the specs' models) are shared read-only by every thread; each thread owns one
// workspace, reset for every run.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <vector>

#include "uavform/simulation.hpp"

namespace uavform {

enum class RunStatus : std::int8_t { kNotRun = -1, kOk = 0, kDiverged = 1 };

// Shared between the caller and the workers of a running batch. Cancellation is
// cooperative: a worker checks `cancel` before it starts a run, so a cancelled batch
// returns every run that had started, finished, and marks the rest kNotRun.
struct BatchControl {
  std::atomic<bool> cancel{false};
  std::atomic<std::int64_t> completed{0};  // runs finished so far (all batches it served)
};

struct BatchOptions {
  int workers = 0;        // threads; 0 = std::thread::hardware_concurrency()
  int series_stride = 0;  // 0: no series; s > 0: keep every s-th recorded sample
  BatchControl* control = nullptr;
};

// Metrics of one run. Steady-state quantities use the window of docs/metrics.md (recorded
// samples with t >= 3/4 of the last recorded time), the window of steady_state_error.
// A diverged run has NaN settling time and steady-state metrics; a run that never
// settles has NaN settling time.
struct RunMetrics {
  RunStatus status = RunStatus::kNotRun;
  double diverged_at = 0.0;  // NaN unless diverged
  int diverged_uav = -1;
  double settling_time = 0.0;
  double steady_state_error = 0.0;
  double peak_formation_error = 0.0;   // largest recorded formation error
  double final_formation_error = 0.0;  // at the last record
  Eigen::VectorXd rms_slot_error;      // (n) RMS slot error of each UAV over the window
};

// The metrics of one run; the RMS slot errors over the steady-state window, which starts at
// max(0.75 t_end, t0) (t0: when the last transition of the slots ends, docs/metrics.md).
RunMetrics reduce_run(const SimulationOutput& out, double t0 = 0.0);

struct BatchResult {
  using Rows = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  int variants = 0;
  std::int64_t runs = 0;  // runs per variant in this batch
  int n = 0;              // UAVs (the same in every variant)
  std::uint64_t seed = 0;
  std::uint64_t first_run = 0;
  // Entry v * runs + k holds run first_run + k of variant v.
  std::vector<std::int8_t> status;  // RunStatus values
  std::vector<std::int32_t> diverged_uav;
  Eigen::VectorXd diverged_at, settling_time, steady_state_error, peak_formation_error,
      final_formation_error;
  Rows rms_slot_error;  // (variants * runs, n)
  // Decimated series (series_stride > 0): samples 0, s, 2s, ... of the recorded grid;
  // a diverged run's rows are NaN after its last record, a run not run is all NaN.
  Eigen::VectorXd series_time;  // (T)
  Rows formation_error_series;  // (variants * runs, T)
  Rows slot_error_series;       // (variants * runs, T * n): sample t, UAV i at t * n + i
  std::int64_t completed = 0;   // runs finished in this batch
  bool cancelled = false;
};

// Runs first_run .. first_run + count - 1 of every spec. Validates every spec first
// (std::invalid_argument naming "specs[v]"); with series, the specs must share the
// recording grid (duration, dt, record_every). Throws OutputTooLarge (simulation.hpp) when
// the workers' output buffers together would exceed the available memory. Exceptions inside a run
// stop the batch and are rethrown after the workers have joined.
BatchResult run_batch(const std::vector<ScenarioSpec>& specs, std::uint64_t seed,
                      std::uint64_t first_run, std::int64_t count,
                      const BatchOptions& options = {});

}  // namespace uavform
