// Nonlinear 6-DOF fixed-wing model (docs/airframe.md).
#include "uavform/dynamics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "uavform/atmosphere.hpp"

namespace uavform {

AirData air_data(const State& x) {
  const double u = x[kU], v = x[kV], w = x[kW];
  const double va = std::sqrt(u * u + v * v + w * w);
  AirData d{va, std::atan2(w, u), 0.0};
  d.beta = va > 0.0 ? std::asin(std::clamp(v / va, -1.0, 1.0)) : 0.0;
  return d;
}

double lift_coefficient(const AirframeParams& p, double alpha) {
  const double em = std::exp(-p.M * (alpha - p.alpha0));
  const double ep = std::exp(p.M * (alpha + p.alpha0));
  const double sigma = (1.0 + em + ep) / ((1.0 + em) * (1.0 + ep));
  const double sa = std::sin(alpha);
  const double flat = 2.0 * (alpha >= 0.0 ? 1.0 : -1.0) * sa * sa * std::cos(alpha);
  return (1.0 - sigma) * (p.C_L0 + p.C_L_alpha * alpha) + sigma * flat;
}

Wrench forces_moments(const AirframeParams& p, const State& x, const ModelOptions& opt) {
  Wrench w;
  const double de = x[kElevator], da = x[kAileron], dr = x[kRudder], dt = x[kThrottle];
  const double rho = isa_density_unchecked(-x[kPd]);
  const AirData ad = air_data(x);
  const double va = ad.airspeed;

  if (opt.gravity) {
    const double mg = p.mass * kGravity;
    const double st = std::sin(x[kTheta]), ct = std::cos(x[kTheta]);
    const double sp = std::sin(x[kPhi]), cp = std::cos(x[kPhi]);
    w.force += Eigen::Vector3d(-mg * st, mg * ct * sp, mg * ct * cp);
  }
  if (opt.aerodynamics && va > 1e-6) {
    const double qbar = 0.5 * rho * va * va;
    const double alpha = ad.alpha, beta = ad.beta;
    const double pr = x[kP], qr = x[kQ], rr = x[kR];
    const double cq = p.c / (2.0 * va), bq = p.b / (2.0 * va);
    const double cl_lin = p.C_L0 + p.C_L_alpha * alpha;
    const double cd = p.C_Dp + cl_lin * cl_lin / (std::numbers::pi * p.e * p.aspect_ratio());
    const double lift =
        qbar * p.S * (lift_coefficient(p, alpha) + p.C_L_q * cq * qr + p.C_L_delta_e * de);
    const double drag = qbar * p.S * (cd + p.C_D_q * cq * qr + p.C_D_delta_e * de);
    const double ca = std::cos(alpha), sa = std::sin(alpha);
    const double side = qbar * p.S *
                        (p.C_Y0 + p.C_Y_beta * beta + p.C_Y_p * bq * pr + p.C_Y_r * bq * rr +
                         p.C_Y_delta_a * da + p.C_Y_delta_r * dr);
    w.force += Eigen::Vector3d(-drag * ca + lift * sa, side, -drag * sa - lift * ca);
    const double roll = qbar * p.S * p.b *
                        (p.C_l0 + p.C_l_beta * beta + p.C_l_p * bq * pr + p.C_l_r * bq * rr +
                         p.C_l_delta_a * da + p.C_l_delta_r * dr);
    const double pitch =
        qbar * p.S * p.c * (p.C_m0 + p.C_m_alpha * alpha + p.C_m_q * cq * qr + p.C_m_delta_e * de);
    const double yaw = qbar * p.S * p.b *
                       (p.C_n0 + p.C_n_beta * beta + p.C_n_p * bq * pr + p.C_n_r * bq * rr +
                        p.C_n_delta_a * da + p.C_n_delta_r * dr);
    w.moment += Eigen::Vector3d(roll, pitch, yaw);
  }
  if (opt.thrust) {
    const double exit = p.k_motor * dt;
    w.force.x() += 0.5 * rho * p.S_prop * p.C_prop * (exit * exit - va * va);
  }
  return w;
}

Control clip_controls(const AirframeParams& p, const Control& u) {
  Control c;
  c[kCmdElevator] = std::clamp(u[kCmdElevator], -p.elevator_max, p.elevator_max);
  c[kCmdAileron] = std::clamp(u[kCmdAileron], -p.aileron_max, p.aileron_max);
  c[kCmdRudder] = std::clamp(u[kCmdRudder], -p.rudder_max, p.rudder_max);
  c[kCmdThrottle] = std::clamp(u[kCmdThrottle], p.throttle_min, p.throttle_max);
  return c;
}

namespace {

// The rigid body and the actuators under the wrench fm (computed at the air-relative state).
State rigid_body_derivative(const AirframeParams& p, const State& x, const Control& u_in,
                            const Wrench& fm, const ModelOptions& opt) {
  const Control u = opt.clip_commands ? clip_controls(p, u_in) : u_in;
  State dx;

  const double uu = x[kU], vv = x[kV], ww = x[kW];
  const double phi = x[kPhi], theta = x[kTheta], psi = x[kPsi];
  const double pr = x[kP], qr = x[kQ], rr = x[kR];
  const double sp = std::sin(phi), cp = std::cos(phi);
  const double st = std::sin(theta), ct = std::cos(theta);
  const double ss = std::sin(psi), cs = std::cos(psi);

  // Body-to-NED rotation (3-2-1).
  dx[kPn] = ct * cs * uu + (sp * st * cs - cp * ss) * vv + (cp * st * cs + sp * ss) * ww;
  dx[kPe] = ct * ss * uu + (sp * st * ss + cp * cs) * vv + (cp * st * ss - sp * cs) * ww;
  dx[kPd] = -st * uu + sp * ct * vv + cp * ct * ww;

  const double inv_m = 1.0 / p.mass;
  dx[kU] = rr * vv - qr * ww + fm.force.x() * inv_m;
  dx[kV] = pr * ww - rr * uu + fm.force.y() * inv_m;
  dx[kW] = qr * uu - pr * vv + fm.force.z() * inv_m;

  dx[kPhi] = pr + (qr * sp + rr * cp) * st / ct;
  dx[kTheta] = qr * cp - rr * sp;
  dx[kPsi] = (qr * sp + rr * cp) / ct;

  const double g = p.Jx * p.Jz - p.Jxz * p.Jxz;
  const double g1 = p.Jxz * (p.Jx - p.Jy + p.Jz) / g;
  const double g2 = (p.Jz * (p.Jz - p.Jy) + p.Jxz * p.Jxz) / g;
  const double g3 = p.Jz / g, g4 = p.Jxz / g;
  const double g5 = (p.Jz - p.Jx) / p.Jy, g6 = p.Jxz / p.Jy;
  const double g7 = ((p.Jx - p.Jy) * p.Jx + p.Jxz * p.Jxz) / g, g8 = p.Jx / g;
  const double l = fm.moment.x(), m = fm.moment.y(), n = fm.moment.z();
  dx[kP] = g1 * pr * qr - g2 * qr * rr + g3 * l + g4 * n;
  dx[kQ] = g5 * pr * rr - g6 * (pr * pr - rr * rr) + m / p.Jy;
  dx[kR] = g7 * pr * qr - g1 * qr * rr + g4 * l + g8 * n;

  dx[kElevator] = (u[kCmdElevator] - x[kElevator]) / p.T_elevator;
  dx[kAileron] = (u[kCmdAileron] - x[kAileron]) / p.T_aileron;
  dx[kRudder] = (u[kCmdRudder] - x[kRudder]) / p.T_rudder;
  dx[kThrottle] = (u[kCmdThrottle] - x[kThrottle]) / p.T_throttle;
  return dx;
}

}  // namespace

State derivative(const AirframeParams& p, const State& x, const Control& u,
                 const ModelOptions& opt) {
  return rigid_body_derivative(p, x, u, forces_moments(p, x, opt), opt);
}

Eigen::Vector3d body_wind(const State& x, const Eigen::Vector3d& wind_ned) {
  const double sp = std::sin(x[kPhi]), cp = std::cos(x[kPhi]);
  const double st = std::sin(x[kTheta]), ct = std::cos(x[kTheta]);
  const double ss = std::sin(x[kPsi]), cs = std::cos(x[kPsi]);
  const double n = wind_ned.x(), e = wind_ned.y(), d = wind_ned.z();
  // The transpose of the body-to-NED rotation (3-2-1).
  return {ct * cs * n + ct * ss * e - st * d,
          (sp * st * cs - cp * ss) * n + (sp * st * ss + cp * cs) * e + sp * ct * d,
          (cp * st * cs + sp * ss) * n + (cp * st * ss - sp * cs) * e + cp * ct * d};
}

State air_relative_state(const State& x, const Eigen::Vector3d& wind_ned) {
  State xa = x;
  xa.segment<3>(kU) -= body_wind(x, wind_ned);
  return xa;
}

State derivative(const AirframeParams& p, const State& x, const Control& u,
                 const Eigen::Vector3d& wind_ned, const ModelOptions& opt) {
  return rigid_body_derivative(p, x, u, forces_moments(p, air_relative_state(x, wind_ned), opt),
                               opt);
}

void rk4_step(const AirframeParams& p, State& x, const Control& u, double dt,
              const Eigen::Vector3d& wind_ned, const ModelOptions& opt) {
  const State k1 = derivative(p, x, u, wind_ned, opt);
  const State k2 = derivative(p, x + 0.5 * dt * k1, u, wind_ned, opt);
  const State k3 = derivative(p, x + 0.5 * dt * k2, u, wind_ned, opt);
  const State k4 = derivative(p, x + dt * k3, u, wind_ned, opt);
  x += (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

void rk4_step(const AirframeParams& p, State& x, const Control& u, double dt,
              const ModelOptions& opt) {
  const State k1 = derivative(p, x, u, opt);
  const State k2 = derivative(p, x + 0.5 * dt * k1, u, opt);
  const State k3 = derivative(p, x + 0.5 * dt * k2, u, opt);
  const State k4 = derivative(p, x + dt * k3, u, opt);
  x += (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

}  // namespace uavform

#include <stdexcept>
#include <string>

namespace uavform {

std::string divergence_reason(const State& x, double max_airspeed) {
  if (!x.allFinite()) return "non-finite state";
  if (air_data(x).airspeed > max_airspeed)
    return "airspeed beyond " + std::to_string(max_airspeed) + " m/s";
  if (std::abs(std::cos(x[kTheta])) < 1e-3)
    return "pitch reached +/-90 deg (Euler-angle singularity)";
  const double h = -x[kPd];
  if (h < -1000.0 || h > 11000.0)
    return "altitude " + std::to_string(h) + " m outside the ISA model";
  return {};
}

OpenLoopResult fly_open_loop(const AirframeParams& p, const State& x0, const Control& u_trim,
                             const Eigen::Ref<const ControlSeries>& offsets, double dt,
                             int substeps, const ModelOptions& opt) {
  validate(p);
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    throw std::invalid_argument("fly_open_loop: dt = " + std::to_string(dt) + " must be > 0");
  }
  if (substeps < 1) {
    throw std::invalid_argument("fly_open_loop: substeps = " + std::to_string(substeps) +
                                " must be >= 1");
  }
  if (!x0.allFinite()) throw std::invalid_argument("fly_open_loop: initial state must be finite");
  if (!u_trim.allFinite() || !offsets.allFinite()) {
    throw std::invalid_argument("fly_open_loop: deflections must be finite");
  }
  const Eigen::Index steps = offsets.rows();
  OpenLoopResult res;
  res.states.resize(steps + 1, kStateSize);
  res.states.row(0) = x0.transpose();
  State x = x0;
  const double va0 = std::max(1.0, air_data(x0).airspeed);
  const double h = dt / substeps;
  for (Eigen::Index k = 0; k < steps; ++k) {
    const Control u = u_trim + offsets.row(k).transpose();
    for (int s = 0; s < substeps; ++s) rk4_step(p, x, u, h, opt);
    if (std::string why = divergence_reason(x, 10.0 * va0); !why.empty()) {
      res.diverged = true;
      res.reason = std::move(why);
      res.diverged_at = static_cast<double>(k + 1) * dt;
      res.states.conservativeResize(k + 1, kStateSize);
      return res;
    }
    res.states.row(k + 1) = x.transpose();
  }
  return res;
}

}  // namespace uavform
