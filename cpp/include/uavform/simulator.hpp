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
  bool diverged = false;
  double diverged_at = 0.0;
  int diverged_uav = -1;
  std::string reason;
  std::optional<double> settling_time;
  double steady_state_error = 0.0;
};

// One run. The noise of UAV i is drawn from NormalStream(stream_key(seed, run, i)). Throws
// OutputTooLarge (simulation.hpp) before allocating when the recorded series would need more
// than max_output_bytes (default: the available memory).
SimulationOutput simulate(const ScenarioSpec& s, std::uint64_t seed, std::uint64_t run = 0,
                          std::optional<std::uint64_t> max_output_bytes = std::nullopt);

// Per-axis estimator gains K3, K4 from two error-dynamics poles (s^2 + K3 s + K4).
std::pair<double, double> estimator_gains(double pole1, double pole2);

}  // namespace uavform
