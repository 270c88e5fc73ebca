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

std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

// Zero-order-hold step of the block-diagonal linear plant over h, one matrix per channel
// acting on the channel's state with its held inputs appended, [x; u] (u the (δt, δe) or
// (δa, δr) deviations): the first rows give the state at the step end (Φ x + Γ u), the next
// ones the entries the position kinematics need at mid-step (lon: V, α, θ; lat: β, ψ). The
// tenth row is padding, so each product is five whole SSE2 packets per column.
using LonAug = Eigen::Matrix<double, 8, 1>;  // x_lon (6), δt, δe
using LatAug = Eigen::Matrix<double, 9, 1>;  // x_lat (7), δa, δr
using StepRows = Eigen::Matrix<double, 10, 1>;
constexpr int kLonMid = 6;  // first mid-step row of LinearStep::lon (V, α, θ)
constexpr int kLatMid = 7;  // first mid-step row of LinearStep::lat (β, ψ)

struct LinearStep {
  Eigen::Matrix<double, 10, 8> lon = Eigen::Matrix<double, 10, 8>::Zero();
  Eigen::Matrix<double, 10, 9> lat = Eigen::Matrix<double, 10, 9>::Zero();

  // [Φ Γ] over h: the top rows of exp([[A, B], [0, 0]] h).
  template <int N>
  static Eigen::Matrix<double, N, N + 2> transition(const Eigen::Matrix<double, N, N>& A,
                                                    const Eigen::Matrix<double, N, 2>& B,
                                                    double h) {
    Eigen::Matrix<double, N + 2, N + 2> M = Eigen::Matrix<double, N + 2, N + 2>::Zero();
    M.template topLeftCorner<N, N>() = A * h;
    M.template topRightCorner<N, 2>() = B * h;
    const Eigen::Matrix<double, N + 2, N + 2> E = M.exp();
    return E.template topRows<N>();
  }
  static LinearStep make(const LinearModel& m, double h) {
    LinearStep t;
    const Eigen::Matrix<double, 6, 8> lon_end = transition<6>(m.A_lon, m.B_lon, h);
    const Eigen::Matrix<double, 6, 8> lon_mid = transition<6>(m.A_lon, m.B_lon, 0.5 * h);
    const Eigen::Matrix<double, 7, 9> lat_end = transition<7>(m.A_lat, m.B_lat, h);
    const Eigen::Matrix<double, 7, 9> lat_mid = transition<7>(m.A_lat, m.B_lat, 0.5 * h);
    t.lon.topRows<6>() = lon_end;
    t.lon.middleRows<3>(kLonMid) = lon_mid.topRows<3>();
    t.lat.topRows<7>() = lat_end;
    t.lat.row(kLatMid) = lat_mid.row(0);      // β
    t.lat.row(kLatMid + 1) = lat_mid.row(2);  // ψ
    return t;
  }
  // M [x; u] column by column: one broadcast of an entry of [x; u] per column, the rows in
  // packets (a lazy Eigen product here evaluates row packet by row packet and spills).
  template <class M, class V>
  static StepRows apply(const M& m, const V& x) {
    StepRows y = m.col(0) * x[0];
    for (int c = 1; c < V::RowsAtCompileTime; ++c) y += m.col(c) * x[c];
    return y;
  }
  [[nodiscard]] StepRows step_lon(const LonAug& x) const { return apply(lon, x); }
  [[nodiscard]] StepRows step_lat(const LatAug& x) const { return apply(lat, x); }
};

