// Monte Carlo batch runner (docs/montecarlo.md, docs/metrics.md): a pool of threads pulls
// (variant, run) tasks from one atomic counter; every result lands in the slot of its
// (variant, run), so the output never depends on which thread ran what, or in which order.
// The variants' models are built once and shared; each thread owns one Simulation whose
// workspace it resets for every run.
#include "uavform/monte_carlo.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>

#include "network.hpp"
#include "simulation_loop.hpp"
#include "uavform/simulation.hpp"

namespace uavform {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The workers' output budget is checked up front; inside a run it is not checked again.
constexpr std::uint64_t kNoLimit = std::numeric_limits<std::uint64_t>::max();

}  // namespace

RunMetrics reduce_run(const SimulationOutput& out, double t0) {
  RunMetrics m;
  const Eigen::Index N = out.records;
  m.rms_slot_error = Eigen::VectorXd::Constant(out.n, kNaN);
  m.status = out.diverged ? RunStatus::kDiverged : RunStatus::kOk;
  m.diverged_at = out.diverged ? out.diverged_at : kNaN;
  m.diverged_uav = out.diverged ? out.diverged_uav : -1;
  m.peak_formation_error = N > 0 ? out.formation_error.head(N).maxCoeff() : kNaN;
  m.final_formation_error = N > 0 ? out.formation_error[N - 1] : kNaN;
  if (out.diverged || N == 0) {
    m.settling_time = kNaN;
    m.steady_state_error = kNaN;
    return m;
  }
  m.settling_time = out.settling_time ? *out.settling_time : kNaN;
  m.steady_state_error = out.steady_state_error;
  // The window of steady_state_error (docs/metrics.md): samples with t >= max(0.75 t_end, t0).
  const double t_start = std::max(0.75 * out.time[N - 1], t0);
  Eigen::VectorXd acc = Eigen::VectorXd::Zero(out.n);
  int count = 0;
  for (Eigen::Index r = 0; r < N; ++r) {
    if (out.time[r] >= t_start) {
      acc += out.slot_error.row(r).transpose().cwiseAbs2();
      ++count;
    }
  }
  if (count > 0) m.rms_slot_error = (acc / count).cwiseSqrt();
  return m;
}

