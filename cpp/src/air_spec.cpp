// Validation of the [wind] and [turbulence] sections (docs/wind.md): every failure is a
// SpecError with the key path a scenario file spells ("wind.gusts[1].length",
// "turbulence.sigma[0]").
#include <string>

#include "spec_checks.hpp"

namespace uavform::spec_checks {

namespace {

void validate_wind(const WindSpec& w) {
  require_vector(w.steady, "wind.steady");
  for (std::size_t k = 0; k < w.gusts.size(); ++k) {
    const GustSpec& g = w.gusts[k];
    const std::string path = "wind.gusts[" + std::to_string(k) + "]";
    require_non_negative(g.start, path + ".start");
    require_positive(g.length, path + ".length");
    require_vector(g.amplitude, path + ".amplitude");
  }
}

// The explicit sigma and length are checked only where they are used (the Dryden model
// without an intensity table), but must be finite always: a scenario keeps them when its
// model or intensity is switched.
void validate_turbulence(const TurbulenceSpec& t) {
  require_vector(t.sigma, "turbulence.sigma");
  require_vector(t.length, "turbulence.length");
  require_finite(t.altitude, "turbulence.altitude");
  require_non_negative(t.airspeed, "turbulence.airspeed");
  if (t.model != TurbulenceModel::kDryden) return;
  if (t.intensity == TurbulenceIntensity::kExplicit) {
    for (int k = 0; k < 3; ++k) {
      const std::string idx = "[" + std::to_string(k) + "]";
      require_non_negative(t.sigma[k], "turbulence.sigma" + idx);
      require_positive(t.length[k], "turbulence.length" + idx);
    }
  } else if (!(t.altitude >= 0.0)) {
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