// sin and cos of a small angle by their Taylor series (|x| <= 0.5: truncation below
// 1e-18, i.e. within rounding of the libm values); larger angles go to libm. The common
// |x| <= 1/32 (flight-path angles in formation, course changes over a step) needs only
// the terms through x^7 / x^8 for the same truncation.
inline void sincos_small(double x, double& s, double& c) {
  const double x2 = x * x;
  if (std::abs(x) <= 0x1p-5) {
    s = x * (1.0 + x2 * (-1.0 / 6 + x2 * (1.0 / 120 + x2 * (-1.0 / 5040))));
    c = 1.0 + x2 * (-0.5 + x2 * (1.0 / 24 + x2 * (-1.0 / 720 + x2 * (1.0 / 40320))));
    return;
  }
  if (!(std::abs(x) <= 0.5)) {
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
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

// Whether every entry is finite: x · 0 is ±0 for finite x and NaN for ±inf and NaN, so
// one vectorized sum decides (Eigen's allFinite tests entry by entry).
template <class V>
inline bool all_finite(const Eigen::MatrixBase<V>& v) {
  return (v.array() * 0.0).sum() == 0.0;
}

// Ground velocity of the linear plant: V (cos γ cos χ, cos γ sin χ, sin γ) with
// γ = θ − α, χ = ψ + β in total values (SPEC §4).
inline Eigen::Vector3d linear_velocity(const LonAug& lon, const LatAug& lat, const TrimPoint& t) {
  const double V = t.airspeed + lon[0];
  const double g = (t.theta + lon[2]) - (t.alpha + lon[1]);
  const double c = lat[2] + (t.beta + lat[0]);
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

using detail::wrap_pi;

struct UavWork {
  // Linear plant: deviations from trim, each channel followed by its held inputs.
  LonAug lon = LonAug::Zero();
  LatAug lat = LatAug::Zero();
  State x6 = State::Zero();  // nonlinear plant
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  Eigen::Vector3d vel = Eigen::Vector3d::Zero();
  ServoIntegrators z;
  double V_ref = 0.0, gamma_ref = 0.0, chi_ref = 0.0;
  Eigen::Vector3d v_desired = Eigen::Vector3d::Zero();  // `integrated` conversion
  Eigen::Vector3d xi = Eigen::Vector3d::Zero();         // sync estimator state
  Eigen::Vector3d e_int = Eigen::Vector3d::Zero();      // ∫ e* dt
  NormalStream rng;
  // Linear plant: course χ = ψ + β at the last step end and its cos/sin, from which the
  // mid-step and the next step end's are obtained by small rotations; the steps since
  // cos/sin last came from libm.
  double chi = 0.0, cos_chi = 1.0, sin_chi = 0.0;
  int course_rotations = 0;
};

// Course cos/sin are refreshed from libm after this many rotations (each adds about one
// rounding error).
constexpr int kExactCourseEvery = 64;

// The linear plant over sub zero-order-hold steps of h with the inputs held in u.lon/u.lat
// tails, and the position by Simpson's rule on the exact velocity. Kept out of line: inlined
// into the step loop, GCC hoists the transition matrices out of the substep loop into
// registers and spills them to the stack for every UAV.
[[gnu::noinline]] void advance_linear(const LinearStep& ls, const TrimPoint& trim, double h,
                                      int sub, UavWork& u) {
  Eigen::Vector3d v0 = u.vel;
  for (int q = 0; q < sub; ++q) {
    // Step-end state and, below it, the mid-step rows the kinematics need.
    const StepRows yl = ls.step_lon(u.lon);
    const StepRows yt = ls.step_lat(u.lat);
    double sg, cg, sd, cd;
    // Mid-step: γ small, χ a small rotation away from the last step end.
    sincos_small((trim.theta + yl[kLonMid + 2]) - (trim.alpha + yl[kLonMid + 1]), sg, cg);
    sincos_small(yt[kLatMid + 1] + trim.beta + yt[kLatMid] - u.chi, sd, cd);
    const double Vm = trim.airspeed + yl[kLonMid];
    const double cm = u.cos_chi * cd - u.sin_chi * sd, sm = u.sin_chi * cd + u.cos_chi * sd;
    const Eigen::Vector3d vm(Vm * cg * cm, Vm * cg * sm, Vm * sg);
    u.lon.head<6>() = yl.head<6>();
    u.lat.head<7>() = yt.head<7>();
    // Step end: the course's cos/sin by the rotation over the step, from libm every
    // kExactCourseEvery steps so that the rounding of the rotations cannot build up.
    const double chi1 = u.lat[2] + trim.beta + u.lat[0];
    if (++u.course_rotations < kExactCourseEvery) {
      sincos_small(chi1 - u.chi, sd, cd);
      const double c1 = u.cos_chi * cd - u.sin_chi * sd, s1 = u.sin_chi * cd + u.cos_chi * sd;
      u.cos_chi = c1;
      u.sin_chi = s1;
    } else {
      u.course_rotations = 0;
      u.cos_chi = std::cos(chi1);
      u.sin_chi = std::sin(chi1);
    }
    u.chi = chi1;
    sincos_small((trim.theta + u.lon[2]) - (trim.alpha + u.lon[1]), sg, cg);
    const double V1 = trim.airspeed + u.lon[0];
    const Eigen::Vector3d v1(V1 * cg * u.cos_chi, V1 * cg * u.sin_chi, V1 * sg);
    // RK4 on ρ̇ = v(x(t)) with x advanced exactly: Simpson's rule.
    u.pos += (h / 6.0) * (v0 + 4.0 * vm + v1);
    v0 = v1;
  }
  u.vel = v0;
}

// What the UAVs broadcast at a step, read by their neighbours: measured position and
// velocity, the position the guidance uses (ρ̂ or the estimator's ξ) and, in the ground
// frame, its formation coordinates g − s_i (Eq. 1).
struct Broadcast {
  Eigen::Vector3d p, v, g, f;
};

}  // namespace

std::pair<double, double> estimator_gains(double pole1, double pole2) {
  if (!std::isfinite(pole1) || !std::isfinite(pole2) || !(pole1 < 0.0) || !(pole2 < 0.0)) {
    throw std::invalid_argument("sync: estimator poles must be finite and < 0");
  }
  return {-(pole1 + pole2), pole1 * pole2};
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
  const double sigma_p = s.noise.position_std, sigma_v = s.noise.velocity_std;
  const bool has_bias = s.noise.bias.size() != 0;
  const bool linear = s.plant == SimPlant::kLinear;
  const bool nonlinear = s.plant == SimPlant::kNonlinear;
  const bool sync_on = s.sync.mode != SyncMode::kOff;
  const bool estimator = s.sync.mode == SyncMode::kEstimator;
  const bool kinematic = s.conversion == Conversion::kKinematic;
  const bool velocity_frame = s.frame == FormationFrame::kVelocity;

  // Output buffers, allocated once at the recording stride.
  SimulationOutput out;
  out.n = n;
  const Eigen::Index nrec = steps / s.record_every + 1;
  const auto n3 = 3 * static_cast<Eigen::Index>(n);
  // Every recorded entry is written, so the buffers are not zero-filled.
  out.time.resize(nrec);
  out.position.resize(nrec, n3);
  out.cross_coupled.resize(nrec, n3);
  for (auto* m : {&out.airspeed, &out.flight_path_angle, &out.course, &out.pitch, &out.heading,
                  &out.bank, &out.slot_error}) {
    m->resize(nrec, n);
  }
  out.formation_error.resize(nrec);

  // Workspaces.
  std::vector<UavWork> w(static_cast<std::size_t>(n));
  std::vector<Broadcast> b(static_cast<std::size_t>(n));
  Eigen::Matrix3Xd slot(3, n), rel(3, n);
  LinearStep ls;
  if (linear) ls = LinearStep::make(s.linear, h);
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
    if (linear) {
      // Trim angle of attack, zero rates, sideslip and bank; pitch = γ0 + α*.
      u.lon[0] = in.airspeed - trim.airspeed;
      u.lon[2] = in.flight_path_angle + trim.alpha - trim.theta;
      u.lat[2] = in.course;
      u.chi = in.course + trim.beta;
      u.cos_chi = std::cos(u.chi);
      u.sin_chi = std::sin(u.chi);
      u.vel = linear_velocity(u.lon, u.lat, trim);
    } else if (nonlinear) {
      TrimPoint t0 = trim;
      t0.airspeed = in.airspeed;
      t0.theta = in.flight_path_angle + trim.alpha;
      u.x6 = t0.state(in.course - trim.beta);
      u.x6[kPn] = in.position.x();
      u.x6[kPe] = in.position.y();
      u.x6[kPd] = -in.position.z();
    }
  }

  const double gamma = s.gamma;
  const double c_sync = s.sync.c, d_sync = s.sync.d, K3 = s.sync.K3, K4 = s.sync.K4;
  const double max_airspeed_dev = 9.0 * trim.airspeed;
  constexpr double kHalfPi = std::numbers::pi / 2;
  double initial_max_slot = 0.0;
  // Row r of a recorded series.
  auto row = [](SimulationOutput::Series& m, Eigen::Index r) { return m.data() + r * m.cols(); };

  for (Eigen::Index k = 0;; ++k) {
    const double t = static_cast<double>(k) * dt;
    // 1. Truth and measurements (Eqs. 27–28), broadcast to the neighbours. The linear and
    // point-mass plants' position and velocity were computed at the end of the last step.
    for (int i = 0; i < n; ++i) {
      UavWork& u = w[i];
      Broadcast& m = b[i];
      if (nonlinear) {
        u.pos = {u.x6[kPn], u.x6[kPe], -u.x6[kPd]};
        u.vel = nonlinear_velocity(u.x6);
      }
      m.p = u.pos;
      m.v = u.vel;
      // Per UAV the stream gives the position noise (x, y, z), then the velocity noise.
      if (sigma_p > 0.0) {
        for (int a = 0; a < 3; ++a) m.p[a] += sigma_p * u.rng.normal();
      }
      if (sigma_v > 0.0) {
        for (int a = 0; a < 3; ++a) m.v[a] += sigma_v * u.rng.normal();
      }
      if (has_bias) m.p += s.noise.bias.col(i);
      if (k == 0 && estimator) u.xi = m.p;
      m.g = estimator ? u.xi : m.p;
      m.f = m.g - s.offsets.col(i);
    }

    // 2. Metrics and recording at the stride (true positions, SPEC §10); e* is recorded
    // in step 3.
    const bool rec = k % s.record_every == 0;
    const Eigen::Index r = k / s.record_every;
    if (rec) {
      if (velocity_frame) {
        // Metrics use the formation axes of the true mean horizontal velocity.
        Eigen::Vector2d mv = Eigen::Vector2d::Zero();
        for (int i = 0; i < n; ++i) mv += w[i].vel.head<2>();
        const double nm = mv.norm();
        const double cf = nm > 0 ? mv.x() / nm : 1.0, sf = nm > 0 ? mv.y() / nm : 0.0;
        for (int i = 0; i < n; ++i)
          slot.col(i) = w[i].pos - rotate_offset(s.offsets.col(i), cf, sf);
      } else {
        for (int i = 0; i < n; ++i) slot.col(i) = w[i].pos - s.offsets.col(i);
      }
      const Eigen::Vector3d centre = slot.rowwise().mean();
      rel = slot.colwise() - centre;
      out.time[r] = t;
      double* pos_r = row(out.position, r);
      double* slot_r = row(out.slot_error, r);
      double worst_slot = 0.0, fe = 0.0;
      for (int i = 0; i < n; ++i) {
        const UavWork& u = w[i];
        for (int a = 0; a < 3; ++a) pos_r[3 * i + a] = u.pos[a];
        slot_r[i] = rel.col(i).norm();
        worst_slot = std::max(worst_slot, slot_r[i]);
        // Largest distance between two slot positions.
        const Eigen::Vector3d si = slot.col(i);
        for (int j = i + 1; j < n; ++j) fe = std::max(fe, (si - slot.col(j)).squaredNorm());
      }
      out.formation_error[r] = std::sqrt(fe);
      double* V_r = row(out.airspeed, r);
      double* gamma_r = row(out.flight_path_angle, r);
      double* chi_r = row(out.course, r);
      double* theta_r = row(out.pitch, r);
      double* psi_r = row(out.heading, r);
      double* phi_r = row(out.bank, r);
      for (int i = 0; i < n; ++i) {
        const UavWork& u = w[i];
        switch (s.plant) {
          case SimPlant::kLinear:  // the plant's own kinematics (SPEC §4)
            V_r[i] = trim.airspeed + u.lon[0];
            theta_r[i] = trim.theta + u.lon[2];
            gamma_r[i] = theta_r[i] - (trim.alpha + u.lon[1]);
            psi_r[i] = u.lat[2];
            chi_r[i] = u.lat[2] + trim.beta + u.lat[0];
            phi_r[i] = u.lat[1];
            break;
          case SimPlant::kNonlinear: {
            const double hv = std::hypot(u.vel.x(), u.vel.y());
            V_r[i] = air_data(u.x6).airspeed;
            gamma_r[i] = std::atan2(u.vel.z(), hv);
            theta_r[i] = u.x6[kTheta];
            psi_r[i] = u.x6[kPsi];
            phi_r[i] = u.x6[kPhi];
            // Course continuous with the (unwrapped) heading.
            chi_r[i] = u.x6[kPsi] + wrap_pi(std::atan2(u.vel.y(), u.vel.x()) - u.x6[kPsi]);
            break;
          }
          case SimPlant::kPointMass: {
            const double hv = std::hypot(u.vel.x(), u.vel.y());
            V_r[i] = u.vel.norm();
            gamma_r[i] = std::atan2(u.vel.z(), hv);
            chi_r[i] = std::atan2(u.vel.y(), u.vel.x());
            theta_r[i] = gamma_r[i];
            psi_r[i] = chi_r[i];
            phi_r[i] = 0.0;
            break;
          }
        }
      }
      out.records = r + 1;
      if (k == 0) initial_max_slot = worst_slot;
      // Divergence of the formation (slot errors), reported with the UAV.
      const double limit = std::max(s.max_slot_error, 100.0 * initial_max_slot);
      for (int i = 0; i < n && !out.diverged; ++i) {
        if (!(slot_r[i] <= limit)) {
          out.diverged = true;
          out.diverged_uav = i;
          out.reason = "slot error of UAV " + std::to_string(i) + " exceeded " + num(limit) + " m";
        }
      }
    }
    // After the last record (or a diverged formation) only e* is still needed.
    const bool last = out.diverged || k == steps;

    // 3. Per UAV: synchronization (Eqs. 30–32), guidance (Eq. 2, +γ) with the leader and
    // the acceleration-sync correction, then the inner loop and the plant over [t, t + dt).
    // The neighbours' data come from this step's broadcast, so the order of the UAVs does
    // not matter.
    double* estar_r = rec ? row(out.cross_coupled, r) : nullptr;
    bool vehicle_diverged = false;
    auto report = [&](int i, const std::string& why) {
      vehicle_diverged = true;
      out.diverged = true;
      out.diverged_uav = i;
      out.reason = "UAV " + std::to_string(i) + ": " + why;
    };
    for (int i = 0; i < n; ++i) {
      UavWork& u = w[i];
      const Broadcast& m = b[i];
      const auto nb = g.neighbours(i);
      const auto wt = g.weights(i);
      // Formation axes: G, or per UAV the direction of the mean horizontal velocity of
      // itself and its neighbours (decentralized; all agree once the courses agree).
      double cf = 1.0, sf = 0.0;
      if (velocity_frame) {
        Eigen::Vector2d mv = m.v.head<2>();
        for (int j : nb) mv += b[j].v.head<2>();
        const double nm = mv.norm();
        cf = nm > 0 ? mv.x() / nm : 1.0;
        sf = nm > 0 ? mv.y() / nm : 0.0;
      }
      // Formation coordinates of UAV j as UAV i sees them.
      auto formation = [&](int j) -> Eigen::Vector3d {
        if (!velocity_frame) return b[j].f;
        return b[j].g - rotate_offset(s.offsets.col(j), cf, sf);
      };
      const Eigen::Vector3d pi_f = formation(i);
      Eigen::Vector3d e = Eigen::Vector3d::Zero(), mean_nb = Eigen::Vector3d::Zero();
      Eigen::Vector3d a = Eigen::Vector3d::Zero();
      for (std::size_t q = 0; q < nb.size(); ++q) {
        const Eigen::Vector3d pj_f = formation(nb[q]);
        const Eigen::Vector3d dp = pi_f - pj_f, dv = m.v - b[nb[q]].v;
        if (sync_on) {
          e -= wt[q] * (dp + c_sync * dv);
          if (!estimator) mean_nb += wt[q] * pj_f;  // acceleration sync's x̃
        }
        a -= wt[q] * (dp + gamma * dv);
      }
      Eigen::Vector3d estar = Eigen::Vector3d::Zero();
      if (sync_on) {
        Eigen::Vector3d xt;
        if (estimator) {
          xt = m.p - u.xi;  // innovation
        } else {
          const double deg = g.in_degree(i);
          xt = deg > 0.0 ? Eigen::Vector3d(pi_f - mean_nb / deg) : Eigen::Vector3d::Zero();
        }
        estar = xt + d_sync * e;
      }
      if (rec) {
        for (int c = 0; c < 3; ++c) estar_r[3 * i + c] = estar[c];
      }
      if (last) continue;

      if (s.leader.enabled && s.leader.weights[i] > 0.0) {
        a += leader_acceleration(s.leader.weights[i], pi_f, m.v,
                                 s.leader.position0 + s.leader.velocity * t, s.leader.velocity,
                                 gamma);
      }
      if (s.sync.mode == SyncMode::kAcceleration) a -= K3 * estar + K4 * u.e_int;

      if (sync_on) {
        if (estimator) u.xi += dt * (m.v + K3 * estar + K4 * u.e_int);
        u.e_int += dt * estar;
      }
      const char* why_i = nullptr;
      if (s.plant == SimPlant::kPointMass) {  // ideal inner loop: ρ̈ = a, exact under ZOH
        u.pos += dt * u.vel + 0.5 * dt * dt * a;
        u.vel += dt * a;
        if (!u.pos.allFinite() || !u.vel.allFinite()) why_i = "non-finite state";
      } else {
        // Conversion to rate commands (Eqs. 3–6 corrected, E2/E3).
        const RateCommand rc = acceleration_to_rates(a, kinematic ? m.v : u.v_desired);
        // Servo command from the current references (Eq. 19).
        LonVector x_lon;
        LatVector x_lat;
        if (linear) {
          x_lon = u.lon.head<6>();
          x_lat = u.lat.head<7>();
        } else {
          channel_deviations(u.x6, trim, x_lon, x_lat);
        }
        const ServoReference ref{u.V_ref, u.gamma_ref + trim.alpha, u.chi_ref};
        const ServoCommand cmd = servo_update(s.servo, x_lon, x_lat, ref, u.z, dt);
        // Plant.
        if (linear) {
          u.lon[6] = cmd.command[kCmdThrottle] - trim.throttle;
          u.lon[7] = cmd.command[kCmdElevator] - trim.elevator;
          u.lat[7] = cmd.command[kCmdAileron] - trim.aileron;
          u.lat[8] = cmd.command[kCmdRudder] - trim.rudder;
          advance_linear(ls, trim, h, sub, u);
          if (!all_finite(u.lon.head<6>()) || !all_finite(u.lat.head<7>()) || !all_finite(u.pos))
            why_i = "non-finite state";
          else if (std::abs(u.lon[0]) > max_airspeed_dev)
            why_i = "airspeed out of range";
          else if (std::max(std::abs(u.lon[1]), std::abs(u.lon[2])) > kHalfPi ||
                   std::abs(u.lat[1]) > kHalfPi) {
            why_i = "attitude beyond +/-90 deg: the linear model is invalid";
          }
        } else {
          for (int q = 0; q < sub; ++q) rk4_step(s.servo.params, u.x6, cmd.command, h, mopt);
        }
        // References: r += dt · v (Eq. 14), speed held inside the band.
        if (kinematic) {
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
      // 4. Divergence of the vehicles: the first UAV found is reported.
      if (!vehicle_diverged) {
        if (nonlinear) {
          const std::string reason = divergence_reason(u.x6, 10.0 * trim.airspeed);
          if (!reason.empty()) report(i, reason);
        } else if (why_i) {
          report(i, why_i);
        }
      }
    }
    if (out.diverged) {
      out.diverged_at = last ? t : static_cast<double>(k + 1) * dt;
      break;
    }
    if (k == steps) break;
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
