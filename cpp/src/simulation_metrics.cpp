// The run's metrics from its recorded rows (docs/metrics.md): the settling time (the first
// record after the last one with the formation error at or above the threshold) and the
// steady-state error (the RMS of the formation error over the last quarter of the run).
#include <cmath>
#include <limits>

#include "simulation_loop.hpp"

namespace uavform::loop {

void metrics(const ScenarioSpec& s, SimulationOutput& out) {
  const Eigen::Index N = out.records;
  if (out.diverged || N == 0) return;
  // Only the rows after the last transition of the slots count (docs/metrics.md).
  const double t0 = s.events.empty() ? 0.0 : metrics_start(s);
  Eigen::Index first = 0;
  while (first < N && out.time[first] < t0) ++first;
  Eigen::Index last_above = first - 1;
  for (Eigen::Index r = first; r < N; ++r) {
    if (out.formation_error[r] >= s.settle_threshold) last_above = r;
  }
  out.settling_time.reset();
  if (last_above < N - 1) out.settling_time = out.time[last_above + 1];
  const double t_start = std::max(0.75 * out.time[N - 1], t0);
  double acc = 0.0;
  int count = 0;
  for (Eigen::Index r = 0; r < N; ++r) {
    if (out.time[r] >= t_start) {
      acc += out.formation_error[r] * out.formation_error[r];
      ++count;
    }
  }
  // No sample in the window (a transition of the slots that ends after the run): no steady
  // state to measure.
  out.steady_state_error =
      count ? std::sqrt(acc / count) : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace uavform::loop
