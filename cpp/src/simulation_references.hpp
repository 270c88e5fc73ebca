// The references phase of the step (docs/guidance.md): the inner loop's references
// integrate the guidance's rate commands (Eq. 14) or follow the desired velocity
// (integrated), held in the speed band and by the optional protections (the flight-path
// limit, the reference anti-windup). Included by simulation_phases.cpp only, so that the
// step loop inlines it.
#pragma once

#include <algorithm>
#include <cmath>

#include "simulation_loop.hpp"
#include "uavform/guidance.hpp"
#include "uavform/servo.hpp"

namespace uavform::loop {

// Which ways the protections of the references forbid them to move (docs/guidance.md).
// Held in their band: the flight-path reference at ±flight_path_max; with reference
// anti-windup, while the actuator that has to follow them is clipped: a throttle clipped at
// its top (bottom) holds V_ref and γ_ref against increase (decrease) — in the steady state they
// ask for a higher (lower) energy rate, whatever the servo's immediate throttle gain —, an
// elevator clipped at its nose-up (nose-down) limit holds γ_ref against increase
// (decrease), an aileron or rudder clipped the way a larger course
// reference would push it holds χ_ref against increase (and the other way against decrease);
// and V_ref is drawn toward the aircraft's airspeed when the clipped throttle cannot bring the
// aircraft back to it (throttle_bounded).
enum Hold : unsigned { kFree = 0, kNoIncrease = 1, kNoDecrease = 2 };

// The hold of a clip direction (+1 at the upper limit: no increase).
inline unsigned hold_of(int clipped) {
  return clipped > 0 ? kNoIncrease : (clipped < 0 ? kNoDecrease : kFree);
}

struct ReferenceHold {
  unsigned airspeed = kFree;
  unsigned flight_path = kFree;
  unsigned course = kFree;
};

// The hold of the course reference by the lateral commands' clips: a larger ψ_ref moves the
// command of lateral input r by +K_lat(r, ψ) (u = −K e with e_ψ = ψ − ψ_ref), so a command
// clipped at its upper limit holds χ_ref against increase when that gain is positive and
// against decrease when it is negative.
inline unsigned course_hold(const ServoGain& K_lat, const ServoCommand& cmd) {
  unsigned h = kFree;
  const int inputs[2] = {kCmdAileron, kCmdRudder};
  for (int r = 0; r < 2; ++r) {
    const double push = cmd.clipped[inputs[r]] * K_lat(r, 2);
    h |= hold_of((push > 0.0) - (push < 0.0));
  }
  return h;
}

[[gnu::always_inline]] inline ReferenceHold reference_hold(const SimulationModel& m,
                                                           const ServoCommand& cmd,
                                                           double gamma_ref) {
  const ScenarioSpec& s = m.spec;
  ReferenceHold h;
  if (gamma_ref >= s.flight_path_max) h.flight_path |= kNoIncrease;
  if (gamma_ref <= -s.flight_path_max) h.flight_path |= kNoDecrease;
  if (m.reference_anti_windup && cmd.saturated) {
    const unsigned thr = hold_of(cmd.clipped[kCmdThrottle]);
    h.airspeed |= thr;
    h.flight_path |= thr;
    // A positive elevator pitches the nose down (C_mδe < 0): its upper limit is nose-down.
    h.flight_path |= hold_of(-cmd.clipped[kCmdElevator]);
    h.course = course_hold(s.servo.gains.K_lat, cmd);
  }
  return h;
}

// The air-relative airspeed the controller reads, at the end of the step.
template <bool C>
[[gnu::always_inline]] inline double airspeed_now(const SimulationModel& m, const UavWork& u) {
  if (m.linear) return m.spec.servo.trim.airspeed + u.lon[0];
  return (C && m.air.on) ? (u.vel - u.air.wind).norm() : u.vel.norm();
}

// Under the reference anti-windup: how long the throttle must have been clipped the same way
// before V_ref is drawn toward the airspeed, and how fast it is drawn then [s].
inline constexpr double kThrottleClipPersistence = 1.0;
inline constexpr double kReferenceTrackingTime = 2.0;

// V_ref after the step, `next`, under the reference anti-windup while the throttle is
// clipped: held against the way the throttle cannot take the aircraft (at idle not lowered,
// at full throttle not raised), and, once the clip has lasted kThrottleClipPersistence,
// drawn toward the aircraft's airspeed with the time constant kReferenceTrackingTime when
// the aircraft is past V_ref that way (faster at idle, slower at full throttle) —
// back-calculation, so that an airspeed error the throttle cannot remove does not build up
// in the servo. In the speed band.
template <bool C>
[[gnu::always_inline]] inline double throttle_bounded(const SimulationModel& m,
                                                      const ServoCommand& cmd, const UavWork& u,
                                                      double next) {
  const ScenarioSpec& s = m.spec;
  if (!(m.reference_anti_windup && cmd.saturated)) return next;
  const int thr = cmd.clipped[kCmdThrottle];
  if (thr == 0) return next;
  const double V = std::clamp(airspeed_now<C>(m, u), s.speed_min, s.speed_max);
  // Only a clip that lasts: the brief ones of a gust would drag V_ref about at random.
  const bool lasting = std::abs(u.throttle_clipped_for) >= kThrottleClipPersistence;
  const double gain = lasting ? std::min(1.0, m.dt / kReferenceTrackingTime) : 0.0;
  if (thr < 0) {
    next = std::max(next, u.V_ref);
    return V > next ? next + gain * (V - next) : next;
  }
  next = std::min(next, u.V_ref);
  return V < next ? next + gain * (V - next) : next;
}

// A rate that would move a held reference a forbidden way is zeroed.
inline double held(double rate, unsigned hold) {
  if ((rate > 0.0 && (hold & kNoIncrease)) || (rate < 0.0 && (hold & kNoDecrease))) return 0.0;
  return rate;
}

// The servo's references: r += dt · ṙ (Eq. 14) with the speed held inside the band, or
// (integrated) those of the desired velocity v_d += dt · a; the protections hold them as
// reference_hold says (with `integrated`, by taking the held directions out of a).
template <bool C>
[[gnu::always_inline]] inline void references(const SimulationModel& m, const RateCommand& rc,
                                              const Eigen::Vector3d& a, const ServoCommand& cmd,
                                              UavWork& u) {
  const ScenarioSpec& s = m.spec;
  const double dt = m.dt;
  // The paper's references; also those of the anti-windup while no command is clipped and
  // no flight-path limit is set, where it holds nothing (the same bits, at less work).
  if (m.kinematic && (!m.protect_references || (!cmd.saturated && !m.flight_path_limited))) {
    double vdot = rc.airspeed_rate;
    const double next = u.V_ref + dt * vdot;
    if ((next > s.speed_max && vdot > 0.0) || (next < s.speed_min && vdot < 0.0)) vdot = 0.0;
    u.V_ref += dt * vdot;
    u.gamma_ref += dt * rc.flight_path_rate;
    u.chi_ref += dt * rc.course_rate;
    u.throttle_clipped_for = 0.0;  // read only by the anti-windup: the throttle is free
    return;
  }
  if (m.reference_anti_windup) {  // how long the throttle has been clipped the same way
    const int thr = cmd.clipped[kCmdThrottle];
    const double was = u.throttle_clipped_for;
    u.throttle_clipped_for =
        thr > 0 ? (was > 0.0 ? was + dt : dt) : (thr < 0 ? (was < 0.0 ? was - dt : -dt) : 0.0);
  }
  const ReferenceHold hold =
      m.protect_references ? reference_hold(m, cmd, u.gamma_ref) : ReferenceHold{};
  if (m.kinematic) {
    double vdot = held(rc.airspeed_rate, hold.airspeed);
    const double next = u.V_ref + dt * vdot;
    if ((next > s.speed_max && vdot > 0.0) || (next < s.speed_min && vdot < 0.0)) vdot = 0.0;
    u.V_ref = throttle_bounded<C>(m, cmd, u, u.V_ref + dt * vdot);
    u.gamma_ref += dt * held(rc.flight_path_rate, hold.flight_path);
    u.gamma_ref = std::clamp(u.gamma_ref, -s.flight_path_max, s.flight_path_max);
    u.chi_ref += dt * held(rc.course_rate, hold.course);
    return;
  }
  Eigen::Vector3d da = a;
  if (hold.airspeed != kFree || hold.flight_path != kFree || hold.course != kFree) {
    Eigen::Vector3d v = u.v_desired;  // the directions at the current air-relative v_d
    if ((C && m.air.on)) v -= u.air.estimate;
    const double speed = v.norm(), h = std::hypot(v.x(), v.y());
    if (speed > 0.0 && h > 0.0) {
      // Along v_d, and perpendicular to it in its vertical plane (the way γ grows).
      const Eigen::Vector3d along = v / speed;
      const Eigen::Vector3d up{-along.z() * v.x() / h, -along.z() * v.y() / h, h / speed};
      // Horizontal and to the right of it: the way χ grows.
      const Eigen::Vector3d right{-v.y() / h, v.x() / h, 0.0};
      const double a_along = a.dot(along), a_up = a.dot(up), a_right = a.dot(right);
      if (held(a_along, hold.airspeed) == 0.0) da -= a_along * along;
      if (held(a_up, hold.flight_path) == 0.0) da -= a_up * up;
      if (held(a_right, hold.course) == 0.0) da -= a_right * right;
    }
  }
  u.v_desired += dt * da;
  Eigen::Vector3d vc = u.v_desired;  // in wind: the air-relative v_d − ŵ (docs/wind.md)
  if ((C && m.air.on)) vc -= u.air.estimate;
  if (m.reference_anti_windup && cmd.saturated) {
    // The air-relative v_d rescaled to the speed throttle_bounded keeps.
    const double speed = vc.norm();
    const double banded = std::clamp(speed, s.speed_min, s.speed_max);
    const double bounded = throttle_bounded<C>(m, cmd, u, banded);
    if (speed > 0.0 && bounded != banded) {
      const Eigen::Vector3d scaled = vc * (bounded / speed);
      u.v_desired += scaled - vc;
      vc = scaled;
    }
  }
  const double hv = std::hypot(vc.x(), vc.y());
  u.V_ref = std::clamp(vc.norm(), s.speed_min, s.speed_max);
  u.gamma_ref = std::clamp(std::atan2(vc.z(), hv), -s.flight_path_max, s.flight_path_max);
  // Unwrap the course command: no jump at ±180°.
  u.chi_ref += detail::wrap_pi(std::atan2(vc.y(), vc.x()) - u.chi_ref);
}

}  // namespace uavform::loop
