// Integral-servo inner loop, Eqs. (14)–(19) (docs/inner_loop.md).
#include "uavform/servo.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

#include "uavform/place.hpp"

namespace uavform {
namespace {

std::string modes_to_string(const Eigen::VectorXcd& v) {
  std::ostringstream os;
  os.precision(6);
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i) os << ", ";
    os << v[i].real();
    if (v[i].imag() != 0.0) os << (v[i].imag() > 0 ? "+" : "-") << std::abs(v[i].imag()) << "j";
  }
  return os.str();
}

Eigen::VectorXcd closed_loop_poles(const AugmentedPair& p, const ServoGain& K) {
  const Eigen::Matrix<double, 8, 8> Acl = p.A - p.B * K;
  return Acl.eigenvalues();
}

void check_poles(const Eigen::Ref<const Eigen::VectorXcd>& poles, const char* name) {
  if (poles.size() != 8) {
    throw SpecError(name,
                    "expected 8 poles (augmented channel), got " + std::to_string(poles.size()));
  }
}

// One channel's gain. An input the design cannot honour (poles it cannot assign, weights the
// Riccati solver cannot use) is a SpecError whose path is that channel's key ("Q: ..." becomes
// "Q_lon: ..."; anything else is headed by `key`), so that a scenario reports it at its key
// path. An airframe that cannot be controlled stays a ControllabilityError.
template <class Design>
ServoGain channel_gain(const char* channel, const char* key, Design&& design) {
  try {
    return design();
  } catch (const ControllabilityError&) {
    throw;
  } catch (const std::exception& e) {
    const std::string msg = e.what();
    if (msg.size() > 2 && (msg[0] == 'Q' || msg[0] == 'R') && msg[1] == ':' && msg[2] == ' ')
      throw SpecError(msg.substr(0, 1) + "_" + channel, msg.substr(3));
    throw SpecError(key, msg);
  }
}

std::string shape(Eigen::Index rows, Eigen::Index cols) {
  return "(" + std::to_string(rows) + ", " + std::to_string(cols) + ")";
}

// A matrix of a design request: `rows` × `cols` with finite entries, or empty when `optional`.
void check_request_matrix(const Eigen::MatrixXd& m, Eigen::Index rows, Eigen::Index cols,
                          const std::string& path, bool optional) {
  if (optional && m.size() == 0) return;
  if (m.rows() != rows || m.cols() != cols) {
    throw SpecError(path,
                    "expected shape " + shape(rows, cols) + ", got " + shape(m.rows(), m.cols()));
  }
  if (!m.allFinite()) throw SpecError(path, "entries must be finite");
}

// Poles of a design request: none (the defaults) or 8 finite ones.
void check_request_poles(const Eigen::VectorXcd& poles, const std::string& path) {
  if (poles.size() == 0) return;
  if (poles.size() != 8) {
    throw SpecError(path,
                    "expected 8 poles (augmented channel), got " + std::to_string(poles.size()));
  }
  for (Eigen::Index i = 0; i < poles.size(); ++i) {
    if (!std::isfinite(poles[i].real()) || !std::isfinite(poles[i].imag())) {
      throw SpecError(path, "entries must be finite");
    }
  }
}

void check_request(const ServoDesignSpec& r) {
  switch (r.method) {
    case ServoMethod::kPlace:
      check_request_poles(r.poles_lon, "servo.poles_lon");
      check_request_poles(r.poles_lat, "servo.poles_lat");
      return;
    case ServoMethod::kLqr:
      check_request_matrix(r.Q_lon, 8, 8, "servo.Q_lon", true);
      check_request_matrix(r.R_lon, 2, 2, "servo.R_lon", true);
      check_request_matrix(r.Q_lat, 8, 8, "servo.Q_lat", true);
      check_request_matrix(r.R_lat, 2, 2, "servo.R_lat", true);
      return;
    case ServoMethod::kGiven:
      check_request_matrix(r.K_lon, 2, 8, "servo.K_lon", false);
      check_request_matrix(r.K_lat, 2, 8, "servo.K_lat", false);
      return;
  }
  throw SpecError("servo.method", "unknown design method");
}

// An empty request matrix stands for the identity of that size.
Eigen::MatrixXd or_identity(const Eigen::MatrixXd& m, Eigen::Index n) {
  return m.size() == 0 ? Eigen::MatrixXd(Eigen::MatrixXd::Identity(n, n)) : m;
}

}  // namespace

