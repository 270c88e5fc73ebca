// The wind field of the formation simulator and how the plants take it (docs/wind.md):
// w(t, ρ) = steady + 1 − cosine gusts (MIL-F-8785C) + Dryden turbulence, the turbulence
// independent per UAV, common to all, or frozen in the air mass (Taylor's hypothesis): one
// along-track field per UAV along the formation's mean air-relative direction of flight, mixed
// across the formation by the square root of the isotropic field's cross-track correlation.
#include "air.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <unsupported/Eigen/MatrixFunctions>

#include "simulation_loop.hpp"
#include "spec_checks.hpp"

namespace uavform {

// ---- Intensity tables ----------------------------------------------------------------------

DrydenParameters dryden_parameters(TurbulenceIntensity intensity, double altitude) {
  if (intensity == TurbulenceIntensity::kExplicit) {
    throw SpecError("turbulence.intensity",
                    "'explicit' has no table: its sigma and length are the spec's own");
  }
  spec_checks::require_finite(altitude, "turbulence.altitude");
  const bool light = intensity == TurbulenceIntensity::kLight;
  // The 50 m and 600 m rows (Beard & McLain 2012, Table 4.1).
  const Eigen::Vector3d sigma_low =
      light ? Eigen::Vector3d(1.06, 1.06, 0.7) : Eigen::Vector3d(2.12, 2.12, 1.4);
  const Eigen::Vector3d sigma_high = Eigen::Vector3d::Constant(light ? 1.5 : 3.0);
  const Eigen::Vector3d length_low(200.0, 200.0, 50.0);
  const Eigen::Vector3d length_high = Eigen::Vector3d::Constant(533.0);
  const double f = std::clamp((altitude - 50.0) / (600.0 - 50.0), 0.0, 1.0);
  DrydenParameters d;
  d.sigma = (1.0 - f) * sigma_low + f * sigma_high;
  d.length = (1.0 - f) * length_low + f * length_high;
  return d;
}

DrydenParameters dryden_parameters(const TurbulenceSpec& spec, double altitude) {
  if (spec.intensity != TurbulenceIntensity::kExplicit) {
    return dryden_parameters(spec.intensity, altitude);
  }
  return DrydenParameters{spec.sigma, spec.length};
}

namespace air {

// ---- Dryden forming filters, discretized exactly -------------------------------------------

namespace {

// The second-order filter σ √(L/(πV)) (1 + √3 T s)/(1 + T s)², T = L/V, as
// ẋ1 = x2, ẋ2 = −a² x1 − 2a x2 + n (a = 1/T), y = K a² (x1 + √3 T x2), n white of intensity
// π (the one-sided spectrum's convention). P = diag(π/(4a³), π/(4a)) solves
// A P + P Aᵀ + π B Bᵀ = 0, and C P Cᵀ = σ².
void second_order(double sigma, double length, double V, double dt, Eigen::Matrix2d& phi,
                  Eigen::Matrix2d& q, Eigen::Matrix2d& p, Eigen::RowVector2d& c) {
  const double T = length / V, a = 1.0 / T;
  const double K = sigma * std::sqrt(length / (std::numbers::pi * V));
  Eigen::Matrix2d A;
  A << 0.0, 1.0, -a * a, -2.0 * a;
  p.setZero();
  p(0, 0) = std::sqrt(std::numbers::pi / (4.0 * a * a * a));
  p(1, 1) = std::sqrt(std::numbers::pi / (4.0 * a));
  c << K * a * a, K * a * a * std::sqrt(3.0) * T;
  if (a * dt > 8.0) {
    // A step of many time constants (L far below V dt): Φ is below e⁻⁸ and Q_d = P − Φ P Φᵀ
    // has no cancellation, while the Van Loan exponential below would hold e^(a dt) (it
    // loses precision, then overflows, as a dt grows).
    phi = (A * dt).exp();
    const Eigen::Matrix2d P = (p * p).eval();
    Eigen::Matrix2d Qd = P - phi * P * phi.transpose();
    Qd = 0.5 * (Qd + Qd.transpose());
    q = Qd.llt().matrixL();
    return;
  }
  // Van Loan: exp([[−A, π B Bᵀ], [0, Aᵀ]] dt) = [[·, G], [0, Φᵀ]], Q_d = Φ G. Q_d equals
  // P − Φ P Φᵀ; the integral avoids that difference's cancellation at small dt/T.
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  M.topLeftCorner<2, 2>() = -A * dt;
  M(1, 3) = std::numbers::pi * dt;
  M.bottomRightCorner<2, 2>() = A.transpose() * dt;
  const Eigen::Matrix4d E = M.exp();
  phi = E.bottomRightCorner<2, 2>().transpose();
  Eigen::Matrix2d Qd = phi * E.topRightCorner<2, 2>();
  Qd = 0.5 * (Qd + Qd.transpose());
  q = Qd.llt().matrixL();
}

}  // namespace

DrydenStep DrydenStep::make(const Eigen::Vector3d& sigma, const Eigen::Vector3d& length,
                            double airspeed, double dt) {
  static const char* const kIndex[] = {"[0]", "[1]", "[2]"};
  for (int a = 0; a < 3; ++a) {
    spec_checks::require_non_negative(sigma[a], std::string("turbulence.sigma") + kIndex[a]);
    spec_checks::require_positive(length[a], std::string("turbulence.length") + kIndex[a]);
  }
  spec_checks::require_positive(airspeed, "trim_airspeed");
  DrydenStep d;
  // First order σ √(2L/(πV)) / (1 + T s): x_{k+1} = φ x_k + σ √(1 − φ²) ξ, φ = exp(−dt/T).
  const double au = airspeed / length[0];
  d.phi_u = std::exp(-au * dt);
  d.q_u = sigma[0] * std::sqrt(-std::expm1(-2.0 * au * dt));
  d.p_u = sigma[0];
  second_order(sigma[1], length[1], airspeed, dt, d.phi_v, d.q_v, d.p_v, d.c_v);
  second_order(sigma[2], length[2], airspeed, dt, d.phi_w, d.q_w, d.p_w, d.c_w);
  return d;
}

void DrydenState::start(const DrydenStep& d, std::uint64_t key) {
  rng = NormalStream(key);
  u = d.p_u * rng.normal();
  const double v1 = rng.normal(), v2 = rng.normal();
  const double w1 = rng.normal(), w2 = rng.normal();
  v = d.p_v * Eigen::Vector2d(v1, v2);
  w = d.p_w * Eigen::Vector2d(w1, w2);
}

void DrydenState::advance(const DrydenStep& d) {
  u = d.phi_u * u + d.q_u * rng.normal();
  const double v1 = rng.normal(), v2 = rng.normal();
  const double w1 = rng.normal(), w2 = rng.normal();
  v = d.phi_v * v + d.q_v * Eigen::Vector2d(v1, v2);
  w = d.phi_w * w + d.q_w * Eigen::Vector2d(w1, w2);
}

// ---- Model and workspace -------------------------------------------------------------------

bool moving(const ScenarioSpec& s) {
  return !s.wind.steady.isZero(0.0) || !s.wind.gusts.empty() ||
         s.turbulence.model == TurbulenceModel::kDryden;
}

AirModel make_model(const ScenarioSpec& s, double dt) {
  AirModel a;
  const bool dryden = s.turbulence.model == TurbulenceModel::kDryden;
  a.on = moving(s);
  a.turbulence = dryden;
  a.correlation = s.turbulence.correlation;
  a.estimate_gain = -std::expm1(-dt / 2.0);  // τ = 2 s
  if (!dryden) return a;
  // Formed at the trim airspeed unless the spec names another (the point mass has no trim).
  const double V = s.turbulence.airspeed > 0.0 ? s.turbulence.airspeed : s.servo.trim.airspeed;
  // Read at the trim altitude unless the spec names another.
  const double h = s.turbulence.altitude > 0.0 ? s.turbulence.altitude : s.servo.trim.altitude;
  a.dryden = dryden_parameters(s.turbulence, h);
  const bool frozen = a.correlation == TurbulenceCorrelation::kFrozen;
  if (frozen) {
    // The grid resolves the shortest scale length two hundred times (and is no finer than the
    // path flown per step); the filters step over one grid spacing, ds / V in time.
    a.ds = std::max(V * dt, kFrozenGridPerLength * a.dryden.length.minCoeff());
    a.inv_ds = 1.0 / a.ds;
  }
  a.step = DrydenStep::make(a.dryden.sigma, a.dryden.length, V, frozen ? a.ds / V : dt);
  if (frozen) {
    // The ring spans a bound on the formation's along-track extent: 4 (r_0 + r_s) + 50 m and
    // eight samples, r_0 the UAVs' initial spread and r_s the slots' (docs/wind.md).
    const int n = static_cast<int>(s.uavs.size());
    Eigen::Vector3d mean_p = Eigen::Vector3d::Zero();
    for (const UavInit& u : s.uavs) mean_p += u.position;
    mean_p /= std::max(n, 1);
    const Eigen::Vector3d mean_s =
        s.offsets.cols() > 0 ? Eigen::Vector3d(s.offsets.rowwise().mean()) : mean_p * 0.0;
    double spread = 0.0, slots = 0.0;
    for (int i = 0; i < n; ++i) {
      spread = std::max(spread, (s.uavs[static_cast<std::size_t>(i)].position - mean_p).norm());
      if (i < s.offsets.cols()) slots = std::max(slots, (s.offsets.col(i) - mean_s).norm());
    }
    // One along-track field per UAV, mixed across the formation at O(n²) per step: beyond a
    // few thousand UAVs that is most of the run (docs/wind.md).
    if (n > kMaxFrozenUavs) {
      spec_checks::bad("turbulence.correlation",
                       "frozen: " + std::to_string(n) + " UAVs, at most " +
                           std::to_string(kMaxFrozenUavs) +
                           " (its mixing across the formation costs n² per step); use "
                           "\"independent\" for a formation spread over many scale lengths or "
                           "\"common\" for one far smaller than them");
    }
    const double samples = std::ceil((4.0 * (spread + slots) + 50.0) / a.ds) + 8.0;
    // UAVs thousands of kilometres apart (at dt = 0.02 s and 38 m/s) are not in one air
    // mass: refused rather than given a field of gigabytes.
    if (!(samples * std::max(n, 1) <= kMaxFrozenSamples)) {
      spec_checks::bad("turbulence.correlation",
                       "frozen: the UAVs and their slots span " +
                           spec_checks::num(4.0 * (spread + slots)) + " m, a frozen field of " +
                           std::to_string(n) + " UAVs over it would need " +
                           spec_checks::num(samples * std::max(n, 1)) +
                           " samples (at most 2^24); use \"independent\" for UAVs this far apart");
    }
    a.ring = static_cast<int>(samples);
    a.across_tolerance = kAcrossTolerancePerLength * a.dryden.length.minCoeff();
  }
  return a;
}

void allocate(const SimulationModel& m, SimulationWorkspace& w) {
  SimulationOutput& out = w.out;
  if (!m.air.on) {
    out.wind.resize(0, 0);
    out.ground_speed.resize(0, 0);
    return;
  }
  out.wind.resize(w.window, 3 * static_cast<Eigen::Index>(m.n));  // one chunk when streamed
  out.ground_speed.resize(w.window, m.n);
  if (m.air.turbulence && m.air.correlation == TurbulenceCorrelation::kFrozen) {
    const auto n = static_cast<Eigen::Index>(m.n);
    AcrossMixing& x = w.air.across;
    w.air.fields.resize(static_cast<std::size_t>(m.n));
    w.air.samples.resize(static_cast<std::size_t>(m.air.ring) * 3 * static_cast<std::size_t>(m.n));
    for (Eigen::MatrixXd& c : x.mix) c.resize(n, n);
    x.factored.resize(2, n);
    x.now.resize(2, n);
    x.corr.resize(n, n);
    x.scaled.resize(n, n);
  }
  w.air.gust_path0.resize(m.spec.wind.gusts.size() * static_cast<std::size_t>(m.n));
}

std::uint64_t bytes_per_record(const SimulationModel& m) {
  return m.air.on ? sizeof(double) * 4 * static_cast<std::uint64_t>(m.n) : 0;
}

// ---- The field -----------------------------------------------------------------------------

namespace {

using loop::UavWork;

Eigen::Vector3d air_velocity(const UavWork& u) { return u.vel - u.air.wind; }

// The velocity through the mean air (the ground velocity minus the steady wind): it sets the
// path flown through the air, the turbulence's axes and the frozen field's direction, so
// that neither gusts nor turbulence feed back into their own geometry.
Eigen::Vector3d mean_air_velocity(const SimulationModel& m, const UavWork& u) {
  return u.vel - m.spec.wind.steady;
}

std::int64_t ring_slot(std::int64_t j, int ring) {
  const std::int64_t r = j % ring;
  return r < 0 ? r + ring : r;
}

// ⌊x⌋ for |x| < 2^63 without the libm call (the same value).
std::int64_t floor_index(double x) {
  auto j = static_cast<std::int64_t>(x);
  if (static_cast<double>(j) > x) --j;
  return j;
}

// The sums the formation's axes are made of (one pass over the UAVs).
struct AxesSums {
  Eigen::Vector2d dir = Eigen::Vector2d::Zero(), centre = Eigen::Vector2d::Zero();
  void add(const Eigen::Vector3d& mean_air, const UavWork& u) {
    dir += mean_air.head<2>();
    centre += u.pos.head<2>();
  }
};

// The formation's mean air-relative horizontal direction (kept when it vanishes) and, for
// `frozen`, each UAV's along-track coordinate in the air mass: the path the formation's centre
// has flown along that direction (advanced over dt at the centre's horizontal speed through
// the mean air) plus the UAV's along-track offset from the centre.
void formation_axes(const SimulationModel& m, SimulationWorkspace& w, AxesSums sums, double dt) {
  const double norm = sums.dir.norm();
  if (norm > 0.0) w.air.direction = sums.dir / norm;
  if (m.air.correlation != TurbulenceCorrelation::kFrozen) return;
  w.air.path += dt * norm / m.n;
  sums.centre /= m.n;
  for (UavWork& u : w.uav) {
    u.air.coordinate = w.air.path + w.air.direction.dot(u.pos.head<2>() - sums.centre);
  }
}

void formation_axes(const SimulationModel& m, SimulationWorkspace& w) {
  AxesSums sums;
  for (const UavWork& u : w.uav) sums.add(mean_air_velocity(m, u), u);
  formation_axes(m, w, sums, 0.0);
}

// Every UAV's along-track field at grid index j (advanced to it first when `advance`), into
// the ring.
void write_samples(const SimulationModel& m, AirField& f, std::int64_t j, bool advance) {
  const auto n = static_cast<std::size_t>(m.n);
  double* s = f.samples.data() + 3 * n * static_cast<std::size_t>(ring_slot(j, m.air.ring));
  for (std::size_t k = 0; k < n; ++k) {
    DrydenState& d = f.fields[k];
    if (advance) d.advance(m.air.step);
    const Eigen::Vector3d y = d.output(m.air.step);
    s[k] = y.x();
    s[n + k] = y.y();
    s[2 * n + k] = y.z();
  }
}

// The slots' cross-track positions (right of the formation's mean direction of flight, up):
// a ground-frame slot projected on the direction's normal, a velocity-frame one read in its
// formation axes (x forward, y left, z up). Returns the largest move of one since the factor
// was made (infinity before the first).
double slots_across(const SimulationModel& m, const SimulationWorkspace& w,
                    const Eigen::Matrix3Xd& offsets, AcrossMixing& x) {
  const Eigen::Vector2d right(-w.air.direction.y(), w.air.direction.x());
  double moved = 0.0;
  for (Eigen::Index i = 0; i < m.n; ++i) {
    const Eigen::Vector3d o = offsets.col(i);
    const double r = m.velocity_frame ? -o.y() : right.dot(o.head<2>());
    x.now(0, i) = r;
    x.now(1, i) = o.z();
    moved = std::max(moved, (x.now.col(i) - x.factored.col(i)).cwiseAbs().maxCoeff());
  }
  return x.valid ? moved : std::numeric_limits<double>::infinity();
}

// C_a = V_a max(Λ_a, 0)^½ V_aᵀ for R_a(i, j) = g_a(r) + (f_a(r) − g_a(r)) (r_a / r)² over the
// cross-track separations (r_u = 0, r_v right, r_w up; f = e^(−r/L), g = (1 − r/2L) e^(−r/L)):
// the symmetric square root, continuous in R_a (a refactor turns each UAV's wind little) and
// defined for coincident slots (R_a singular). O(n³); only the eigensolver's workspace is
// allocated, at a refactor, not at every step.
void factor_across(const SimulationModel& m, AcrossMixing& x) {
  const Eigen::Index n = m.n;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(n);
  const Eigen::Vector3d& L = m.air.dryden.length;
  for (int a = 0; a < 3; ++a) {
    for (Eigen::Index j = 0; j < n; ++j) {
      x.corr(j, j) = 1.0;
      for (Eigen::Index i = j + 1; i < n; ++i) {
        const double dr = x.now(0, i) - x.now(0, j), dz = x.now(1, i) - x.now(1, j);
        const double r = std::sqrt(dr * dr + dz * dz);
        double rho = 1.0;
        if (r > 0.0) {
          const double f = std::exp(-r / L[a]), g = (1.0 - 0.5 * r / L[a]) * f;
          const double along = a == 1 ? dr : (a == 2 ? dz : 0.0);
          rho = g + (f - g) * (along / r) * (along / r);
        }
        x.corr(i, j) = x.corr(j, i) = rho;
      }
    }
    eig.compute(x.corr);
    const Eigen::VectorXd& lambda = eig.eigenvalues();
    const Eigen::MatrixXd& v = eig.eigenvectors();
    for (Eigen::Index k = 0; k < n; ++k) {
      x.scaled.col(k) = v.col(k) * std::sqrt(std::max(lambda[k], 0.0));
    }
    x.mix[a].noalias() = x.scaled * v.transpose();
  }
  x.factored = x.now;
  x.valid = true;
}

// The mixing for the slots in force now, refactored once one has moved by more than the
// tolerance across the track.
void update_across(const SimulationModel& m, SimulationWorkspace& w,
                   const Eigen::Matrix3Xd& offsets) {
  AcrossMixing& x = w.air.across;
  if (slots_across(m, w, offsets, x) > m.air.across_tolerance) factor_across(m, x);
}

// Draw the frozen field ahead up to the front-most UAV (and one sample beyond).
void extend_field(const SimulationModel& m, SimulationWorkspace& w) {
  double front = -std::numeric_limits<double>::infinity();
  for (const UavWork& u : w.uav) front = std::max(front, u.air.coordinate);
  // Not finite, or beyond any countable index: a diverging run, which its fault check ends.
  if (!(std::abs(front) * m.air.inv_ds < 0x1p62)) return;
  const std::int64_t target = floor_index(front * m.air.inv_ds) + 1;
  AirField& f = w.air;
  // Only the newest `ring` samples are ever read: a front that jumps farther in one step
  // (a run flying apart) skips the ones that would be overwritten at once.
  if (target - f.newest > m.air.ring) f.newest = target - m.air.ring;
  while (f.newest < target) {
    ++f.newest;
    write_samples(m, f, f.newest, true);
  }
}

// The frozen field at UAV i at coordinate x: the UAVs' along-track fields, linear between
// grid samples, mixed by row i of C_a, (1 − φ) C_a,i · F_a[j] + φ C_a,i · F_a[j + 1]; a
// coordinate behind the samples kept (the ring overrun) reads the oldest one (`lo`: the lowest
// index kept).
inline Eigen::Vector3d field_at(const SimulationModel& m, const AirField& f, std::int64_t lo,
                                std::int64_t newest_slot, int i, double x) {
  const double g = x * m.air.inv_ds;
  std::int64_t j = floor_index(g);
  double frac = g - static_cast<double>(j);
  if (j < lo) {
    j = lo;
    frac = 0.0;
  } else if (j >= f.newest) {
    j = f.newest - 1;
    frac = 1.0;
  }
  // j's slot from the newest one's (lo <= j < newest: less than a ring behind), no division.
  std::int64_t slot = newest_slot - (f.newest - j);
  if (slot < 0) slot += m.air.ring;
  const std::int64_t next = slot + 1 == m.air.ring ? 0 : slot + 1;
  const Eigen::Index n = m.n;
  const double* a = f.samples.data() + 3 * n * slot;
  const double* b = f.samples.data() + 3 * n * next;
  Eigen::Vector3d y;
  for (int c = 0; c < 3; ++c) {
    // C_a is symmetric: its row i is its (contiguous) column i.
    const auto row = f.across.mix[c].col(i);
    const double ya = row.dot(Eigen::Map<const Eigen::VectorXd>(a + c * n, n));
    const double yb = row.dot(Eigen::Map<const Eigen::VectorXd>(b + c * n, n));
    y[c] = (1.0 - frac) * ya + frac * yb;
  }
  return y;
}

std::int64_t lowest_kept(const SimulationModel& m, const AirField& f) {
  return std::max(f.oldest, f.newest - m.air.ring + 1);
}

// The gusts' part of the wind at UAV i at time t, added to `wind` (out of line: most runs
// have none).
[[gnu::noinline]] void add_gusts(const SimulationModel& m, SimulationWorkspace& w, int i, double t,
                                 Eigen::Vector3d& wind) {
  const UavWork& u = w.uav[static_cast<std::size_t>(i)];
  const auto& gusts = m.spec.wind.gusts;
  for (std::size_t g = 0; g < gusts.size(); ++g) {
    const GustSpec& gust = gusts[g];
    if (t < gust.start) continue;
    double& path0 =
        w.air.gust_path0[g * static_cast<std::size_t>(m.n) + static_cast<std::size_t>(i)];
    // At the first step past the start, the path flown since the start itself.
    if (std::isnan(path0)) path0 = u.air.path - mean_air_velocity(m, u).norm() * (t - gust.start);
    const double s = u.air.path - path0;
    if (s >= 0.0 && s <= 2.0 * gust.length) {
      wind += 0.5 * (1.0 - std::cos(std::numbers::pi * s / gust.length)) * gust.amplitude;
    }
  }
}

// The turbulence (u, v, w) in G: u along the course, v to its right (east of north), w up.
Eigen::Vector3d turbulence_in_g(const Eigen::Vector3d& y, const Eigen::Vector2d& dir) {
  return {y.x() * dir.x() - y.y() * dir.y(), y.x() * dir.y() + y.y() * dir.x(), y.z()};
}

// What the turbulence of one step shares across the formation: `lo` and `newest_slot`, the
// frozen field's lowest index kept and the ring slot of its newest, and `common`, the `common`
// turbulence in G (the same at every UAV).
struct StepTurbulence {
  std::int64_t lo = 0, newest_slot = 0;
  Eigen::Vector3d common = Eigen::Vector3d::Zero();
};

StepTurbulence step_turbulence(const SimulationModel& m, const AirField& f) {
  StepTurbulence st;
  if (!m.air.turbulence) return st;
  if (m.air.correlation == TurbulenceCorrelation::kFrozen) {
    st.lo = lowest_kept(m, f);
    st.newest_slot = ring_slot(f.newest, m.air.ring);
  }
  if (m.air.correlation == TurbulenceCorrelation::kCommon) {
    st.common = turbulence_in_g(f.state.output(m.air.step), f.direction);
  }
  return st;
}

// The total wind at UAV i at time t, G.
inline Eigen::Vector3d wind_at(const SimulationModel& m, SimulationWorkspace& w, int i, double t,
                               const StepTurbulence& st) {
  const UavWork& u = w.uav[static_cast<std::size_t>(i)];
  Eigen::Vector3d wind = m.spec.wind.steady;
  if (!m.spec.wind.gusts.empty()) add_gusts(m, w, i, t, wind);
  if (!m.air.turbulence) return wind;
  Eigen::Vector3d g;
  switch (m.air.correlation) {
    case TurbulenceCorrelation::kIndependent: {
      Eigen::Vector2d dir = w.air.direction;
      const Eigen::Vector2d h = mean_air_velocity(m, u).head<2>();
      if (h.norm() > 0.0) dir = h / h.norm();
      g = turbulence_in_g(u.air.turbulence.output(m.air.step), dir);
      break;
    }
    case TurbulenceCorrelation::kCommon:
      g = st.common;
      break;
    case TurbulenceCorrelation::kFrozen:
    default:
      g = turbulence_in_g(field_at(m, w.air, st.lo, st.newest_slot, i, u.air.coordinate),
                          w.air.direction);
      break;
  }
  wind.x() += g.x();
  wind.y() += g.y();
  wind.z() += g.z();
  return wind;
}

// The new wind at every UAV: the ground velocity is kept, the air-relative velocity takes the
// change. For the linear plant V, α, β follow by the exact map of v_a − Δw at θ and ψ held
// (docs/wind.md): V = |v_a|, the flight-path angle atan2(v_z, |v_h|) and the course turned
// from the old one by the angle of v_a's horizontal part against it.
void take_winds(const SimulationModel& m, SimulationWorkspace& w, double t,
                const StepTurbulence& st) {
  const TrimPoint& tp = m.spec.servo.trim;
  for (int i = 0; i < m.n; ++i) {
    UavWork& u = w.uav[static_cast<std::size_t>(i)];
    const Eigen::Vector3d wind = wind_at(m, w, i, t, st);
    if (m.linear && wind != u.air.wind) {
      const Eigen::Vector3d va = u.vel - wind;
      const VelocityAngles a = velocity_angles(va, u.cos_course, u.sin_course);
      u.lon[0] = va.norm() - tp.airspeed;
      u.lon[1] = (tp.theta + u.lon[2]) - a.flight_path - tp.alpha;
      u.lat[0] = (u.course + a.turn) - u.lat[2] - tp.beta;
      // The new course's cos/sin from v_a itself (its horizontal direction).
      const double h = std::sqrt(va.x() * va.x() + va.y() * va.y());
      if (h > 0.0) {
        u.course = u.lat[2] + (tp.beta + u.lat[0]);
        u.cos_course = va.x() / h;
        u.sin_course = va.y() / h;
        u.course_rotations = 0;
      } else {
        u.set_course(u.lat[2] + (tp.beta + u.lat[0]));
      }
    }
    u.air.wind = wind;
  }
}

}  // namespace

void start(const SimulationModel& m, std::uint64_t seed, std::uint64_t run,
           SimulationWorkspace& w) {
  if (!m.air.on) return;
  AirField& f = w.air;
  std::fill(f.gust_path0.begin(), f.gust_path0.end(), std::numeric_limits<double>::quiet_NaN());
  f.direction = {1.0, 0.0};
  f.path = 0.0;
  if (m.air.turbulence) {
    const auto key = [&](int i) {
      return domain_stream_key(StreamDomain::kTurbulence, seed, run, static_cast<std::uint64_t>(i));
    };
    if (m.air.correlation == TurbulenceCorrelation::kIndependent) {
      for (int i = 0; i < m.n; ++i)
        w.uav[static_cast<std::size_t>(i)].air.turbulence.start(m.air.step, key(i));
    } else if (m.air.correlation == TurbulenceCorrelation::kFrozen) {
      for (int i = 0; i < m.n; ++i) f.fields[static_cast<std::size_t>(i)].start(m.air.step, key(i));
    } else {
      f.state.start(m.air.step, key(0));
    }
  }
  // The plants start air-relative: their velocity through the mean air is v_a(0).
  for (UavWork& u : w.uav) u.vel += m.spec.wind.steady;
  formation_axes(m, w);
  if (m.air.turbulence && m.air.correlation == TurbulenceCorrelation::kFrozen) {
    double rear = std::numeric_limits<double>::infinity();
    for (const UavWork& u : w.uav) rear = std::min(rear, u.air.coordinate);
    f.oldest = f.newest = static_cast<std::int64_t>(std::floor(rear * m.air.inv_ds)) - 1;
    write_samples(m, f, f.newest, false);
    extend_field(m, w);
    // The network's offsets are set after the air's start: the scenario's are in force.
    f.across.valid = false;
    update_across(m, w, m.spec.offsets);
  }
  const StepTurbulence st = step_turbulence(m, f);
  for (int i = 0; i < m.n; ++i) {
    UavWork& u = w.uav[static_cast<std::size_t>(i)];
    const Eigen::Vector3d w0 = wind_at(m, w, i, 0.0, st);
    u.air.wind = w0;
    u.air.estimate = w0;
    if (m.nonlinear) {
      u.x6.segment<3>(kU) += body_wind(u.x6, to_ned(w0));
      u.vel = loop::nonlinear_velocity(u.x6);
    } else {
      u.vel += w0 - m.spec.wind.steady;
    }
    u.v_desired = u.vel;
  }
}

void update(const SimulationModel& m, SimulationWorkspace& w, double t) {
  // One pass: the path each UAV flew (the gusts') and the sums of the formation's axes.
  if (!m.spec.wind.gusts.empty()) {
    for (UavWork& u : w.uav) u.air.path += m.dt * mean_air_velocity(m, u).norm();
  }
  if (m.air.turbulence) {
    AxesSums sums;
    if (m.air.correlation != TurbulenceCorrelation::kIndependent) {
      for (const UavWork& u : w.uav) sums.add(mean_air_velocity(m, u), u);
    }
    switch (m.air.correlation) {
      case TurbulenceCorrelation::kIndependent:
        for (UavWork& u : w.uav) u.air.turbulence.advance(m.air.step);
        break;
      case TurbulenceCorrelation::kCommon:
        w.air.state.advance(m.air.step);
        formation_axes(m, w, sums, m.dt);
        break;
      case TurbulenceCorrelation::kFrozen:
      default:
        formation_axes(m, w, sums, m.dt);
        extend_field(m, w);
        update_across(m, w, m.net.events ? w.net.offsets : m.spec.offsets);
        break;
    }
  }
  take_winds(m, w, t, step_turbulence(m, w.air));
}

void estimate_wind(const SimulationModel& m, UavWork& u) {
  u.air.estimate += m.air.estimate_gain * (u.meas_v - air_velocity(u) - u.air.estimate);
}

void record(const SimulationModel& m, SimulationWorkspace& w, Eigen::Index q) {
  double* wind_r = w.out.wind.data() + q * w.out.wind.cols();
  double* gs_r = w.out.ground_speed.data() + q * w.out.ground_speed.cols();
  for (int i = 0; i < m.n; ++i) {
    const UavWork& u = w.uav[static_cast<std::size_t>(i)];
    for (int a = 0; a < 3; ++a) wind_r[3 * i + a] = u.air.wind[a];
    gs_r[i] = u.vel.norm();
  }
}

}  // namespace air
}  // namespace uavform
