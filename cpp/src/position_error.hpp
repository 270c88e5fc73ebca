// The position error of the measurement (docs/sensors.md): white (the paper, Eqs. 27–28) or a
// first-order Gauss–Markov process per axis, optionally with a share common to the whole
// formation,
//   e_i = √c e_common + √(1 − c) e_indep,i,
//   e_{k+1} = φ e_k + σ √(1 − φ²) ξ_k,  φ = exp(−dt/τ),  e_0 ~ N(0, σ²) (stationary start),
// (white: φ = 0). The independent part of UAV i is drawn from UAV i's noise stream, the common
// part from one stream of the formation, advanced once per step. The velocity noise stays white
// and independent: the model is that of the GPS position's slow error.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "uavform/noise.hpp"
#include "uavform/scenario_spec.hpp"

namespace uavform::loop {

// What the model of a scenario fixes once. `active` is false for white noise without a common
// part (or no position noise): the measure phase then runs the paper's code unchanged.
struct PositionErrorModel {
  bool active = false;
  bool common = false;         // c > 0: the formation's common stream is drawn
  double sigma = 0.0;          // σ [m]
  double phi = 0.0;            // φ = exp(−dt/τ); 0 for white noise
  double drive = 0.0;          // σ √(1 − φ²): the innovation's standard deviation
  double common_weight = 0.0;  // √c
  double indep_weight = 1.0;   // √(1 − c)

  static PositionErrorModel make(const NoiseSpec& noise, double dt);
};

// The formation's common part: its stream and its current value (one per workspace).
struct CommonPositionError {
  NormalStream rng;
  Eigen::Vector3d e = Eigen::Vector3d::Zero();
};

// Start of a run: the common stream of (seed, run).
void start_common_error(const PositionErrorModel& pe, std::uint64_t seed, std::uint64_t run,
                        CommonPositionError& common);

// One step of e⁺ = φ e + σ √(1 − φ²) ξ per axis, or the stationary start e = σ ξ at k = 0
// (for white noise, φ = 0, every step is a fresh σ ξ). Inline: it runs per UAV per step.
// The three normals are drawn before the state is touched, so that the stores to it cannot be
// taken for stores to the stream's state.
inline void gauss_markov_step(const PositionErrorModel& pe, std::int64_t k, Eigen::Vector3d& e,
                              NormalStream& rng) {
  const double x0 = rng.normal(), x1 = rng.normal(), x2 = rng.normal();
  const Eigen::Vector3d xi(x0, x1, x2);
  if (k == 0 || pe.phi == 0.0) {
    e = pe.sigma * xi;
  } else {
    e = pe.phi * e + pe.drive * xi;
  }
}

// Once per step, before the UAVs measure: the common part at step k (k = 0: the stationary
// start; later: one Gauss–Markov step, or a fresh draw for white noise).
inline void advance_common_error(const PositionErrorModel& pe, std::int64_t k,
                                 CommonPositionError& common) {
  if (pe.common) gauss_markov_step(pe, k, common.e, common.rng);
}

// UAV i's position error at step k: advances its independent part `indep` with three normals
// of its own stream `rng` (x, y, z) and mixes in the common part.
inline Eigen::Vector3d position_error(const PositionErrorModel& pe, std::int64_t k,
                                      const CommonPositionError& common, Eigen::Vector3d& indep,
                                      NormalStream& rng) {
  gauss_markov_step(pe, k, indep, rng);
  if (!pe.common) return pe.indep_weight * indep;
  return pe.common_weight * common.e + pe.indep_weight * indep;
}

}  // namespace uavform::loop