AugmentedPair augmented_lon(const LinearModel& m) {
  AugmentedPair p;
  p.A.setZero();
  p.B.setZero();
  p.A.topLeftCorner<6, 6>() = m.A_lon;
  p.A.bottomLeftCorner<2, 6>() = m.C_lon;
  p.B.topRows<6>() = m.B_lon;
  return p;
}

AugmentedPair augmented_lat(const LinearModel& m) {
  AugmentedPair p;
  p.A.setZero();
  p.B.setZero();
  p.A.topLeftCorner<7, 7>() = m.A_lat;
  p.A.bottomLeftCorner<1, 7>() = m.C_lat;
  p.B.topRows<7>() = m.B_lat;
  return p;
}

Eigen::VectorXcd default_poles_lon() {
  Eigen::VectorXcd p(8);
  p << std::complex<double>(-6, 4), std::complex<double>(-6, -4), std::complex<double>(-1.5, 1),
      std::complex<double>(-1.5, -1), -4.0, -20.0, -0.8, -1.0;
  return p;
}

Eigen::VectorXcd default_poles_lat() {
  Eigen::VectorXcd p(8);
  p << -12.0, std::complex<double>(-2, 3), std::complex<double>(-2, -3), -1.2, -0.9, -0.7, -20.0,
      -21.0;
  return p;
}

void check_servo_design(const LinearModel& m) {
  struct Channel {
    const char* name;
    AugmentedPair aug;
    Eigen::MatrixXd A, B, C;
  };
  const Channel channels[] = {
      {"longitudinal", augmented_lon(m), m.A_lon, m.B_lon, m.C_lon},
      {"lateral", augmented_lat(m), m.A_lat, m.B_lat, m.C_lat},
  };
  for (const auto& ch : channels) {
    const ServoConditionReport sc = servo_condition_report(ch.A, ch.B, ch.C);
    if (!sc.satisfied) {
      throw ControllabilityError(
          std::string(ch.name) + " channel: servo condition rank [[A, B], [C, 0]] = " +
          std::to_string(sc.rank) + " < n + p = " + std::to_string(sc.required) +
          " (a transmission zero at the origin: the outputs cannot be held at constant "
          "references)");
    }
    const ControllabilityReport cr = controllability_report(ch.aug.A, ch.aug.B);
    if (!cr.controllable) {
      throw ControllabilityError(
          std::string(ch.name) + " channel: augmented pair not controllable (rank " +
          std::to_string(cr.rank) + " < " + std::to_string(cr.n) +
          "); uncontrollable modes: " + modes_to_string(cr.uncontrollable_modes));
    }
  }
}

// The poles a placement obtained against those it was asked for: each requested pole within
// 1e-6 of its magnitude (at least 1) of an obtained one. Farther means the channel is so weakly
// controlled (an elevator that barely pitches the aircraft, say) that the gains' size drowns the
// placement in rounding: its closed loop is not the one designed (docs/inner_loop.md).
void check_placed(const Eigen::VectorXcd& requested, const Eigen::VectorXcd& obtained,
                  const char* name, const ServoGain& K) {
  for (Eigen::Index i = 0; i < requested.size(); ++i) {
    const double miss = (obtained.array() - requested[i]).abs().minCoeff();
    if (!(miss <= 1e-6 * std::max(1.0, std::abs(requested[i])))) {
      std::ostringstream os;
      os << "the placement is lost in rounding for this airframe: pole (" << requested[i].real()
         << ", " << requested[i].imag() << ") came out " << miss << " away, with gains up to "
         << K.cwiseAbs().maxCoeff()
         << "; the channel's controls barely move the aircraft (check its inertia and control "
            "derivatives), or ask for slower poles";
      throw SpecError(name, os.str());
    }
  }
}

ServoGains design_servo_place(const LinearModel& m,
                              const Eigen::Ref<const Eigen::VectorXcd>& poles_lon,
                              const Eigen::Ref<const Eigen::VectorXcd>& poles_lat) {
  check_poles(poles_lon, "poles_lon");
  check_poles(poles_lat, "poles_lat");
  check_servo_design(m);
  const AugmentedPair lon = augmented_lon(m), lat = augmented_lat(m);
  ServoGains g;
  g.K_lon =
      channel_gain("lon", "poles_lon", [&] { return ServoGain(place(lon.A, lon.B, poles_lon)); });
  g.K_lat =
      channel_gain("lat", "poles_lat", [&] { return ServoGain(place(lat.A, lat.B, poles_lat)); });
  g.poles_lon = closed_loop_poles(lon, g.K_lon);
  g.poles_lat = closed_loop_poles(lat, g.K_lat);
  check_placed(poles_lon, g.poles_lon, "poles_lon", g.K_lon);
  check_placed(poles_lat, g.poles_lat, "poles_lat", g.K_lat);
  g.method = "place";
  return g;
}

