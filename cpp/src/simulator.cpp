// Formation simulator (SPEC §4–§7, §10): measurements (Eqs. 27–29), synchronization
// (Eqs. 30–32), consensus guidance (Eq. 2) with its conversion (Eqs. 3–6), the integral
// servo (Eq. 19) and the plants, stepped with a zero-order hold at dt.
#include "uavform/simulator.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

#include "uavform/guidance.hpp"
#include "uavform/noise.hpp"

namespace uavform {
namespace {

using Vec13 = Eigen::Matrix<double, 13, 1>;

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

// Zero-order-hold transition of the block-diagonal linear plant over h: x+ = Φ x + Γ u,
// u = (δt, δe, δa, δr) deviations.
struct LinearTransition {
  Eigen::Matrix<double, 6, 6> Phi_lon = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 2> Gam_lon = Eigen::Matrix<double, 6, 2>::Zero();
  Eigen::Matrix<double, 7, 7> Phi_lat = Eigen::Matrix<double, 7, 7>::Zero();
  Eigen::Matrix<double, 7, 2> Gam_lat = Eigen::Matrix<double, 7, 2>::Zero();

  static LinearTransition make(const LinearModel& m, double h) {
    LinearTransition t;
    Eigen::Matrix<double, 8, 8> Ml = Eigen::Matrix<double, 8, 8>::Zero();
    Ml.topLeftCorner<6, 6>() = m.A_lon * h;
    Ml.topRightCorner<6, 2>() = m.B_lon * h;
    const Eigen::Matrix<double, 8, 8> El = Ml.exp();
    t.Phi_lon = El.topLeftCorner<6, 6>();
    t.Gam_lon = El.topRightCorner<6, 2>();
    Eigen::Matrix<double, 9, 9> Mt = Eigen::Matrix<double, 9, 9>::Zero();
    Mt.topLeftCorner<7, 7>() = m.A_lat * h;
    Mt.topRightCorner<7, 2>() = m.B_lat * h;
    const Eigen::Matrix<double, 9, 9> Et = Mt.exp();
    t.Phi_lat = Et.topLeftCorner<7, 7>();
    t.Gam_lat = Et.topRightCorner<7, 2>();
    return t;
  }
  void apply(const Vec13& x, const Eigen::Vector4d& u, Vec13& out) const {
    out.head<6>().noalias() = Phi_lon * x.head<6>() + Gam_lon * u.head<2>();
    out.tail<7>().noalias() = Phi_lat * x.tail<7>() + Gam_lat * u.tail<2>();
  }
};

// Only the entries the position kinematics need at mid-step: V, α, θ (lon rows 0–2) and
// β, ψ (lat rows 0, 2).
struct MidRows {
  Eigen::Matrix<double, 3, 6> Phi_lon;
  Eigen::Matrix<double, 3, 2> Gam_lon;
  Eigen::Matrix<double, 2, 7> Phi_lat;
  Eigen::Matrix<double, 2, 2> Gam_lat;

