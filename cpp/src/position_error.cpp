// Gauss–Markov and common-mode position error (docs/sensors.md).
#include "position_error.hpp"

#include <cmath>

namespace uavform::loop {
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

}  // namespace uavform::loop