ServoGains design_servo_lqr(const LinearModel& m, const Eigen::Ref<const Eigen::MatrixXd>& Q_lon,
                            const Eigen::Ref<const Eigen::MatrixXd>& R_lon,
                            const Eigen::Ref<const Eigen::MatrixXd>& Q_lat,
                            const Eigen::Ref<const Eigen::MatrixXd>& R_lat) {
  check_servo_design(m);
  const AugmentedPair lon = augmented_lon(m), lat = augmented_lat(m);
  ServoGains g;
  g.K_lon =
      channel_gain("lon", "Q_lon", [&] { return ServoGain(lqr(lon.A, lon.B, Q_lon, R_lon).K); });
  g.K_lat =
      channel_gain("lat", "Q_lat", [&] { return ServoGain(lqr(lat.A, lat.B, Q_lat, R_lat).K); });
  g.poles_lon = closed_loop_poles(lon, g.K_lon);
  g.poles_lat = closed_loop_poles(lat, g.K_lat);
  g.method = "lqr";
  return g;
}

InnerLoopDesign design_inner_loop(const AirframeParams& p, double airspeed, double altitude,
                                  const ServoDesignSpec& request) {
  try {
    validate(p);
  } catch (const std::invalid_argument& e) {
    std::string msg = e.what();
    if (msg.starts_with("airframe: ")) msg.erase(0, 10);
    throw SpecError("airframe", msg);
  }
  check_request(request);

  InnerLoopDesign d;
  try {
    d.trim = trim(p, airspeed, altitude);
  } catch (const TrimError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    // trim checks its arguments in this order: airspeed finite, altitude finite, airspeed > 0.
    const bool altitude_bad = std::isfinite(airspeed) && !std::isfinite(altitude);
    throw SpecError(altitude_bad ? "trim_altitude" : "trim_airspeed", e.what());
  }
  d.linear = linearize(p, d.trim);
  try {
    switch (request.method) {
      case ServoMethod::kPlace:
        d.gains = design_servo_place(
            d.linear, request.poles_lon.size() ? request.poles_lon : default_poles_lon(),
            request.poles_lat.size() ? request.poles_lat : default_poles_lat());
        break;
      case ServoMethod::kLqr:
        d.gains =
            design_servo_lqr(d.linear, or_identity(request.Q_lon, 8), or_identity(request.R_lon, 2),
                             or_identity(request.Q_lat, 8), or_identity(request.R_lat, 2));
        break;
      case ServoMethod::kGiven:
        d.gains.K_lon = request.K_lon;
        d.gains.K_lat = request.K_lat;
        d.gains.poles_lon = closed_loop_poles(augmented_lon(d.linear), d.gains.K_lon);
        d.gains.poles_lat = closed_loop_poles(augmented_lat(d.linear), d.gains.K_lat);
        d.gains.method = "given";
        break;
    }
  } catch (const SpecError& e) {
    throw SpecError("servo." + e.path(), e.detail());
  }
  return d;
}

ServoConfig servo_config(const AirframeParams& p, const InnerLoopDesign& d, bool saturation,
                         bool anti_windup) {
  ServoConfig c;
  c.params = p;
  c.trim = d.trim;
  c.gains = d.gains;
  c.saturation = saturation;
  c.anti_windup = anti_windup;
  return c;
}

void channel_deviations(const State& x, const TrimPoint& t, LonVector& x_lon, LatVector& x_lat) {
  const AirData ad = air_data(x);
  x_lon << ad.airspeed - t.airspeed, ad.alpha - t.alpha, x[kTheta] - t.theta, x[kQ],
      x[kThrottle] - t.throttle, x[kElevator] - t.elevator;
  x_lat << ad.beta - t.beta, x[kPhi], x[kPsi], x[kP], x[kR], x[kAileron] - t.aileron,
      x[kRudder] - t.rudder;
}

