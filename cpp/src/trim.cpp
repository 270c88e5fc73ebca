// Trim (Newton on the scaled force/moment balance) and numerical linearization into the
// paper's orderings, Eqs. (7)–(13), in deviation variables (docs/airframe.md).
#include "uavform/trim.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "uavform/atmosphere.hpp"

namespace uavform {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

std::string num(double v, int precision = 4) {
  std::ostringstream os;
  os.precision(precision);
  os << v;
  return os.str();
}

// Trim unknowns: alpha, beta, elevator, aileron, rudder, tau = throttle^2 (thrust is linear
// in tau, so a needed thrust below the idle value shows up as tau < 0 instead of a
// singular Jacobian).
using Unknowns = Eigen::Matrix<double, 6, 1>;
using Residual = Eigen::Matrix<double, 6, 1>;

struct TrimRequest {
  double airspeed, altitude, gamma, rho;
};

State trim_state(const TrimRequest& r, const Unknowns& y, double throttle) {
  State x = State::Zero();
  const double alpha = y[0], beta = y[1];
  x[kPd] = -r.altitude;
  x[kU] = r.airspeed * std::cos(alpha) * std::cos(beta);
  x[kV] = r.airspeed * std::sin(beta);
  x[kW] = r.airspeed * std::sin(alpha) * std::cos(beta);
  x[kTheta] = alpha + std::asin(std::clamp(std::sin(r.gamma) / std::cos(beta), -1.0, 1.0));
  x[kElevator] = y[2];
  x[kAileron] = y[3];
  x[kRudder] = y[4];
  x[kThrottle] = throttle;
  return x;
}

Residual scaled_residual(const AirframeParams& p, const State& x, double rho, double airspeed) {
  ModelOptions opt;
  opt.clip_commands = false;
  Control u;
  u << x[kElevator], x[kAileron], x[kRudder], x[kThrottle];
  const State dx = derivative(p, x, u, opt);
  const double qs = 0.5 * rho * airspeed * airspeed * p.S;
  Residual res;
  res << p.mass * dx[kU] / qs, p.mass * dx[kV] / qs, p.mass * dx[kW] / qs,
      p.Jx * dx[kP] / (qs * p.b), p.Jy * dx[kQ] / (qs * p.c), p.Jz * dx[kR] / (qs * p.b);
  return res;
}

Residual residual_of(const AirframeParams& p, const TrimRequest& r, const Unknowns& y) {
  // The thrust law depends on throttle^2 only; evaluate it through an equivalent
  // throttle that reproduces tau (negative tau: a thrust below idle).
  State x = trim_state(r, y, 0.0);
  ModelOptions opt;
  opt.clip_commands = false;
  opt.thrust = false;
  Control u;
  u << x[kElevator], x[kAileron], x[kRudder], 0.0;
  State dx = derivative(p, x, u, opt);
  const double va = r.airspeed;
  const double thrust =
      0.5 * r.rho * p.S_prop * p.C_prop * (p.k_motor * p.k_motor * y[5] - va * va);
  dx[kU] += thrust / p.mass;
  const double qs = 0.5 * r.rho * va * va * p.S;
  Residual res;
  res << p.mass * dx[kU] / qs, p.mass * dx[kV] / qs, p.mass * dx[kW] / qs,
      p.Jx * dx[kP] / (qs * p.b), p.Jy * dx[kQ] / (qs * p.c), p.Jz * dx[kR] / (qs * p.b);
  return res;
}

void check_finite(double v, const char* name) {
  if (!std::isfinite(v)) {
    throw std::invalid_argument(std::string("trim: ") + name + " = " + num(v) + " must be finite");
  }
}

}  // namespace

State TrimPoint::state(double heading) const {
  State x = State::Zero();
  x[kPd] = -altitude;
  x[kU] = airspeed * std::cos(alpha) * std::cos(beta);
  x[kV] = airspeed * std::sin(beta);
  x[kW] = airspeed * std::sin(alpha) * std::cos(beta);
  x[kTheta] = theta;
  x[kPsi] = heading;
  x[kElevator] = elevator;
  x[kAileron] = aileron;
  x[kRudder] = rudder;
  x[kThrottle] = throttle;
  return x;
}

Control TrimPoint::controls() const {
  Control u;
  u << elevator, aileron, rudder, throttle;
  return u;
}