  MidRows()
      : Phi_lon(Eigen::Matrix<double, 3, 6>::Zero()),
        Gam_lon(Eigen::Matrix<double, 3, 2>::Zero()),
        Phi_lat(Eigen::Matrix<double, 2, 7>::Zero()),
        Gam_lat(Eigen::Matrix<double, 2, 2>::Zero()) {}
  explicit MidRows(const LinearTransition& t) {
    Phi_lon = t.Phi_lon.topRows<3>();
    Gam_lon = t.Gam_lon.topRows<3>();
    Phi_lat.row(0) = t.Phi_lat.row(0);
    Phi_lat.row(1) = t.Phi_lat.row(2);
    Gam_lat.row(0) = t.Gam_lat.row(0);
    Gam_lat.row(1) = t.Gam_lat.row(2);
  }
};

// sin and cos of a small angle by their Taylor series (|x| <= 0.5: truncation below
// 1e-18, i.e. within rounding of the libm values); larger angles go to libm.
inline void sincos_small(double x, double& s, double& c) {
  if (!(std::abs(x) <= 0.5)) {
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  const double x2 = x * x;
  s = x * (1.0 + x2 * (-1.0 / 6 +
                       x2 * (1.0 / 120 + x2 * (-1.0 / 5040 +
                                               x2 * (1.0 / 362880 +
                                                     x2 * (-1.0 / 39916800 +
                                                           x2 * (1.0 / 6227020800 +
                                                                 x2 * (-1.0 / 1307674368000))))))));
  c = 1.0 +
      x2 * (-0.5 + x2 * (1.0 / 24 +
                         x2 * (-1.0 / 720 +
                               x2 * (1.0 / 40320 +
                                     x2 * (-1.0 / 3628800 +
                                           x2 * (1.0 / 479001600 + x2 * (-1.0 / 87178291200)))))));
}

// Ground velocity of the linear plant: V (cos γ cos χ, cos γ sin χ, sin γ) with
// γ = θ − α, χ = ψ + β in total values (SPEC §4).
inline Eigen::Vector3d linear_velocity(const Vec13& x, const TrimPoint& t) {
  const double V = t.airspeed + x[0];
  const double g = (t.theta + x[2]) - (t.alpha + x[1]);
  const double c = x[8] + (t.beta + x[6]);
  const double cg = std::cos(g), sg = std::sin(g);
  return {V * cg * std::cos(c), V * cg * std::sin(c), V * sg};
}

inline Eigen::Vector3d nonlinear_velocity(const State& x) {
  const double sp = std::sin(x[kPhi]), cp = std::cos(x[kPhi]);
  const double st = std::sin(x[kTheta]), ct = std::cos(x[kTheta]);
  const double ss = std::sin(x[kPsi]), cs = std::cos(x[kPsi]);
  const double u = x[kU], v = x[kV], w = x[kW];
  return {ct * cs * u + (sp * st * cs - cp * ss) * v + (cp * st * cs + sp * ss) * w,
          ct * ss * u + (sp * st * ss + cp * cs) * v + (cp * st * ss - sp * cs) * w,
          -(-st * u + sp * ct * v + cp * ct * w)};
}

// Offset of slot j in G as seen with formation-axes heading psi (x fwd, y left, z up).
inline Eigen::Vector3d rotate_offset(const Eigen::Vector3d& s, double cpsi, double spsi) {
  return {s.x() * cpsi + s.y() * spsi, s.x() * spsi - s.y() * cpsi, s.z()};
}

double wrap_pi(double a) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  if (a >= -std::numbers::pi && a < std::numbers::pi) return a;  // the common case, no fmod
  a = std::fmod(a + std::numbers::pi, two_pi);
  if (a < 0) a += two_pi;
  return a - std::numbers::pi;
}

struct UavWork {
  Vec13 xbar = Vec13::Zero();  // linear plant deviations
  State x6 = State::Zero();    // nonlinear plant
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  Eigen::Vector3d vel = Eigen::Vector3d::Zero();
  ServoIntegrators z;
  double V_ref = 0.0, gamma_ref = 0.0, chi_ref = 0.0;
  Eigen::Vector3d v_desired = Eigen::Vector3d::Zero();  // `integrated` conversion
  Eigen::Vector3d xi = Eigen::Vector3d::Zero();         // sync estimator state
  Eigen::Vector3d e_int = Eigen::Vector3d::Zero();      // ∫ e* dt
  NormalStream rng;
  // Linear plant: course χ = ψ + β at the last step end and its exact cos/sin, from which
  // the mid-step course's are obtained by a small rotation.
  double chi = 0.0, cos_chi = 1.0, sin_chi = 0.0;
};

}  // namespace

std::pair<double, double> estimator_gains(double pole1, double pole2) {
  if (!std::isfinite(pole1) || !std::isfinite(pole2) || !(pole1 < 0.0) || !(pole2 < 0.0)) {
    throw std::invalid_argument("sync: estimator poles must be finite and < 0");
  }
  return {-(pole1 + pole2), pole1 * pole2};
}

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

SimulationOutput simulate(const ScenarioSpec& s, std::uint64_t seed, std::uint64_t run) {
  validate(s);
  const int n = static_cast<int>(s.uavs.size());
  const Topology& g = s.topology;
  const TrimPoint& trim = s.servo.trim;
  const auto steps = static_cast<Eigen::Index>(std::llround(s.duration / s.dt));
  const double dt = s.dt;
  const int sub = s.substeps;
  const double h = dt / sub;
  const bool has_noise = s.noise.position_std > 0.0 || s.noise.velocity_std > 0.0;
  const bool has_bias = s.noise.bias.size() != 0;

  // Output buffers, allocated once at the recording stride.
  SimulationOutput out;
  out.n = n;
  const Eigen::Index nrec = steps / s.record_every + 1;
  // Every recorded entry is written, so the buffers are not zero-filled.
  out.time.resize(nrec);
  out.position.resize(nrec, 3 * static_cast<Eigen::Index>(n));
  out.cross_coupled.resize(nrec, 3 * static_cast<Eigen::Index>(n));
  for (auto* m : {&out.airspeed, &out.flight_path_angle, &out.course, &out.pitch, &out.heading,
                  &out.bank, &out.slot_error}) {
    m->resize(nrec, n);
  }
  out.formation_error.resize(nrec);

  // Workspaces.
  std::vector<UavWork> w(static_cast<std::size_t>(n));
  Eigen::Matrix3Xd meas_pos(3, n), meas_vel(3, n), guide_pos(3, n), estar(3, n), accel(3, n);
  Eigen::Matrix3Xd slot(3, n), rel(3, n);
  Eigen::VectorXd cos_f(n), sin_f(n);
  LinearTransition lt;
  MidRows mid;
  if (s.plant == SimPlant::kLinear) {
    lt = LinearTransition::make(s.linear, h);
    mid = MidRows(LinearTransition::make(s.linear, 0.5 * h));
  }
  ModelOptions mopt;
  mopt.clip_commands = s.servo.saturation;

  for (int i = 0; i < n; ++i) {
    UavWork& u = w[i];
    const UavInit& in = s.uavs[i];
    u.rng = NormalStream(stream_key(seed, run, static_cast<std::uint64_t>(i)));
    u.pos = in.position;
    const double cg = std::cos(in.flight_path_angle), sg = std::sin(in.flight_path_angle);
    u.vel = in.airspeed * Eigen::Vector3d(cg * std::cos(in.course), cg * std::sin(in.course), sg);
    u.V_ref = in.airspeed;
    u.gamma_ref = in.flight_path_angle;
    u.chi_ref = in.course;
    u.v_desired = u.vel;
    if (s.plant == SimPlant::kLinear) {
      // Trim angle of attack, zero rates, sideslip and bank; pitch = γ0 + α*.
      u.xbar[0] = in.airspeed - trim.airspeed;
      u.xbar[2] = in.flight_path_angle + trim.alpha - trim.theta;
      u.xbar[8] = in.course;
      u.chi = in.course + trim.beta;
      u.cos_chi = std::cos(u.chi);
      u.sin_chi = std::sin(u.chi);
    } else if (s.plant == SimPlant::kNonlinear) {
      TrimPoint t0 = trim;
      t0.airspeed = in.airspeed;
      t0.theta = in.flight_path_angle + trim.alpha;
      u.x6 = t0.state(in.course - trim.beta);
      u.x6[kPn] = in.position.x();
      u.x6[kPe] = in.position.y();
      u.x6[kPd] = -in.position.z();
    }
  }

  auto true_velocity = [&](const UavWork& u) -> Eigen::Vector3d {
    switch (s.plant) {
      case SimPlant::kLinear:
        return linear_velocity(u.xbar, trim);
      case SimPlant::kNonlinear:
        return nonlinear_velocity(u.x6);
      case SimPlant::kPointMass:
        break;
    }
    return u.vel;
  };
  auto true_position = [&](const UavWork& u) -> Eigen::Vector3d {
    if (s.plant == SimPlant::kNonlinear) return {u.x6[kPn], u.x6[kPe], -u.x6[kPd]};
    return u.pos;
  };

  const bool velocity_frame = s.frame == FormationFrame::kVelocity;
  const double gamma = s.gamma;
  const double c_sync = s.sync.c, d_sync = s.sync.d, K3 = s.sync.K3, K4 = s.sync.K4;
  double initial_max_slot = 0.0;

  for (Eigen::Index k = 0;; ++k) {
    const double t = static_cast<double>(k) * dt;
    // 1. Truth and measurements (Eqs. 27–28).
    for (int i = 0; i < n; ++i) {
      UavWork& u = w[i];
      // The linear plant's velocity was computed at the end of the last step.
      if (s.plant == SimPlant::kNonlinear || (s.plant == SimPlant::kLinear && k == 0)) {
        u.pos = true_position(u);
        u.vel = true_velocity(u);
      }
      meas_pos.col(i) = u.pos;
      meas_vel.col(i) = u.vel;
      if (has_noise) {
        if (s.noise.position_std > 0.0) {
          for (int a = 0; a < 3; ++a) meas_pos(a, i) += s.noise.position_std * u.rng.normal();
        }
        if (s.noise.velocity_std > 0.0) {
          for (int a = 0; a < 3; ++a) meas_vel(a, i) += s.noise.velocity_std * u.rng.normal();
        }
      }
      if (has_bias) meas_pos.col(i) += s.noise.bias.col(i);
      if (k == 0 && s.sync.mode == SyncMode::kEstimator) u.xi = meas_pos.col(i);
    }
    // Formation axes: G, or per UAV the direction of the mean horizontal velocity of
    // itself and its neighbours (decentralized; all agree once the courses agree).
    if (velocity_frame) {
      for (int i = 0; i < n; ++i) {
        Eigen::Vector2d m = meas_vel.col(i).head<2>();
        for (int j : g.neighbours(i)) m += meas_vel.col(j).head<2>();
        const double nm = m.norm();
        cos_f[i] = nm > 0 ? m.x() / nm : 1.0;
        sin_f[i] = nm > 0 ? m.y() / nm : 0.0;
      }
    }
    auto offset = [&](int viewer, int j) -> Eigen::Vector3d {
      if (!velocity_frame) return s.offsets.col(j);
      return rotate_offset(s.offsets.col(j), cos_f[viewer], sin_f[viewer]);
    };

    // 2. Synchronization (Eqs. 30–32) and the positions the guidance uses.
    if (s.sync.mode == SyncMode::kEstimator) {
      for (int i = 0; i < n; ++i) guide_pos.col(i) = w[i].xi;
    } else {
      guide_pos = meas_pos;
    }
    if (s.sync.mode != SyncMode::kOff) {
      for (int i = 0; i < n; ++i) {
        const auto nb = g.neighbours(i);
        const auto wt = g.weights(i);
        const Eigen::Vector3d pi_f = guide_pos.col(i) - offset(i, i);
        Eigen::Vector3d e = Eigen::Vector3d::Zero();
        Eigen::Vector3d mean_nb = Eigen::Vector3d::Zero();
        for (std::size_t q = 0; q < nb.size(); ++q) {
          const int j = nb[q];
          const Eigen::Vector3d pj_f = guide_pos.col(j) - offset(i, j);
          e -= wt[q] * ((pi_f - pj_f) + c_sync * (meas_vel.col(i) - meas_vel.col(j)));
          mean_nb += wt[q] * pj_f;
        }
        Eigen::Vector3d xt;
        if (s.sync.mode == SyncMode::kEstimator) {
          xt = meas_pos.col(i) - w[i].xi;  // innovation
        } else {
          const double deg = g.in_degree(i);
          xt = deg > 0.0 ? Eigen::Vector3d(pi_f - mean_nb / deg) : Eigen::Vector3d::Zero();
        }
        estar.col(i) = xt + d_sync * e;
      }
    } else {
      estar.setZero();
    }

    // 3. Metrics and recording at the stride (true positions, SPEC §10).
    const bool rec = k % s.record_every == 0;
    if (rec) {
      if (velocity_frame) {
        // Metrics use the formation axes of the true mean horizontal velocity.
        Eigen::Vector2d m = Eigen::Vector2d::Zero();
        for (int i = 0; i < n; ++i) m += w[i].vel.head<2>();
        const double nm = m.norm();
        const double cf = nm > 0 ? m.x() / nm : 1.0, sf = nm > 0 ? m.y() / nm : 0.0;
        for (int i = 0; i < n; ++i)
          slot.col(i) = w[i].pos - rotate_offset(s.offsets.col(i), cf, sf);
      } else {
        for (int i = 0; i < n; ++i) slot.col(i) = w[i].pos - s.offsets.col(i);
      }
      const Eigen::Vector3d centre = slot.rowwise().mean();
      rel = slot.colwise() - centre;
      double worst_slot = 0.0;
      for (int i = 0; i < n; ++i) worst_slot = std::max(worst_slot, rel.col(i).norm());
      if (k == 0) initial_max_slot = worst_slot;
      {  // the recorded sample
        const Eigen::Index r = k / s.record_every;
        out.time[r] = t;
        double fe = 0.0;
        for (int i = 0; i < n; ++i) {
          for (int j = i + 1; j < n; ++j)
            fe = std::max(fe, (slot.col(i) - slot.col(j)).squaredNorm());
        }
        out.formation_error[r] = std::sqrt(fe);
        for (int i = 0; i < n; ++i) {
          const UavWork& u = w[i];
          for (int a = 0; a < 3; ++a) {
            out.position(r, 3 * i + a) = u.pos[a];
            out.cross_coupled(r, 3 * i + a) = estar(a, i);
          }
          out.slot_error(r, i) = rel.col(i).norm();
          switch (s.plant) {
            case SimPlant::kLinear: {  // the plant's own kinematics (SPEC §4)
              const Vec13& x = u.xbar;
              out.airspeed(r, i) = trim.airspeed + x[0];
              out.pitch(r, i) = trim.theta + x[2];
              out.flight_path_angle(r, i) = out.pitch(r, i) - (trim.alpha + x[1]);
              out.heading(r, i) = x[8];
              out.course(r, i) = x[8] + trim.beta + x[6];
              out.bank(r, i) = x[7];
              break;
            }
            case SimPlant::kNonlinear: {
              const double hv = std::hypot(u.vel.x(), u.vel.y());
              out.airspeed(r, i) = air_data(u.x6).airspeed;
              out.flight_path_angle(r, i) = std::atan2(u.vel.z(), hv);
              out.pitch(r, i) = u.x6[kTheta];
              out.heading(r, i) = u.x6[kPsi];
              out.bank(r, i) = u.x6[kPhi];
              // Course continuous with the (unwrapped) heading.
              out.course(r, i) =
                  u.x6[kPsi] + wrap_pi(std::atan2(u.vel.y(), u.vel.x()) - u.x6[kPsi]);
              break;
            }
            case SimPlant::kPointMass: {
              const double hv = std::hypot(u.vel.x(), u.vel.y());
              out.airspeed(r, i) = u.vel.norm();
              out.flight_path_angle(r, i) = std::atan2(u.vel.z(), hv);
              out.course(r, i) = std::atan2(u.vel.y(), u.vel.x());
              out.pitch(r, i) = out.flight_path_angle(r, i);
              out.heading(r, i) = out.course(r, i);
              out.bank(r, i) = 0.0;
              break;
            }
          }
        }
        out.records = r + 1;
      }
      // Divergence of the formation (slot errors), reported with the UAV.
      const double limit = std::max(s.max_slot_error, 100.0 * initial_max_slot);
      for (int i = 0; i < n && !out.diverged; ++i) {
        if (!(rel.col(i).norm() <= limit)) {
          out.diverged = true;
          out.diverged_uav = i;
          out.reason = "slot error of UAV " + std::to_string(i) + " exceeded " + num(limit) + " m";
        }
      }
    }
    if (out.diverged) {
      out.diverged_at = t;
      break;
    }
    if (k == steps) break;

    // 4. Guidance (Eq. 2, +γ) with the leader and the acceleration-sync correction.
    for (int i = 0; i < n; ++i) {
      const auto nb = g.neighbours(i);
      const auto wt = g.weights(i);
      const Eigen::Vector3d pi_f = guide_pos.col(i) - offset(i, i);
      Eigen::Vector3d a = Eigen::Vector3d::Zero();
      for (std::size_t q = 0; q < nb.size(); ++q) {
        const int j = nb[q];
        a -= wt[q] * ((pi_f - (guide_pos.col(j) - offset(i, j))) +
                      gamma * (meas_vel.col(i) - meas_vel.col(j)));
      }
      if (s.leader.enabled && s.leader.weights[i] > 0.0) {
        a += leader_acceleration(s.leader.weights[i], pi_f, meas_vel.col(i),
                                 s.leader.position0 + s.leader.velocity * t, s.leader.velocity,
                                 gamma);
      }
      if (s.sync.mode == SyncMode::kAcceleration) a -= K3 * estar.col(i) + K4 * w[i].e_int;
      accel.col(i) = a;
    }

    // 5. Inner loop and plant over [t, t + dt).
    for (int i = 0; i < n; ++i) {
      UavWork& u = w[i];
      const Eigen::Vector3d a = accel.col(i);
      if (s.sync.mode != SyncMode::kOff) {
        if (s.sync.mode == SyncMode::kEstimator) {
          u.xi += dt * (meas_vel.col(i) + K3 * estar.col(i) + K4 * u.e_int);
        }
        u.e_int += dt * estar.col(i);
      }
      if (s.plant == SimPlant::kPointMass) {  // ideal inner loop: ρ̈ = a, exact under ZOH
        u.pos += dt * u.vel + 0.5 * dt * dt * a;
        u.vel += dt * a;
        continue;
      }
      // Conversion to rate commands (Eqs. 3–6 corrected, E2/E3).
      RateCommand rc;
      if (s.conversion == Conversion::kKinematic) {
        rc = acceleration_to_rates(a, meas_vel.col(i));
      } else {
        rc = acceleration_to_rates(a, u.v_desired);
      }
      // Servo command from the current references (Eq. 19).
      LonVector x_lon;
      LatVector x_lat;
      if (s.plant == SimPlant::kLinear) {
        x_lon = u.xbar.head<6>();
        x_lat = u.xbar.tail<7>();
      } else {
        channel_deviations(u.x6, trim, x_lon, x_lat);
      }
      const ServoReference ref{u.V_ref, u.gamma_ref + trim.alpha, u.chi_ref};
      const ServoCommand cmd = servo_update(s.servo, x_lon, x_lat, ref, u.z, dt);
      // Plant.
      if (s.plant == SimPlant::kLinear) {
        Eigen::Vector4d du;
        du << cmd.command[kCmdThrottle] - trim.throttle, cmd.command[kCmdElevator] - trim.elevator,
            cmd.command[kCmdAileron] - trim.aileron, cmd.command[kCmdRudder] - trim.rudder;
        Eigen::Vector3d v0 = u.vel;
        for (int q = 0; q < sub; ++q) {
          // Mid-step state (only the rows the kinematics need) and the step-end state.
          const Eigen::Vector3d lon_m = mid.Phi_lon * u.xbar.head<6>() + mid.Gam_lon * du.head<2>();
          const Eigen::Vector2d lat_m = mid.Phi_lat * u.xbar.tail<7>() + mid.Gam_lat * du.tail<2>();
          Vec13 x1;
          lt.apply(u.xbar, du, x1);
          double sg, cg, sd, cd;
          // Mid-step: γ small, χ a small rotation away from the last step end.
          sincos_small((trim.theta + lon_m[2]) - (trim.alpha + lon_m[1]), sg, cg);
          sincos_small(lat_m[1] + trim.beta + lat_m[0] - u.chi, sd, cd);
          const double Vm = trim.airspeed + lon_m[0];
          const double cm = u.cos_chi * cd - u.sin_chi * sd, sm = u.sin_chi * cd + u.cos_chi * sd;
          const Eigen::Vector3d vm(Vm * cg * cm, Vm * cg * sm, Vm * sg);
          // Step end: exact course trigonometry (no drift across steps).
          u.chi = x1[8] + trim.beta + x1[6];
          u.cos_chi = std::cos(u.chi);
          u.sin_chi = std::sin(u.chi);
          sincos_small((trim.theta + x1[2]) - (trim.alpha + x1[1]), sg, cg);
          const double V1 = trim.airspeed + x1[0];
          const Eigen::Vector3d v1(V1 * cg * u.cos_chi, V1 * cg * u.sin_chi, V1 * sg);
          // RK4 on ρ̇ = v(x(t)) with x advanced exactly: Simpson's rule.
          u.pos += (h / 6.0) * (v0 + 4.0 * vm + v1);
          u.xbar = x1;
          v0 = v1;
        }
        u.vel = v0;
      } else {
        for (int q = 0; q < sub; ++q) rk4_step(s.servo.params, u.x6, cmd.command, h, mopt);
      }
      // References: r += dt · v (Eq. 14), speed held inside the band.
      if (s.conversion == Conversion::kKinematic) {
        double vdot = rc.airspeed_rate;
        const double next = u.V_ref + dt * vdot;
        if ((next > s.speed_max && vdot > 0.0) || (next < s.speed_min && vdot < 0.0)) vdot = 0.0;
        u.V_ref += dt * vdot;
        u.gamma_ref += dt * rc.flight_path_rate;
        u.chi_ref += dt * rc.course_rate;
      } else {
        u.v_desired += dt * a;
        const double hv = std::hypot(u.v_desired.x(), u.v_desired.y());
        u.V_ref = std::clamp(u.v_desired.norm(), s.speed_min, s.speed_max);
        u.gamma_ref = std::atan2(u.v_desired.z(), hv);
        // Unwrap the course command: no jump at ±180°.
        u.chi_ref += wrap_pi(std::atan2(u.v_desired.y(), u.v_desired.x()) - u.chi_ref);
      }
    }

    // 6. Divergence of the vehicles.
    for (int i = 0; i < n && !out.diverged; ++i) {
      const UavWork& u = w[i];
      std::string why;
      if (s.plant == SimPlant::kNonlinear) {
        why = divergence_reason(u.x6, 10.0 * trim.airspeed);
      } else if (s.plant == SimPlant::kLinear) {
        if (!u.xbar.allFinite() || !u.pos.allFinite())
          why = "non-finite state";
        else if (std::abs(u.xbar[0]) > 9.0 * trim.airspeed)
          why = "airspeed out of range";
        else if (u.xbar.segment<2>(1).cwiseAbs().maxCoeff() > std::numbers::pi / 2 ||
                 std::abs(u.xbar[7]) > std::numbers::pi / 2) {
          why = "attitude beyond +/-90 deg: the linear model is invalid";
        }
      } else if (!u.pos.allFinite() || !u.vel.allFinite()) {
        why = "non-finite state";
      }
      if (!why.empty()) {
        out.diverged = true;
        out.diverged_uav = i;
        out.reason = "UAV " + std::to_string(i) + ": " + why;
      }
    }
    if (out.diverged) {
      out.diverged_at = static_cast<double>(k + 1) * dt;
      break;
    }
  }

  // Cut the buffers at the last record.
  const Eigen::Index N = out.records;
  out.time.conservativeResize(N);
  out.formation_error.conservativeResize(N);
  if (N < nrec) {
    for (auto* m : {&out.airspeed, &out.flight_path_angle, &out.course, &out.pitch, &out.heading,
                    &out.bank, &out.slot_error, &out.position, &out.cross_coupled}) {
      m->conservativeResize(N, Eigen::NoChange);
    }
  }

  // Settling time and steady-state error (SPEC §10), on the recorded samples.
  if (!out.diverged && N > 0) {
    Eigen::Index last_above = -1;
    for (Eigen::Index r = 0; r < N; ++r) {
      if (out.formation_error[r] >= s.settle_threshold) last_above = r;
    }
    if (last_above < N - 1) out.settling_time = out.time[last_above + 1];
    const double t_start = 0.75 * out.time[N - 1];
    double acc = 0.0;
    int count = 0;
    for (Eigen::Index r = 0; r < N; ++r) {
      if (out.time[r] >= t_start) {
        acc += out.formation_error[r] * out.formation_error[r];
        ++count;
      }
    }
    out.steady_state_error = count ? std::sqrt(acc / count) : 0.0;
  }
  return out;
}

}  // namespace uavform
