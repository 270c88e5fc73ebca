// Validation of the [wind] and [turbulence] sections (docs/wind.md): every failure is a
// SpecError with the key path a scenario file spells ("wind.gusts[1].length",
// "turbulence.sigma[0]").
#include <string>

#include "spec_checks.hpp"

namespace uavform::spec_checks {

namespace {

// Wind components [m/s]: finite and within ±kMaxSpeed (spec_checks.hpp), as lengths are
// within ±kMaxCoordinate, so that no wind, path or filter state overflows in a run.
void require_speeds(const Eigen::Vector3d& v, const std::string& path) {
  for (int k = 0; k < 3; ++k) {
    std::string entry = path;
    entry += '[';
    entry += std::to_string(k);
    entry += ']';
    require_within(v[k], kMaxSpeed, entry);
  }
}

void validate_wind(const WindSpec& w) {
  require_speeds(w.steady, "wind.steady");
  for (std::size_t k = 0; k < w.gusts.size(); ++k) {
    const GustSpec& g = w.gusts[k];
    const std::string path = "wind.gusts[" + std::to_string(k) + "]";
    require_non_negative(g.start, path + ".start");
    require_positive(g.length, path + ".length");
    require_within(g.length, kMaxCoordinate, path + ".length");
    require_speeds(g.amplitude, path + ".amplitude");
  }
}

// The explicit sigma and length are checked only where they are used (the Dryden model
// without an intensity table), but must be finite always: a scenario keeps them when its
// model or intensity is switched.
void validate_turbulence(const TurbulenceSpec& t) {
  const bool dryden = t.model == TurbulenceModel::kDryden;
  const bool explicit_values = dryden && t.intensity == TurbulenceIntensity::kExplicit;
  for (int k = 0; k < 3; ++k) {
    std::string idx("[");  // appended, not prepended: GCC 12 warns on "[" + std::string
    idx += std::to_string(k);
    idx += ']';
    require_within(t.sigma[k], kMaxSpeed, "turbulence.sigma" + idx);
    require_within(t.length[k], kMaxCoordinate, "turbulence.length" + idx);
    if (explicit_values) {
      require_non_negative(t.sigma[k], "turbulence.sigma" + idx);
      require_positive(t.length[k], "turbulence.length" + idx);
    }
  }
  require_finite(t.altitude, "turbulence.altitude");
  require_non_negative(t.airspeed, "turbulence.airspeed");
  if (dryden && !explicit_values && !(t.altitude >= 0.0)) {
    bad("turbulence.altitude", num(t.altitude) +
                                   " m (the trim altitude) must be >= 0 to read the "
                                   "turbulence intensity tables");
  }
}

}  // namespace

void validate_air(const ScenarioSpec& s, [[maybe_unused]] int n) {
  validate_wind(s.wind);
  validate_turbulence(s.turbulence);
}

}  // namespace uavform::spec_checks