Eigen::Matrix<double, 6, 1> trim_residual(const AirframeParams& p, const TrimPoint& t) {
  return scaled_residual(p, t.state(), isa_density(t.altitude), t.airspeed);
}

TrimPoint trim(const AirframeParams& p, double airspeed, double altitude, double flight_path_angle,
               const TrimOptions& opt) {
  validate(p);
  check_finite(airspeed, "airspeed");
  check_finite(altitude, "altitude");
  check_finite(flight_path_angle, "flight_path_angle");
  if (!(airspeed > 0.0)) {
    throw std::invalid_argument("trim: airspeed = " + num(airspeed) + " m/s must be > 0");
  }
  if (std::abs(flight_path_angle) >= std::numbers::pi / 2) {
    throw std::invalid_argument("trim: flight_path_angle = " + num(flight_path_angle) +
                                " rad must be within (-pi/2, pi/2)");
  }
  // The atmosphere model covers the ISA troposphere only: an altitude outside it is outside
  // the envelope this trim can be computed in (docs/airframe.md).
  if (altitude < kIsaFloor || altitude > kIsaTropopause) {
    throw TrimError("trim: altitude = " + num(altitude, 10) + " m is outside the envelope limit [" +
                    num(kIsaFloor, 10) + ", " + num(kIsaTropopause, 10) +
                    "] m (the ISA troposphere of the atmosphere model)");
  }
  // The aerodynamic model is incompressible: at Mach 1 it has long stopped describing any
  // aircraft (and far beyond, the forces overflow).
  const double speed_of_sound = std::sqrt(kIsaGamma * kIsaR * (kIsaT0 - kIsaLapse * altitude));
  if (airspeed >= speed_of_sound) {
    throw TrimError("trim: airspeed = " + num(airspeed, 10) +
                    " m/s is beyond the envelope limit Mach 1 (" + num(speed_of_sound, 10) +
                    " m/s at this altitude; the aerodynamic model is incompressible)");
  }
  const TrimRequest req{airspeed, altitude, flight_path_angle, isa_density(altitude)};

  Unknowns y;
  y << 0.05, 0.0, 0.0, 0.0, 0.0, 0.25;
  Residual r = residual_of(p, req, y);
  int it = 0;
  bool converged = r.lpNorm<Eigen::Infinity>() < opt.tolerance;
  for (; it < opt.max_iterations && !converged; ++it) {
    Eigen::Matrix<double, 6, 6> J;
    for (int j = 0; j < 6; ++j) {
      const double h = 1e-6 * std::max(1.0, std::abs(y[j]));
      Unknowns yp = y, ym = y;
      yp[j] += h;
      ym[j] -= h;
      J.col(j) = (residual_of(p, req, yp) - residual_of(p, req, ym)) / (2.0 * h);
    }
    const Unknowns step = J.colPivHouseholderQr().solve(-r);
    if (!step.allFinite()) break;
    // Backtracking on the residual norm; the angle-of-attack step is limited so Newton
    // does not jump across the stall into the flat-plate branch.
    double lambda = 1.0;
    const double max_alpha_step = 0.1;
    if (std::abs(step[0]) > max_alpha_step) lambda = max_alpha_step / std::abs(step[0]);
    const double r0 = r.norm();
    Unknowns y_new = y + lambda * step;
    Residual r_new = residual_of(p, req, y_new);
    while (r_new.norm() > (1.0 - 1e-4 * lambda) * r0 && lambda > 1e-6) {
      lambda *= 0.5;
      y_new = y + lambda * step;
      r_new = residual_of(p, req, y_new);
    }
    if (!(r_new.norm() < r0)) break;  // stalled: no descent direction
    y = y_new;
    r = r_new;
    converged = r.lpNorm<Eigen::Infinity>() < opt.tolerance;
  }

  const std::string where = "trim at airspeed " + num(airspeed) + " m/s, altitude " +
                            num(altitude) + " m, flight-path angle " +
                            num(flight_path_angle * kRadToDeg) + " deg: ";
  if (!converged) {
    // Diagnose: can the wing carry the weight below the stall angle?
    const double qs = 0.5 * req.rho * airspeed * airspeed * p.S;
    const double cl_needed = p.mass * kGravity * std::cos(flight_path_angle) / qs;
    double cl_max = -1e300;
    for (int k = 0; k <= 1000; ++k) {
      cl_max = std::max(cl_max, lift_coefficient(p, p.alpha0 * k / 1000.0));
    }
    cl_max += std::abs(p.C_L_delta_e) * p.elevator_max;
    if (cl_needed > cl_max) {
      throw TrimError(where + "stall limit: level flight needs C_L = " + num(cl_needed) +
                      " but the wing gives at most " + num(cl_max) +
                      " below the stall angle alpha0 = " + num(p.alpha0 * kRadToDeg) +
                      " deg (airspeed too low)");
    }
    // Can the elevator hold the pitching moment C_m0 + C_m_alpha alpha + C_m_delta_e de = 0
    // (no pitch rate in trim) anywhere between the stall angles? C_m is linear in alpha, so
    // the smallest elevator needed is at one end of the band, or zero inside it.
    if (p.C_m_delta_e != 0.0) {
      auto de_needed = [&](double a) { return -(p.C_m0 + p.C_m_alpha * a) / p.C_m_delta_e; };
      const double lo = de_needed(-p.alpha0), hi = de_needed(p.alpha0);
      const double least = (lo > 0.0) == (hi > 0.0) ? std::min(std::abs(lo), std::abs(hi)) : 0.0;
      if (least > p.elevator_max) {
        throw TrimError(where + "elevator limit: the pitching moment needs |elevator| >= " +
                        num(least * kRadToDeg) + " deg at every alpha below stall, beyond +/-" +
                        num(p.elevator_max * kRadToDeg) + " deg");
      }
    }
    throw TrimError(where + "no force/moment balance found (scaled residual " +
                    num(r.lpNorm<Eigen::Infinity>()) + " after " + std::to_string(it) +
                    " Newton iterations)");
  }

  const double alpha = y[0];
  if (alpha >= p.alpha0) {
    throw TrimError(where + "stall limit: alpha = " + num(alpha * kRadToDeg) +
                    " deg reaches the stall angle alpha0 = " + num(p.alpha0 * kRadToDeg) +
                    " deg (airspeed too low)");
  }
  if (alpha <= -p.alpha0) {
    throw TrimError(where + "negative stall limit: alpha = " + num(alpha * kRadToDeg) + " deg");
  }
  const double tau = y[5];
  const double tmin = p.throttle_min, tmax = p.throttle_max;
  if (tau < tmin * tmin) {
    throw TrimError(where + "throttle limit: the balance needs less thrust than throttle_min = " +
                    num(tmin) + " gives (descent too steep or airspeed too high for idle)");
  }
  const double throttle = std::sqrt(tau);
  if (throttle > tmax) {
    throw TrimError(where + "throttle limit: needs throttle " + num(throttle) +
                    " > throttle_max = " + num(tmax) + " (airspeed or climb beyond full thrust)");
  }
  auto check_surface = [&](double v, double lim, const char* name) {
    if (std::abs(v) > lim) {
      throw TrimError(where + name + " limit: needs " + num(v * kRadToDeg) + " deg, beyond +/-" +
                      num(lim * kRadToDeg) + " deg");
    }
  };
  check_surface(y[2], p.elevator_max, "elevator");
  check_surface(y[3], p.aileron_max, "aileron");
  check_surface(y[4], p.rudder_max, "rudder");

  TrimPoint t;
  t.airspeed = airspeed;
  t.altitude = altitude;
  t.flight_path_angle = flight_path_angle;
  t.alpha = alpha;
  t.beta = y[1];
  t.theta = trim_state(req, y, throttle)[kTheta];
  t.elevator = y[2];
  t.aileron = y[3];
  t.rudder = y[4];
  t.throttle = throttle;
  t.iterations = it;
  t.residual = trim_residual(p, t).lpNorm<Eigen::Infinity>();
  return t;
}

