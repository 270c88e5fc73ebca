// The formation simulator: the paper's whole closed loop (Eqs. 1–6, 13, 19, 27–32;
// docs/guidance.md, docs/synchronization.md, docs/metrics.md) and what one run records.
// simulate() runs a Simulation (simulation.hpp) to its end.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "uavform/scenario_spec.hpp"

namespace uavform {

struct SimulationOutput {
  int n = 0;
  Eigen::Index records = 0;
  using Series = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Eigen::VectorXd time;  // (N)
  Series position;       // (N, 3 n): row r holds x, y, z of UAV 0, 1, ...
  Series cross_coupled;  // (N, 3 n): e*_i, zeros when sync is off
  Series airspeed, flight_path_angle, course, pitch, heading, bank, slot_error;  // (N, n)
  Eigen::VectorXd formation_error;                                               // (N)
  // Series of the real-world conditions, recorded only when their feature is on (else 0 x 0):
  Series wind;          // (N, 3 n): the total wind at each UAV, G [m/s] (wind or turbulence on)
  Series ground_speed;  // (N, n): |ground velocity| [m/s] (wind or turbulence on)
  Series active;        // (N, n): 1 while the UAV is in the formation, 0 once lost (events on)
  Series message_age;   // (N, n): mean age of the neighbour data a UAV used [s] (network on)
  // Per link of the topology (its CSR order: receivers in turn, senders in order), when the
  // network or events are on (else empty).
  struct LinkStats {
    std::vector<int> sender, receiver;
    std::vector<std::int64_t> sent, delivered, lost;
    std::vector<double> mean_age, max_age;  // of the data used [s]
  } links;
  bool diverged = false;
  double diverged_at = 0.0;
  int diverged_uav = -1;
  std::string reason;
  std::optional<double> settling_time;
  double steady_state_error = 0.0;  // 0 when diverged; NaN when its window is empty
};

// One run. The noise of UAV i is drawn from NormalStream(stream_key(seed, run, i)). Throws
// OutputTooLarge (simulation.hpp) before allocating when the recorded series would need more
// than max_output_bytes (default: the available memory).
SimulationOutput simulate(const ScenarioSpec& s, std::uint64_t seed, std::uint64_t run = 0,
                          std::optional<std::uint64_t> max_output_bytes = std::nullopt);

// Per-axis estimator gains K3, K4 from two error-dynamics poles (s^2 + K3 s + K4).
std::pair<double, double> estimator_gains(double pole1, double pole2);

}  // namespace uavform
