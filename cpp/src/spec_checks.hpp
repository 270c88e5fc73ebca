// The checks every part of a scenario's validation uses (scenario_spec.cpp and the
// per-feature validations, air_spec.cpp and network_spec.cpp): each failure is a SpecError
// with the key path of the field as a scenario TOML file spells it. Private to the library.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <sstream>
#include <string>

#include "uavform/scenario_spec.hpp"

namespace uavform::spec_checks {

[[noreturn]] inline void bad(const std::string& path, const std::string& detail) {
  throw SpecError(path, detail);
}

inline std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

inline void require_finite(double v, const std::string& path) {
  if (!std::isfinite(v)) bad(path, num(v) + " must be finite");
}

inline void require_positive(double v, const std::string& path) {
  require_finite(v, path);
  if (!(v > 0.0)) bad(path, num(v) + " must be > 0");
}

inline void require_non_negative(double v, const std::string& path) {
  require_finite(v, path);
  if (!(v >= 0.0)) bad(path, num(v) + " must be >= 0");
}

inline void require_vector(const Eigen::Vector3d& v, const std::string& path) {
  for (int k = 0; k < 3; ++k) require_finite(v[k], path + "[" + std::to_string(k) + "]");
}

// The largest coordinate of a position, a slot offset or a position bias [m], and the
// largest initial airspeed [m/s]. Far beyond any flight the models describe (map
// coordinates reach 1e7 m, the airframes fly a few tens of m/s), and far below the
// magnitude (about 1e154) whose square overflows: beyond it a distance, the slot and
// formation errors of docs/metrics.md, or a speed comes out infinite while the state is
// finite, and the divergence check, which compares the slot errors with 100 times the
// initial ones, can no longer tell.
inline constexpr double kMaxCoordinate = 1e9;
inline constexpr double kMaxSpeed = 1e5;

inline void require_within(double v, double limit, const std::string& path) {
  require_finite(v, path);
  if (!(std::abs(v) <= limit)) {
    bad(path, num(v) + " must lie within [-" + num(limit) + ", " + num(limit) + "]");
  }
}

// A point or a displacement in metres: each coordinate finite and within ±kMaxCoordinate.
inline void require_coordinates(const Eigen::Vector3d& v, const std::string& path) {
  for (int k = 0; k < 3; ++k) {
    require_within(v[k], kMaxCoordinate, path + "[" + std::to_string(k) + "]");
  }
}

// A 3 x n block of coordinates [m] (offsets, biases) given in TOML as n rows of 3 numbers:
// entry [i][k] is column i, row k.
inline void require_rows(const Eigen::Matrix3Xd& m, const std::string& path) {
  for (Eigen::Index i = 0; i < m.cols(); ++i) {
    require_coordinates(m.col(i), path + "[" + std::to_string(i) + "]");
  }
}

// The extensions beyond the paper, each validated in its own file: [wind] and [turbulence]
// (air_spec.cpp), [comm] and [[events]] (network_spec.cpp). n is the number of UAVs.
void validate_air(const ScenarioSpec& s, int n);
void validate_network(const ScenarioSpec& s, int n);

}  // namespace uavform::spec_checks