AeroState aero_state_at_trim(const TrimPoint& t) {
  AeroState z = AeroState::Zero();
  z[kZV] = t.airspeed;
  z[kZAlpha] = t.alpha;
  z[kZBeta] = t.beta;
  z[kZTheta] = t.theta;
  z[kZElevator] = t.elevator;
  z[kZAileron] = t.aileron;
  z[kZRudder] = t.rudder;
  z[kZThrottle] = t.throttle;
  return z;
}

AeroState aero_state_derivative(const AirframeParams& p, const AeroState& z, const Control& u,
                                double altitude) {
  const double va = z[kZV], alpha = z[kZAlpha], beta = z[kZBeta];
  State x;
  x << 0.0, 0.0, -altitude, va * std::cos(alpha) * std::cos(beta), va * std::sin(beta),
      va * std::sin(alpha) * std::cos(beta), z[kZPhi], z[kZTheta], z[kZPsi], z[kZP], z[kZQ], z[kZR],
      z[kZElevator], z[kZAileron], z[kZRudder], z[kZThrottle];
  ModelOptions opt;
  opt.clip_commands = false;
  const State dx = derivative(p, x, u, opt);
  const double uu = x[kU], vv = x[kV], ww = x[kW];
  AeroState dz;
  dz[kZV] = (uu * dx[kU] + vv * dx[kV] + ww * dx[kW]) / va;
  dz[kZAlpha] = (uu * dx[kW] - ww * dx[kU]) / (uu * uu + ww * ww);
  dz[kZBeta] = (dx[kV] * va - vv * dz[kZV]) / (va * va * std::cos(beta));
  dz.segment<10>(kZPhi) = dx.segment<10>(kPhi);
  return dz;
}

