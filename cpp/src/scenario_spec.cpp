// Validation of the scenario parameters: every range, shape and consistency check of a
// ScenarioSpec, in one place (the Python layer only parses types and keys).
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

#include "uavform/scenario_spec.hpp"

namespace uavform {
namespace {

[[noreturn]] void bad(const std::string& msg) { throw std::invalid_argument("scenario: " + msg); }

std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

void require_finite(double v, const std::string& name) {
  if (!std::isfinite(v)) bad(name + " = " + num(v) + " must be finite");
}

}  // namespace

void validate(const ScenarioSpec& s) {
  const auto n = static_cast<int>(s.uavs.size());
  if (n < 1) bad("uavs: at least one UAV is needed");
  if (s.topology.n() != n) {
    bad("topology has " + std::to_string(s.topology.n()) + " UAVs but uavs has " +
        std::to_string(n));
  }
  if (s.offsets.cols() != n) {
    bad("formation.offsets has " + std::to_string(s.offsets.cols()) + " slots but uavs has " +
        std::to_string(n));
  }
  if (!s.offsets.allFinite()) bad("formation.offsets must be finite");
  for (int i = 0; i < n; ++i) {
    const UavInit& u = s.uavs[i];
    const std::string w = "uavs[" + std::to_string(i) + "].";
    if (!u.position.allFinite()) bad(w + "position must be finite");
    require_finite(u.airspeed, w + "airspeed");
    require_finite(u.flight_path_angle, w + "flight_path_angle");
    require_finite(u.course, w + "course");
    if (!(u.airspeed > 0.0)) bad(w + "airspeed = " + num(u.airspeed) + " must be > 0");
    if (std::abs(u.flight_path_angle) >= std::numbers::pi / 2) {
      bad(w + "flight_path_angle must be within (-pi/2, pi/2)");
    }
  }
  require_finite(s.gamma, "guidance.gamma");
  require_finite(s.speed_min, "guidance.speed_min");
  require_finite(s.speed_max, "guidance.speed_max");
  if (!(s.speed_min > 0.0) || !(s.speed_max > s.speed_min)) {
    bad("guidance: need 0 < speed_min < speed_max, got " + num(s.speed_min) + ", " +
        num(s.speed_max));
  }
  if (s.leader.enabled) {
    if (static_cast<int>(s.leader.weights.size()) != n) {
      bad("guidance.leader.weights has " + std::to_string(s.leader.weights.size()) +
          " entries but uavs has " + std::to_string(n));
    }
    for (int i = 0; i < n; ++i) {
      const double b = s.leader.weights[i];
      if (!std::isfinite(b) || b < 0.0) {
        bad("guidance.leader.weights[" + std::to_string(i) + "] = " + num(b) + " must be >= 0");
      }
    }
    if (!s.leader.position0.allFinite() || !s.leader.velocity.allFinite()) {
      bad("guidance.leader position/velocity must be finite");
    }
  }
  require_finite(s.noise.position_std, "noise.position_std");
  require_finite(s.noise.velocity_std, "noise.velocity_std");
  if (s.noise.position_std < 0.0)
    bad("noise.position_std = " + num(s.noise.position_std) + " must be >= 0");
  if (s.noise.velocity_std < 0.0)
    bad("noise.velocity_std = " + num(s.noise.velocity_std) + " must be >= 0");
  if (s.noise.bias.size() != 0) {
    if (s.noise.bias.cols() != n) bad("noise.bias must have one row per UAV");
    if (!s.noise.bias.allFinite()) bad("noise.bias must be finite");
  }
  if (s.sync.mode != SyncMode::kOff) {
    require_finite(s.sync.c, "sync.c");
    require_finite(s.sync.d, "sync.d");
    require_finite(s.sync.K3, "sync.K3");
    require_finite(s.sync.K4, "sync.K4");
    if (!(s.sync.c > 0.0 && s.sync.c < 1.0))
      bad("sync.c = " + num(s.sync.c) + " must be in (0, 1)");
    if (!(s.sync.d > 0.0)) bad("sync.d = " + num(s.sync.d) + " must be > 0");
    if (s.sync.K3 < 0.0 || s.sync.K4 < 0.0) bad("sync.K3 and sync.K4 must be >= 0");
  }
  require_finite(s.duration, "duration");
  require_finite(s.dt, "dt");
  if (!(s.dt > 0.0)) bad("dt = " + num(s.dt) + " must be > 0");
  if (!(s.duration > 0.0)) bad("duration = " + num(s.duration) + " must be > 0");
  if (s.duration < s.dt) bad("duration must be at least one step dt");
  if (s.substeps < 1) bad("substeps = " + std::to_string(s.substeps) + " must be >= 1");
  if (s.record_every < 1) bad("record_every = " + std::to_string(s.record_every) + " must be >= 1");
  if (!(s.settle_threshold > 0.0)) bad("settle_threshold must be > 0");
  if (!(s.max_slot_error > 0.0)) bad("max_slot_error must be > 0");
  if (s.plant != SimPlant::kPointMass) validate(s.servo.params);
}

}  // namespace uavform
