// Gauss–Markov and common-mode position error (docs/sensors.md).
#include "position_error.hpp"

#include <cmath>

namespace uavform::loop {
namespace {

// One step of e⁺ = φ e + σ √(1 − φ²) ξ per axis, or the stationary start e = σ ξ at k = 0
// (for white noise, φ = 0, every step is a fresh σ ξ).
void gauss_markov_step(const PositionErrorModel& pe, std::int64_t k, Eigen::Vector3d& e,
                       NormalStream& rng) {
  if (k == 0 || pe.phi == 0.0) {
    for (int a = 0; a < 3; ++a) e[a] = pe.sigma * rng.normal();
    return;
  }
  for (int a = 0; a < 3; ++a) e[a] = pe.phi * e[a] + pe.drive * rng.normal();
}

}  // namespace

PositionErrorModel PositionErrorModel::make(const NoiseSpec& noise, double dt) {
  PositionErrorModel pe;
  const bool gauss_markov = noise.model == NoiseModel::kGaussMarkov;
  pe.sigma = noise.position_std;
  pe.active = pe.sigma > 0.0 && (gauss_markov || noise.common_fraction > 0.0);
  if (!pe.active) return pe;
  pe.common = noise.common_fraction > 0.0;
  pe.phi = gauss_markov ? std::exp(-dt / noise.correlation_time) : 0.0;
  // 1 − φ² = −expm1(−2 dt/τ), accurate when dt ≪ τ.
  pe.drive = gauss_markov ? pe.sigma * std::sqrt(-std::expm1(-2.0 * dt / noise.correlation_time))
                          : pe.sigma;
  pe.common_weight = std::sqrt(noise.common_fraction);
  pe.indep_weight = std::sqrt(1.0 - noise.common_fraction);
  return pe;
}

void start_common_error(const PositionErrorModel& pe, std::uint64_t seed, std::uint64_t run,
                        CommonPositionError& common) {
  common.e.setZero();
  if (pe.common) {
    common.rng = NormalStream(domain_stream_key(StreamDomain::kCommonNoise, seed, run, 0));
  }
}

void advance_common_error(const PositionErrorModel& pe, std::int64_t k,
                          CommonPositionError& common) {
  if (pe.common) gauss_markov_step(pe, k, common.e, common.rng);
}

Eigen::Vector3d position_error(const PositionErrorModel& pe, std::int64_t k,
                               const CommonPositionError& common, Eigen::Vector3d& indep,
                               NormalStream& rng) {
  gauss_markov_step(pe, k, indep, rng);
  if (!pe.common) return pe.indep_weight * indep;
  return pe.common_weight * common.e + pe.indep_weight * indep;
}

}  // namespace uavform::loop
