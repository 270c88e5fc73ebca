// Nonlinear 6-DOF fixed-wing dynamics (docs/airframe.md): Beard & McLain aerodynamics,
// rigid-body equations in NED with 3-2-1 Euler angles, first-order actuator lags, RK4.
#pragma once

#include <Eigen/Core>

#include "uavform/airframe.hpp"

namespace uavform {

// 6-DOF state: NED position, body velocity, Euler angles, body rates, actuator states.
enum StateIndex : int {
  kPn = 0,
  kPe,
  kPd,
  kU,
  kV,
  kW,
  kPhi,
  kTheta,
  kPsi,
  kP,
  kQ,
  kR,
  kElevator,
  kAileron,
  kRudder,
  kThrottle,
};
inline constexpr int kStateSize = 16;
// Actuator commands in the order of the actuator states.
enum ControlIndex : int { kCmdElevator = 0, kCmdAileron, kCmdRudder, kCmdThrottle };
inline constexpr int kControlSize = 4;

using State = Eigen::Matrix<double, kStateSize, 1>;
using Control = Eigen::Matrix<double, kControlSize, 1>;

// Switches for the physics checks (torque-free body, free fall) and for studies.
struct ModelOptions {
  bool aerodynamics = true;
  bool thrust = true;
  bool gravity = true;
  bool clip_commands = true;  // actuator commands limited to the airframe's deflection limits
};

struct Wrench {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // body axes [N]
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();  // body axes [N m]
};

// Air data from the body velocity (no wind): airspeed, angle of attack, sideslip.
struct AirData {
  double airspeed;
  double alpha;
  double beta;
};
AirData air_data(const State& x);

// Lift coefficient with the flat-plate blend past stall (docs/airframe.md).
double lift_coefficient(const AirframeParams& p, double alpha);

// Forces and moments in body axes at state x (deflections from the actuator states),
// including gravity when enabled.
Wrench forces_moments(const AirframeParams& p, const State& x, const ModelOptions& opt);

// dx/dt for the 16-state model under actuator commands u.
State derivative(const AirframeParams& p, const State& x, const Control& u,
                 const ModelOptions& opt = {});

// One classical RK4 step of length dt with commands held (zero-order hold).
void rk4_step(const AirframeParams& p, State& x, const Control& u, double dt,
              const ModelOptions& opt = {});

// In moving air (docs/wind.md, Beard & McLain 2012 ch. 4): the state's body velocities
// (u, v, w) are ground-relative, and the aerodynamics and thrust see the air-relative
// velocity, the body velocity minus the wind rotated into body axes. `wind_ned` is the wind
// in NED [m/s] (north, east, down), held over the step. With a zero wind these give the
// still-air results (to rounding: use the still-air overloads where bit-identity matters).

// The wind rotated into body axes at the state's attitude.
Eigen::Vector3d body_wind(const State& x, const Eigen::Vector3d& wind_ned);
// The state with air-relative body velocities (what air_data and the controller read).
State air_relative_state(const State& x, const Eigen::Vector3d& wind_ned);
State derivative(const AirframeParams& p, const State& x, const Control& u,
                 const Eigen::Vector3d& wind_ned, const ModelOptions& opt = {});
void rk4_step(const AirframeParams& p, State& x, const Control& u, double dt,
              const Eigen::Vector3d& wind_ned, const ModelOptions& opt = {});

// Clip commands to the airframe's limits.
Control clip_controls(const AirframeParams& p, const Control& u);

}  // namespace uavform

#include <Eigen/Core>
#include <optional>
#include <string>

namespace uavform {

using StateSeries = Eigen::Matrix<double, Eigen::Dynamic, kStateSize, Eigen::RowMajor>;
using ControlSeries = Eigen::Matrix<double, Eigen::Dynamic, kControlSize, Eigen::RowMajor>;

struct OpenLoopResult {
  StateSeries states;  // (steps + 1) x 16, cut at divergence
  bool diverged = false;
  std::optional<double> diverged_at;  // time of the first non-finite or exploding state
  std::string reason;                 // why the run was stopped (empty when it was not)
};

// Why a state can no longer be trusted, or an empty string: non-finite entries, airspeed
// beyond `max_airspeed`, |pitch| beyond 89.9 deg (the Euler-angle singularity),
// or altitude outside the ISA troposphere model.
std::string divergence_reason(const State& x, double max_airspeed);

// Integrates one aircraft from x0 with commands u_trim + offsets.row(k) held over
// [k dt, (k+1) dt) (zero-order hold); offsets has one row per step. RK4 with `substeps`
// plant steps per command step. Stops (and reports) when the state stops being finite
// or the airspeed exceeds 10x its initial value.
OpenLoopResult fly_open_loop(const AirframeParams& p, const State& x0, const Control& u_trim,
                             const Eigen::Ref<const ControlSeries>& offsets, double dt,
                             int substeps = 1, const ModelOptions& opt = {});

}  // namespace uavform