namespace {

void check_batch_arguments(const std::vector<ScenarioSpec>& specs, std::uint64_t first_run,
                           std::int64_t count, const BatchOptions& options) {
  if (specs.empty()) throw std::invalid_argument("run_batch: specs must hold at least one spec");
  if (count < 0) {
    throw std::invalid_argument("run_batch: count = " + std::to_string(count) + " must be >= 0");
  }
  if (options.workers < 0) {
    throw std::invalid_argument("run_batch: workers = " + std::to_string(options.workers) +
                                " must be >= 0 (0: one per hardware thread)");
  }
  if (options.series_stride < 0) {
    throw std::invalid_argument(
        "run_batch: series_stride = " + std::to_string(options.series_stride) + " must be >= 0");
  }
  if (count > 0 && first_run > std::numeric_limits<std::uint64_t>::max() -
                                   static_cast<std::uint64_t>(count - 1)) {
    throw std::invalid_argument("run_batch: first_run + count overflows the run index");
  }
}

// What every run of a batch shares: the variants' models (validated once), where each
// variant's steady-state window may start (after its slots' last transition), the UAV count,
// and the kept series' stride and length T (0: none).
struct BatchPlan {
  std::vector<std::shared_ptr<const SimulationModel>> models;
  std::vector<double> metrics_t0;
  int variants = 0, n = 0, stride = 0;
  Eigen::Index T = 0;
};

BatchPlan plan_batch(const std::vector<ScenarioSpec>& specs, const BatchOptions& options) {
  BatchPlan p;
  p.variants = static_cast<int>(specs.size());
  p.models.resize(specs.size());
  p.metrics_t0.assign(specs.size(), 0.0);
  for (int v = 0; v < p.variants; ++v) {
    try {
      p.models[v] = make_simulation_model(specs[v]);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("specs[" + std::to_string(v) + "]: " + e.what());
    }
    if (!specs[v].events.empty()) p.metrics_t0[v] = loop::metrics_start(specs[v]);
  }
  p.n = static_cast<int>(specs[0].uavs.size());
  for (int v = 1; v < p.variants; ++v) {
    if (static_cast<int>(specs[v].uavs.size()) != p.n) {
      throw std::invalid_argument("specs[" + std::to_string(v) + "] has " +
                                  std::to_string(specs[v].uavs.size()) + " UAVs but specs[0] has " +
                                  std::to_string(p.n) + ": every variant needs the same UAV count");
    }
  }
  p.stride = options.series_stride;
  if (p.stride > 0) {
    const ScenarioSpec& s0 = specs[0];
    for (int v = 1; v < p.variants; ++v) {
      const ScenarioSpec& s = specs[v];
      if (p.models[v]->records != p.models[0]->records || s.dt != s0.dt ||
          s.record_every != s0.record_every) {
        throw std::invalid_argument("specs[" + std::to_string(v) +
                                    "]: series need the same duration, dt and record_every in "
                                    "every variant");
      }
    }
    p.T = (p.models[0]->records - 1) / p.stride + 1;
  }
  return p;
}

// The batch's own tables (per run: five metrics and n RMS slot errors in doubles, the status
// byte and the diverging UAV's int32; with series, T formation errors and T n slot errors),
// checked against the memory available before any is allocated; their bytes. In long double
// from V and count: no overflow. (One call's tables: a study in chunks, and the copies Python
// makes of them, are not counted here.)
std::uint64_t check_table_budget(const BatchPlan& p, std::int64_t count, std::uint64_t available) {
  const long double table_bytes =
      static_cast<long double>(p.variants) * static_cast<long double>(count) *
      (8.0L * (5 + p.n) + 5.0L +
       (p.stride > 0 ? 8.0L * static_cast<long double>(p.T) * (p.n + 1) : 0.0L));
  if (table_bytes > static_cast<long double>(available)) {
    std::ostringstream os;
    os.precision(4);
    os << static_cast<long double>(p.variants) * static_cast<long double>(count) << " runs need "
       << table_bytes / 1e9L << " GB for their results" << (p.stride > 0 ? " and kept series" : "")
       << ", more than the " << static_cast<long double>(available) / 1e9L << " GB available: "
       << (p.stride > 0 ? "keep fewer samples (a larger series stride) or " : "")
       << "run fewer runs per call";
    throw SpecError(p.stride > 0 ? "keep_series" : "runs", os.str());
  }
  return static_cast<std::uint64_t>(table_bytes);
}

// The result's tables, every run "not run" (NaN metrics) until a worker fills its slot.
BatchResult empty_result(const BatchPlan& p, const std::vector<ScenarioSpec>& specs,
                         std::uint64_t seed, std::uint64_t first_run, std::int64_t count) {
  BatchResult res;
  res.variants = p.variants;
  res.runs = count;
  res.n = p.n;
  res.seed = seed;
  res.first_run = first_run;
  const Eigen::Index total = static_cast<Eigen::Index>(p.variants) * count;
  res.status.assign(static_cast<std::size_t>(total), static_cast<std::int8_t>(RunStatus::kNotRun));
  res.diverged_uav.assign(static_cast<std::size_t>(total), -1);
  for (auto* vec : {&res.diverged_at, &res.settling_time, &res.steady_state_error,
                    &res.peak_formation_error, &res.final_formation_error}) {
    vec->setConstant(total, kNaN);
  }
  res.rms_slot_error.setConstant(total, p.n, kNaN);
  if (p.stride > 0) {
    const ScenarioSpec& s0 = specs[0];
    res.series_time.resize(p.T);
    // The simulator's own time formula (t = k dt at step k), so the grids agree exactly.
    for (Eigen::Index q = 0; q < p.T; ++q) {
      res.series_time[q] = static_cast<double>(q * p.stride * s0.record_every) * s0.dt;
    }
    res.formation_error_series.setConstant(total, p.T, kNaN);
    res.slot_error_series.setConstant(total, p.T * p.n, kNaN);
  }
  return res;
}

// One finished run's metrics and kept series into its slot of the result.
void store_run(const BatchPlan& p, const SimulationOutput& out, double metrics_t0,
               Eigen::Index slot, BatchResult& res) {
  const RunMetrics m = reduce_run(out, metrics_t0);
  res.status[slot] = static_cast<std::int8_t>(m.status);
  res.diverged_uav[slot] = m.diverged_uav;
  res.diverged_at[slot] = m.diverged_at;
  res.settling_time[slot] = m.settling_time;
  res.steady_state_error[slot] = m.steady_state_error;
  res.peak_formation_error[slot] = m.peak_formation_error;
  res.final_formation_error[slot] = m.final_formation_error;
  res.rms_slot_error.row(slot) = m.rms_slot_error.transpose();
  if (p.stride <= 0) return;
  const Eigen::Index keep = std::min<Eigen::Index>(p.T, (out.records + p.stride - 1) / p.stride);
  for (Eigen::Index q = 0; q < keep; ++q) {
    const Eigen::Index r = q * p.stride;
    res.formation_error_series(slot, q) = out.formation_error[r];
    for (int i = 0; i < p.n; ++i) res.slot_error_series(slot, q * p.n + i) = out.slot_error(r, i);
  }
}

// Runs the batch's tasks (run-major: a cancelled batch has finished about the same runs of
// every variant) on `workers` threads, each with one workspace reset for every run; returns
// the runs completed, and rethrows the first failure with its run and variant.
std::int64_t run_tasks(const BatchPlan& p, std::uint64_t seed, std::uint64_t first_run,
                       std::int64_t count, unsigned workers, BatchControl* control,
                       BatchResult& res) {
  const Eigen::Index total = static_cast<Eigen::Index>(p.variants) * count;
  std::atomic<std::int64_t> next{0};
  std::atomic<std::int64_t> done{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&]() {
    std::optional<Simulation> sim;  // this thread's workspace, reset for every run
    for (;;) {
      if (failed.load(std::memory_order_relaxed)) return;
      if (control && control->cancel.load(std::memory_order_relaxed)) return;
      const std::int64_t task = next.fetch_add(1, std::memory_order_relaxed);
      if (task >= total) return;
      const int v = static_cast<int>(task % p.variants);
      const std::int64_t k = task / p.variants;
      const Eigen::Index slot = static_cast<Eigen::Index>(v) * count + k;
      const std::uint64_t run = first_run + static_cast<std::uint64_t>(k);
      try {
        if (sim) {
          sim->reset(p.models[v], seed, run, kNoLimit);
        } else {
          sim.emplace(p.models[v], seed, run, kNoLimit);
        }
        sim->run();
        store_run(p, sim->output(), p.metrics_t0[v], slot, res);
        done.fetch_add(1, std::memory_order_relaxed);
        if (control) control->completed.fetch_add(1, std::memory_order_relaxed);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) {
          try {
            throw;
          } catch (const std::exception& e) {
            error = std::make_exception_ptr(std::runtime_error("run " + std::to_string(run) +
                                                               " of specs[" + std::to_string(v) +
                                                               "]: " + e.what()));
          } catch (...) {
            error = std::current_exception();
          }
        }
        failed.store(true, std::memory_order_relaxed);
        return;
      }
    }
  };
  if (workers == 1) {
    worker();
  } else {
    std::vector<std::jthread> pool;
    pool.reserve(workers);
    for (unsigned w = 0; w < workers; ++w) pool.emplace_back(worker);
  }  // the jthreads join here
  if (error) std::rethrow_exception(error);
  return done.load();
}

}  // namespace

BatchResult run_batch(const std::vector<ScenarioSpec>& specs, std::uint64_t seed,
                      std::uint64_t first_run, std::int64_t count, const BatchOptions& options) {
  check_batch_arguments(specs, first_run, count, options);
  const BatchPlan plan = plan_batch(specs, options);
  const std::uint64_t available = available_memory_bytes();
  const std::uint64_t table_bytes = check_table_budget(plan, count, available);
  BatchResult res = empty_result(plan, specs, seed, first_run, count);
  const std::int64_t total = static_cast<std::int64_t>(plan.variants) * count;
  if (total == 0) return res;
  unsigned workers = options.workers > 0 ? static_cast<unsigned>(options.workers)
                                         : std::max(1u, std::thread::hardware_concurrency());
  workers = static_cast<unsigned>(std::min<std::int64_t>(workers, total));
  // Every worker holds the output buffers of one run.
  const std::uint64_t per_worker = (available - table_bytes) / workers;
  for (const auto& model : plan.models) loop::check_output_budget(*model, per_worker);
  res.completed = run_tasks(plan, seed, first_run, count, workers, options.control, res);
  res.cancelled = res.completed < total;
  return res;
}

}  // namespace uavform
