// Inner loop: integral-servo cooperative control, Eqs. (14)–(19), docs/inner_loop.md.
//
// Per channel the plant is augmented with the integral of the tracking error,
// z = ∫ (y − r) dt, giving A_aug = [[A, 0], [C, 0]], B_aug = [[B], [0]] (8 states,
// 2 inputs for both channels), and the law is u = −K1 (x − x_ref) − K2 z (Eq. 19) with the
// state written in error coordinates: output entries relative to their references
// (V − V_ref, θ − θ_ref, ψ − ψ_ref), every other entry its plain deviation from trim.
// Feeding back absolute heading instead would let the lateral loop settle with ψ = ψ_ref
// but with steady sideslip and bank (one output, two inputs: the steady state is not
// unique); in error coordinates the steady state is coordinated flight.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>

#include "uavform/airframe.hpp"
#include "uavform/dynamics.hpp"
#include "uavform/spec_error.hpp"
#include "uavform/trim.hpp"

namespace uavform {

using LonVector = Eigen::Matrix<double, 6, 1>;
using LatVector = Eigen::Matrix<double, 7, 1>;
using ServoGain = Eigen::Matrix<double, 2, 8>;

struct AugmentedPair {
  Eigen::Matrix<double, 8, 8> A;
  Eigen::Matrix<double, 8, 2> B;
};
AugmentedPair augmented_lon(const LinearModel& m);
AugmentedPair augmented_lat(const LinearModel& m);

// Default design poles (docs/inner_loop.md; the paper gives none).
Eigen::VectorXcd default_poles_lon();
Eigen::VectorXcd default_poles_lat();

struct ServoGains {
  ServoGain K_lon = ServoGain::Zero();
  ServoGain K_lat = ServoGain::Zero();
  Eigen::VectorXcd poles_lon;  // achieved: eig(A_aug − B_aug K)
  Eigen::VectorXcd poles_lat;
  std::string method;
};

// Checks controllability of both augmented pairs and the servo condition
// rank [[A, B], [C, 0]] = n + p per channel (what the paper's Eq. (18) means, E4);
// throws ControllabilityError naming the channel and the failed check.
void check_servo_design(const LinearModel& m);

// Pole placement on the augmented pairs (robust multi-input method, place.hpp).
ServoGains design_servo_place(const LinearModel& m,
                              const Eigen::Ref<const Eigen::VectorXcd>& poles_lon,
                              const Eigen::Ref<const Eigen::VectorXcd>& poles_lat);
// LQR on the augmented pairs.
ServoGains design_servo_lqr(const LinearModel& m, const Eigen::Ref<const Eigen::MatrixXd>& Q_lon,
                            const Eigen::Ref<const Eigen::MatrixXd>& R_lon,
                            const Eigen::Ref<const Eigen::MatrixXd>& Q_lat,
                            const Eigen::Ref<const Eigen::MatrixXd>& R_lat);

// How the gains of a design request are made.
enum class ServoMethod { kPlace, kLqr, kGiven };

// A design request (docs/inner_loop.md); only the fields of its method are read.
// place: poles_lon / poles_lat, 8 each (empty: default_poles_lon() / default_poles_lat());
// lqr: Q_lon, Q_lat (8 × 8) and R_lon, R_lat (2 × 2) (empty: identity);
// given: the gains K_lon, K_lat (2 × 8 each) as they are.
struct ServoDesignSpec {
  ServoMethod method = ServoMethod::kPlace;
  Eigen::VectorXcd poles_lon, poles_lat;
  Eigen::MatrixXd Q_lon, R_lon, Q_lat, R_lat;
  Eigen::MatrixXd K_lon, K_lat;
};

// The inner loop at one trim: the trim point, the linear model about it and the gains.
struct InnerLoopDesign {
  TrimPoint trim;
  LinearModel linear;  // the full linearization (linearize), the gains' design model
  ServoGains gains;    // given gains: method "given", poles the achieved ones
};

// The whole inner-loop design in one call: trim(p, airspeed, altitude) for straight level
// flight, linearize about it (five-point differences) and the gains the request asks for,
// the same steps and arithmetic as calling trim, linearize and design_servo_place /
// design_servo_lqr in turn. Bad input is a SpecError whose path is the scenario key:
// "airframe", "trim_airspeed", "trim_altitude", "servo.poles_lon", "servo.Q_lat",
// "servo.K_lon", ...; a trim outside the envelope is TrimError naming the limit, and an
// airframe whose loop cannot be designed ControllabilityError naming the channel.
InnerLoopDesign design_inner_loop(const AirframeParams& p, double airspeed, double altitude,
                                  const ServoDesignSpec& request);

// Everything the control law needs; shared and immutable during a run.
struct ServoConfig {
  AirframeParams params;
  TrimPoint trim;
  ServoGains gains;
  bool saturation = true;   // clip commands to the airframe's limits
  bool anti_windup = true;  // conditional integration while clipped (needs saturation)
};

// The control law's configuration flying design d with airframe p.
ServoConfig servo_config(const AirframeParams& p, const InnerLoopDesign& d, bool saturation = true,
                         bool anti_windup = true);

// Absolute references of the servo outputs.
struct ServoReference {
  double airspeed;
  double pitch;
  double heading;
};

// Controller state (the integrators z of Eq. 19).
struct ServoIntegrators {
  Eigen::Vector2d z_lon = Eigen::Vector2d::Zero();
  double z_lat = 0.0;
};

struct ServoCommand {
  Control command;  // absolute actuator commands (elevator, aileron, rudder, throttle)
  bool saturated;   // any command clipped
  // Per actuator (ControlIndex order): +1 clipped at its upper limit, −1 at its lower, 0 not.
  std::array<signed char, 4> clipped{};
};

namespace detail {
// a wrapped into [−π, π).
inline double wrap_pi(double a) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  if (a >= -std::numbers::pi && a < std::numbers::pi) return a;  // the common case, no fmod
  a = std::fmod(a + std::numbers::pi, two_pi);
  if (a < 0) a += two_pi;
  return a - std::numbers::pi;
}
}  // namespace detail

