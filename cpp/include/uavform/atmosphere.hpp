// International Standard Atmosphere, troposphere (docs/airframe.md, environment).
#pragma once

#include <cmath>

namespace uavform {

inline constexpr double kGravity = 9.80665;        // m/s^2
inline constexpr double kIsaT0 = 288.15;           // K
inline constexpr double kIsaP0 = 101325.0;         // Pa
inline constexpr double kIsaLapse = 0.0065;        // K/m
inline constexpr double kIsaR = 287.05287;         // J/(kg K)
inline constexpr double kIsaTropopause = 11000.0;  // m
inline constexpr double kIsaFloor = -1000.0;       // m, lowest altitude of the model
inline constexpr double kIsaGamma = 1.4;           // ratio of specific heats of air

// Density formula without range check, for the integration loop (a diverging aircraft
// must not throw mid-run: divergence is detected from the state and reported).
inline double isa_density_unchecked(double altitude) noexcept;

// Air density [kg/m^3] at geometric altitude h [m]; valid for -1000 m <= h <= 11000 m.
// Throws std::invalid_argument outside that range.
double isa_density(double altitude);

}  // namespace uavform

inline double uavform::isa_density_unchecked(double altitude) noexcept {
  const double temperature = kIsaT0 - kIsaLapse * altitude;
  const double exponent = kGravity / (kIsaR * kIsaLapse) - 1.0;
  // rho = p / (R T) with p = p0 (T/T0)^(g/(R L)); rho0 = p0 / (R T0).
  return kIsaP0 / (kIsaR * kIsaT0) * std::pow(temperature / kIsaT0, exponent);
}