LinearModel linearize(const AirframeParams& p, const TrimPoint& t, const LinearizeOptions& opt) {
  validate(p);
  if (!(t.airspeed > 0.0) || !std::isfinite(t.airspeed)) {
    throw std::invalid_argument("linearize: trim_point.airspeed = " + num(t.airspeed) +
                                " must be > 0");
  }
  const AeroState z0 = aero_state_at_trim(t);
  const Control u0 = t.controls();
  const double h = t.altitude;
  const bool five = opt.method == DiffMethod::kFivePoint;
  const double rel = opt.step > 0.0 ? opt.step : (five ? 1e-3 : 1e-6);

  // Derivative of f along one coordinate of (z, u), step scaled by the variable's size
  // (speed by the airspeed, angles and throttle by 1).
  auto jacobian_column = [&](auto&& eval, double scale) {
    const double s = rel * scale;
    if (five) {
      return AeroState((eval(-2.0 * s) - 8.0 * eval(-s) + 8.0 * eval(s) - eval(2.0 * s)) /
                       (12.0 * s));
    }
    return AeroState((eval(s) - eval(-s)) / (2.0 * s));
  };

  LinearModel m;
  for (int j = 0; j < kAeroStateSize; ++j) {
    const double scale = j == kZV ? t.airspeed : 1.0;
    m.A.col(j) = jacobian_column(
        [&](double d) {
          AeroState z = z0;
          z[j] += d;
          return aero_state_derivative(p, z, u0, h);
        },
        scale);
  }
  for (int j = 0; j < kControlSize; ++j) {
    m.B.col(j) = jacobian_column(
        [&](double d) {
          Control u = u0;
          u[j] += d;
          return aero_state_derivative(p, z0, u, h);
        },
        1.0);
  }

  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) m.A_lon(r, c) = m.A(kLonStates[r], kLonStates[c]);
    for (int c = 0; c < 2; ++c) m.B_lon(r, c) = m.B(kLonStates[r], kLonInputs[c]);
  }
  for (int r = 0; r < 7; ++r) {
    for (int c = 0; c < 7; ++c) m.A_lat(r, c) = m.A(kLatStates[r], kLatStates[c]);
    for (int c = 0; c < 2; ++c) m.B_lat(r, c) = m.B(kLatStates[r], kLatInputs[c]);
  }
  m.C_lon.setZero();
  m.C_lon(0, 0) = 1.0;  // V
  m.C_lon(1, 2) = 1.0;  // theta
  m.C_lat.setZero();
  m.C_lat(0, 2) = 1.0;  // psi

  double cross = 0.0;
  for (int r : kLonStates) {
    for (int c : kLatStates) cross = std::max(cross, std::abs(m.A(r, c)));
    for (int c : kLatInputs) cross = std::max(cross, std::abs(m.B(r, c)));
  }
  for (int r : kLatStates) {
    for (int c : kLonStates) cross = std::max(cross, std::abs(m.A(r, c)));
    for (int c : kLonInputs) cross = std::max(cross, std::abs(m.B(r, c)));
  }
  m.max_cross_coupling = cross;
  return m;
}

}  // namespace uavform