ServoStepResult servo_step_response(const ServoConfig& cfg, const LinearModel& lin, PlantKind plant,
                                    double airspeed_step, double flight_path_step,
                                    double course_step, double duration, double dt) {
  validate(cfg.params);
  for (const auto& [v, name] :
       {std::pair{airspeed_step, "airspeed_step"}, std::pair{flight_path_step, "flight_path_step"},
        std::pair{course_step, "course_step"}}) {
    if (!std::isfinite(v)) throw std::invalid_argument(std::string(name) + " must be finite");
  }
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("dt must be > 0");
  if (!(duration > 0.0) || !std::isfinite(duration)) {
    throw std::invalid_argument("duration must be > 0");
  }
  const auto steps = static_cast<Eigen::Index>(std::llround(duration / dt));
  if (steps < 1) throw std::invalid_argument("duration must be at least one step dt");
  const TrimPoint& t = cfg.trim;
  const ServoReference ref{t.airspeed + airspeed_step, t.theta + flight_path_step, course_step};

  ServoStepResult res;
  res.series.resize(steps + 1, kServoSeriesColumns);
  ServoIntegrators z;

  // Linear plant: exact zero-order-hold transition of x' = A x + B u over dt.
  Eigen::Matrix<double, 13, 13> Phi;
  Eigen::Matrix<double, 13, 4> Gam;
  if (plant == PlantKind::kLinear) {
    Eigen::Matrix<double, 17, 17> M = Eigen::Matrix<double, 17, 17>::Zero();
    M.block<6, 6>(0, 0) = lin.A_lon;
    M.block<7, 7>(6, 6) = lin.A_lat;
    M.block<6, 2>(0, 13) = lin.B_lon;
    M.block<7, 2>(6, 15) = lin.B_lat;
    const Eigen::Matrix<double, 17, 17> E = (M * dt).exp();
    Phi = E.topLeftCorner<13, 13>();
    Gam = E.topRightCorner<13, 4>();
  }
  Eigen::Matrix<double, 13, 1> xbar = Eigen::Matrix<double, 13, 1>::Zero();
  State x = t.state(0.0);
  ModelOptions opt;
  opt.clip_commands = cfg.saturation;

  LonVector x_lon;
  LatVector x_lat;
  auto record = [&](Eigen::Index k, const ServoCommand& cmd) {
    double V, alpha, theta, beta, phi, psi, de, da, dr, dtr, gamma, chi;
    if (plant == PlantKind::kLinear) {
      V = t.airspeed + xbar[0];
      alpha = t.alpha + xbar[1];
      theta = t.theta + xbar[2];
      dtr = t.throttle + xbar[4];
      de = t.elevator + xbar[5];
      beta = t.beta + xbar[6];
      phi = xbar[7];
      psi = xbar[8];
      da = t.aileron + xbar[11];
      dr = t.rudder + xbar[12];
      gamma = theta - alpha;
      chi = psi + beta;
    } else {
      const AirData ad = air_data(x);
      V = ad.airspeed;
      beta = ad.beta;
      theta = x[kTheta];
      phi = x[kPhi];
      psi = x[kPsi];
      de = x[kElevator];
      da = x[kAileron];
      dr = x[kRudder];
      dtr = x[kThrottle];
      const State dx = derivative(cfg.params, x, cmd.command, opt);
      gamma = std::atan2(-dx[kPd], std::hypot(dx[kPn], dx[kPe]));
      chi = std::atan2(dx[kPe], dx[kPn]);
    }
    res.series.row(k) << static_cast<double>(k) * dt, V, gamma, chi, theta, psi, beta, phi, de, da,
        dr, dtr, cmd.saturated ? 1.0 : 0.0;
  };

  for (Eigen::Index k = 0; k <= steps; ++k) {
    if (plant == PlantKind::kLinear) {
      x_lon = xbar.head<6>();
      x_lat = xbar.tail<7>();
    } else {
      channel_deviations(x, t, x_lon, x_lat);
    }
    const ServoCommand cmd = servo_update(cfg, x_lon, x_lat, ref, z, dt);
    record(k, cmd);
    if (k == steps) break;
    if (plant == PlantKind::kLinear) {
      Eigen::Vector4d du;  // (throttle, elevator, aileron, rudder) deviations
      du << cmd.command[kCmdThrottle] - t.throttle, cmd.command[kCmdElevator] - t.elevator,
          cmd.command[kCmdAileron] - t.aileron, cmd.command[kCmdRudder] - t.rudder;
      xbar = Phi * xbar + Gam * du;
      if (!xbar.allFinite() || xbar.cwiseAbs().maxCoeff() > 1e6) {
        res.diverged = true;
        res.reason = "linear state exploded";
      }
    } else {
      rk4_step(cfg.params, x, cmd.command, dt, opt);
      res.reason = divergence_reason(x, 10.0 * t.airspeed);
      res.diverged = !res.reason.empty();
    }
    if (res.diverged) {
      res.diverged_at = static_cast<double>(k + 1) * dt;
      res.series.conservativeResize(k + 1, kServoSeriesColumns);
      break;
    }
  }
  return res;
}

}  // namespace uavform