// One control update at the zero-order-hold instant: the command from the current
// integrators, then z += dt (y − r), frozen per integrator while it would push a clipped
// command further into its limit (anti-windup). x_lon / x_lat are deviations from trim in
// the paper orderings except that x_lat's psi entry is the absolute heading.
// Defined here so that the simulator's step loop, which calls it per UAV and step, can
// inline it.
[[gnu::always_inline]] inline ServoCommand servo_update(const ServoConfig& cfg,
                                                        const LonVector& x_lon,
                                                        const LatVector& x_lat,
                                                        const ServoReference& ref,
                                                        ServoIntegrators& z, double dt) {
  const TrimPoint& t = cfg.trim;
  // Error coordinates: outputs relative to their references (V, θ; ψ wrapped).
  const double e_V = x_lon[0] - (ref.airspeed - t.airspeed);
  const double e_theta = x_lon[2] - (ref.pitch - t.theta);
  const double e_psi = detail::wrap_pi(x_lat[2] - ref.heading);

  // u = −K1 e − K2 z, summed column by column: a column of a 2 × 8 gain is the pair of
  // inputs one state moves (lon: δt, δe; lat: δa, δr).
  const ServoGain& Kl = cfg.gains.K_lon;
  const ServoGain& Kt = cfg.gains.K_lat;
  Eigen::Vector2d k_lon = Kl.col(0) * e_V;
  k_lon += Kl.col(1) * x_lon[1];
  k_lon += Kl.col(2) * e_theta;
  for (int j = 3; j < 6; ++j) k_lon += Kl.col(j) * x_lon[j];
  const Eigen::Vector2d u_lon = -k_lon - (Kl.col(6) * z.z_lon[0] + Kl.col(7) * z.z_lon[1]);
  Eigen::Vector2d k_lat = Kt.col(0) * x_lat[0];
  k_lat += Kt.col(1) * x_lat[1];
  k_lat += Kt.col(2) * e_psi;
  for (int j = 3; j < 7; ++j) k_lat += Kt.col(j) * x_lat[j];
  const Eigen::Vector2d u_lat = -k_lat - Kt.col(7) * z.z_lat;

  // Absolute commands, ordered (elevator, aileron, rudder, throttle).
  Control raw;
  raw << t.elevator + u_lon[1], t.aileron + u_lat[0], t.rudder + u_lat[1], t.throttle + u_lon[0];
  ServoCommand out{raw, false};
  double dir[4] = {0.0, 0.0, 0.0, 0.0};  // +1 clipped at the upper limit, −1 at the lower
  if (cfg.saturation) {
    // clip_controls, written out so that it inlines (the limits in ControlIndex order).
    const AirframeParams& p = cfg.params;
    const double lo[4] = {-p.elevator_max, -p.aileron_max, -p.rudder_max, p.throttle_min};
    const double hi[4] = {p.elevator_max, p.aileron_max, p.rudder_max, p.throttle_max};
    for (int i = 0; i < 4; ++i) {
      out.command[i] = std::clamp(raw[i], lo[i], hi[i]);
      if (out.command[i] < raw[i]) dir[i] = 1.0;
      if (out.command[i] > raw[i]) dir[i] = -1.0;
      if (dir[i] != 0.0) out.saturated = true;
      out.clipped[i] = static_cast<signed char>(dir[i]);
    }
  }

  // Integrators: z' = y − r. Anti-windup: freeze an integrator whose increment would push
  // a clipped command of its channel further into the limit.
  // With no command clipped nothing can freeze (dir = 0), the common case.
  const bool anti_windup = cfg.anti_windup && out.saturated;
  // Whether the increment dz of the integrator behind gain column col would push a clipped
  // command of the channel (inputs i0, i1) further.
  auto pushes = [&](const ServoGain& K, int col, int i0, int i1, double dz) {
    return dir[i0] * (-K(0, col) * dz) > 0.0 || dir[i1] * (-K(1, col) * dz) > 0.0;
  };
  const double dz_V = e_V * dt, dz_theta = e_theta * dt, dz_psi = e_psi * dt;
  if (!(anti_windup && pushes(Kl, 6, kCmdThrottle, kCmdElevator, dz_V))) z.z_lon[0] += dz_V;
  if (!(anti_windup && pushes(Kl, 7, kCmdThrottle, kCmdElevator, dz_theta))) {
    z.z_lon[1] += dz_theta;
  }
  if (!(anti_windup && pushes(Kt, 7, kCmdAileron, kCmdRudder, dz_psi))) z.z_lat += dz_psi;
  return out;
}

// Channel deviations of a 6-DOF state from the trim (psi: absolute heading).
void channel_deviations(const State& x, const TrimPoint& trim, LonVector& x_lon, LatVector& x_lat);

enum class PlantKind { kLinear, kNonlinear };

// One UAV under the inner loop after reference steps at t = 0: airspeed (m/s), flight-path
// angle and course (rad). Columns of `series`: see kServoSeriesColumns.
inline constexpr int kServoSeriesColumns = 13;
// time, airspeed, flight_path_angle, course, pitch, heading, sideslip, bank, elevator,
// aileron, rudder, throttle, saturated
struct ServoStepResult {
  Eigen::Matrix<double, Eigen::Dynamic, kServoSeriesColumns, Eigen::RowMajor> series;
  bool diverged = false;
  double diverged_at = 0.0;
  std::string reason;
};
ServoStepResult servo_step_response(const ServoConfig& cfg, const LinearModel& lin, PlantKind plant,
                                    double airspeed_step, double flight_path_step,
                                    double course_step, double duration, double dt);

}  // namespace uavform
