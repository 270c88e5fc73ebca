// Validation of the scenario parameters: every range, shape and consistency check of a
// ScenarioSpec, in one place (the Python layer only parses types and keys). Each error is
// a SpecError carrying the key path of the field as a scenario TOML file spells it
// (docs/scenarios.md).
#include "uavform/scenario_spec.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>

#include "spec_checks.hpp"

namespace uavform {
namespace {

using namespace spec_checks;

void validate_uavs(const ScenarioSpec& s, int n) {
  if (n < 1) bad("uavs", "at least one UAV is needed");
  for (int i = 0; i < n; ++i) {
    const UavInit& u = s.uavs[i];
    const std::string w = "uavs[" + std::to_string(i) + "].";
    require_coordinates(u.position, w + "position");
    require_positive(u.airspeed, w + "airspeed");
    if (!(u.airspeed <= kMaxSpeed)) {
      bad(w + "airspeed", num(u.airspeed) + " m/s must be <= " + num(kMaxSpeed));
    }
    require_finite(u.flight_path_angle, w + "flight_path_angle");
    require_finite(u.course, w + "course");
    if (std::abs(u.flight_path_angle) >= std::numbers::pi / 2) {
      bad(w + "flight_path_angle", num(u.flight_path_angle) + " rad must be within ±90°");
    }
  }
}

void validate_formation(const ScenarioSpec& s, int n) {
  if (s.topology.n() != n) {
    bad("topology.n",
        std::to_string(s.topology.n()) + " but uavs has " + std::to_string(n) + " entries");
  }
  if (s.offsets.cols() != n) {
    bad("formation.offsets", "expected " + std::to_string(n) + " rows (one per UAV), got " +
                                 std::to_string(s.offsets.cols()));
  }
  require_rows(s.offsets, "formation.offsets");
}

void validate_guidance(const ScenarioSpec& s, int n) {
  require_finite(s.gamma, "guidance.gamma");
  require_positive(s.speed_min, "guidance.speed_min");
  require_finite(s.speed_max, "guidance.speed_max");
  const bool unlimited = s.flight_path_max == std::numeric_limits<double>::infinity();
  if (!unlimited && !(s.flight_path_max > 0.0 && s.flight_path_max <= std::numbers::pi / 2)) {
    bad("guidance.flight_path_max", num(s.flight_path_max) + " must lie in (0, pi/2] rad");
  }
  if (!(s.speed_max > s.speed_min)) {
    bad("guidance.speed_max", num(s.speed_max) + " must be > speed_min = " + num(s.speed_min));
  }
  if (s.bank_max != std::numeric_limits<double>::infinity() &&
      !(s.bank_max > 0.0 && s.bank_max < std::numbers::pi / 2)) {
    bad("guidance.bank_max", num(s.bank_max) + " must lie in (0, pi/2) rad");
  }
  require_non_negative(s.avoidance.radius, "avoidance.radius");
  if (!std::isfinite(s.avoidance.radius)) bad("avoidance.radius", "must be finite");
  require_non_negative(s.avoidance.gain, "avoidance.gain");
  if (!std::isfinite(s.avoidance.gain)) bad("avoidance.gain", "must be finite");
  if (!s.leader.enabled) {
    if (s.frame == FormationFrame::kLeader) {
      bad("formation.frame", "\"leader\" needs a virtual leader (guidance.leader)");
    }
    return;
  }
  const std::string w = "guidance.leader.";
  if (static_cast<int>(s.leader.weights.size()) != n) {
    bad(w + "weights", "expected " + std::to_string(n) + " numbers (one per UAV), got " +
                           std::to_string(s.leader.weights.size()));
  }
  for (int i = 0; i < n; ++i) {
    require_non_negative(s.leader.weights[i], w + "weights[" + std::to_string(i) + "]");
  }
  require_coordinates(s.leader.position0, w + "position");
  require_vector(s.leader.velocity, w + "velocity");
  try {
    (void)LeaderPath(s.leader.position0, s.leader.velocity, s.leader.trajectory,
                     s.frame == FormationFrame::kLeader);
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    const auto colon = what.find(": ");
    bad(w + what.substr(0, colon), what.substr(colon + 2));
  }
}

void validate_noise(const ScenarioSpec& s, int n) {
  require_non_negative(s.noise.position_std, "noise.position_std");
  require_non_negative(s.noise.velocity_std, "noise.velocity_std");
  // The correlation time is used by the Gauss-Markov model only, but kept (and so checked
  // to be finite) when a scenario switches its model.
  require_finite(s.noise.correlation_time, "noise.correlation_time");
  if (s.noise.model == NoiseModel::kGaussMarkov) {
    require_positive(s.noise.correlation_time, "noise.correlation_time");
  }
  require_finite(s.noise.common_fraction, "noise.common_fraction");
  if (!(s.noise.common_fraction >= 0.0 && s.noise.common_fraction <= 1.0)) {
    bad("noise.common_fraction", num(s.noise.common_fraction) + " must be in [0, 1]");
  }
  if (s.noise.bias.size() == 0) return;
  if (s.noise.bias.cols() != n) {
    bad("noise.bias", "expected " + std::to_string(n) + " rows (one per UAV), got " +
                          std::to_string(s.noise.bias.cols()));
  }
  require_rows(s.noise.bias, "noise.bias");
}

// The gains are checked in every mode: a scenario keeps them when its mode is switched.
void validate_sync(const SyncSpec& y) {
  require_finite(y.c, "sync.c");
  if (!(y.c > 0.0 && y.c < 1.0)) bad("sync.c", num(y.c) + " must be in (0, 1)");
  require_positive(y.d, "sync.d");
  require_non_negative(y.K3, "sync.K3");
  require_non_negative(y.K4, "sync.K4");
}

void validate_run(const ScenarioSpec& s) {
  require_positive(s.dt, "dt");
  require_positive(s.duration, "duration");
  const double steps = s.duration / s.dt;
  if (!(steps <= kMaxSteps)) {
    bad("duration", num(s.duration) + " s is " + num(steps) + " steps of dt = " + num(s.dt) +
                        " s, more than the limit of " + num(kMaxSteps) + " steps");
  }
  const double whole = std::round(steps);
  if (whole < 1.0 || std::abs(steps - whole) > 1e-6 * std::max(1.0, steps)) {
    bad("duration", num(s.duration) + " must be a positive multiple of dt = " + num(s.dt));
  }
  if (s.substeps < 1 || s.substeps > kMaxSubsteps) {
    bad("substeps",
        std::to_string(s.substeps) + " must be in [1, " + std::to_string(kMaxSubsteps) + "]");
  }
  if (s.record_every < 1) bad("record_every", std::to_string(s.record_every) + " must be >= 1");
  require_positive(s.settle_threshold, "settle_threshold");
  require_positive(s.max_slot_error, "max_slot_error");
}

}  // namespace

std::pair<double, double> sync_default_gains(SyncMode mode) {
  switch (mode) {
    case SyncMode::kEstimator:
      return {0.2, 0.01};
    case SyncMode::kAcceleration:
      return {0.01, 0.001};
    case SyncMode::kOff:
      break;
  }
  return {0.0, 0.0};
}

void validate(const ScenarioSpec& s) {
  const auto n = static_cast<int>(s.uavs.size());
  validate_uavs(s, n);
  validate_formation(s, n);
  validate_guidance(s, n);
  validate_noise(s, n);
  validate_sync(s.sync);
  validate_run(s);
  spec_checks::validate_air(s, n);
  spec_checks::validate_network(s, n);
  if (s.plant == SimPlant::kPointMass) return;
  // The requested airframe, and the flown one once the inner loop is designed (a designed
  // servo has a trim airspeed > 0).
  const bool designed = s.servo.trim.airspeed != 0.0;
  for (const AirframeParams* p : {&s.inner_loop.airframe, designed ? &s.servo.params : nullptr}) {
    if (p == nullptr) continue;
    try {
      validate(*p);
    } catch (const std::invalid_argument& e) {
      std::string msg = e.what();
      const std::string prefix = "airframe: ";
      if (msg.starts_with(prefix)) msg.erase(0, prefix.size());
      bad("airframe", msg);
    }
  }
  if (designed && (s.servo.trim.airspeed != s.inner_loop.trim_airspeed ||
                   s.servo.trim.altitude != s.inner_loop.trim_altitude)) {
    bad("servo", "designed at " + num(s.servo.trim.airspeed) + " m/s, " +
                     num(s.servo.trim.altitude) + " m, not at the trim the spec asks for (" +
                     num(s.inner_loop.trim_airspeed) + " m/s, " + num(s.inner_loop.trim_altitude) +
                     " m): call design_inner_loop(spec) again");
  }
}

void design_inner_loop(ScenarioSpec& s) {
  if (s.plant == SimPlant::kPointMass) return;
  const InnerLoopSpec& r = s.inner_loop;
  set_inner_loop(s, design_inner_loop(r.airframe, r.trim_airspeed, r.trim_altitude, r.design));
}

void set_inner_loop(ScenarioSpec& s, const InnerLoopDesign& d) {
  const InnerLoopSpec& r = s.inner_loop;
  if (d.trim.airspeed != r.trim_airspeed || d.trim.altitude != r.trim_altitude) {
    bad("servo", "the design is trimmed at " + num(d.trim.airspeed) + " m/s, " +
                     num(d.trim.altitude) + " m, not at trim_airspeed = " + num(r.trim_airspeed) +
                     " m/s, trim_altitude = " + num(r.trim_altitude) + " m");
  }
  s.servo = servo_config(r.airframe, d, r.saturation, r.anti_windup);
  s.linear = d.linear;
}

}  // namespace uavform
