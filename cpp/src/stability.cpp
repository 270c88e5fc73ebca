// Stability of the whole formation (paper §3.3, Eq. (26); docs/stability.md; errata E1, E5): the
// per-UAV linearization, the formation matrix, its direct eigen-analysis and the
// decomposition over the Laplacian eigenvalues (Fax & Murray 2004), the double-integrator
// condition of Yu, Chen & Cao (2010). Derivation: docs/stability.md.
#include "uavform/stability.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <unsupported/Eigen/KroneckerProduct>
#include <unsupported/Eigen/MatrixFunctions>

namespace uavform {
namespace {

using Complex = std::complex<double>;

[[noreturn]] void bad(const std::string& msg) { throw std::invalid_argument("stability: " + msg); }

std::string num(double v, int precision = 6) {
  std::ostringstream os;
  os.precision(precision);
  os << v;
  return os.str();
}

std::string cnum(Complex z, int precision = 4) {
  std::ostringstream os;
  os.precision(precision);
  os << z.real();
  if (z.imag() != 0.0) os << (z.imag() > 0 ? "+" : "-") << std::abs(z.imag()) << "j";
  return os.str();
}

std::string uav_list(const std::vector<int>& v) {
  std::string out;
  for (std::size_t k = 0; k < v.size(); ++k) out += (k ? ", " : "") + std::to_string(v[k]);
  return out;
}

void check_supported(const ScenarioSpec& s) {
  validate(s);  // the simulator's own checks (names the field)
  if (s.plant == SimPlant::kNonlinear) {
    bad("plant = 'nonlinear' is not supported: the analysis linearizes the closed loop; use "
        "plant = 'linear' (the linearization the inner loop was designed on) or 'point_mass'");
  }
  if (s.sync.mode == SyncMode::kAcceleration) {
    bad("sync.mode = 'acceleration' is not supported: its tracking error uses the "
        "degree-normalized D^-1 L, which does not share the Laplacian's eigenvectors; use "
        "sync.mode = 'off' or 'estimator'");
  }
  if (s.frame == FormationFrame::kVelocity) {
    bad("formation.frame = 'velocity' is not supported: offsets that turn with each UAV's "
        "course add coupling that depends on the offsets, not of Laplacian form; use "
        "formation.frame = 'ground'");
  }
  if (s.leader.enabled) {
    bad("guidance.leader is not supported: the analysis covers leaderless consensus");
  }
  if (s.plant == SimPlant::kLinear) {
    const double V = s.servo.trim.airspeed;
    if (!(V > s.speed_min && V < s.speed_max)) {
      bad("trim airspeed " + num(V) + " m/s must lie strictly inside guidance.speed_min/max [" +
          num(s.speed_min) + ", " + num(s.speed_max) +
          "] m/s: at the band's edge the speed command is clipped and the loop is not linear");
    }
    if (!s.servo.gains.K_lon.allFinite() || !s.servo.gains.K_lat.allFinite()) {
      bad("servo.gains must be finite");
    }
    if (!s.linear.A_lon.allFinite() || !s.linear.A_lat.allFinite()) {
      bad("linear model must be finite");
    }
  }
}

// Real or complex eigenvalues of a real matrix.
Eigen::VectorXcd eig_real(const Eigen::Ref<const Eigen::MatrixXd>& a) {
  if (a.rows() == 0) return {};
  Eigen::EigenSolver<Eigen::MatrixXd> es(a, false);
  if (es.info() != Eigen::Success) throw std::runtime_error("stability: eigensolver failed");
  return es.eigenvalues();
}

Eigen::VectorXcd eig_complex(const Eigen::Ref<const Eigen::MatrixXcd>& a) {
  if (a.rows() == 0) return {};
  Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(a, false);
  if (es.info() != Eigen::Success) throw std::runtime_error("stability: eigensolver failed");
  return es.eigenvalues();
}

// spec(A − λ M).
Eigen::VectorXcd block_eigenvalues(const Eigen::MatrixXd& A, const Eigen::MatrixXd& M,
                                   Complex lambda) {
  if (lambda.imag() == 0.0) return eig_real(A - lambda.real() * M);
  return eig_complex(A.cast<Complex>() - lambda * M.cast<Complex>());
}

double max_real(const Eigen::VectorXcd& v) {
  double m = -std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < v.size(); ++i) m = std::max(m, v[i].real());
  return m;
}

double max_abs(const Eigen::VectorXcd& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }

// Eigenvalues of A with the rigid-motion subspace taken out by an exact orthogonal
// similarity: with Q = [Q1 Q2] from a QR of the rigid basis, Qᵀ A Q is block upper
// triangular and its (1, 1) block is nilpotent (sampled: I + nilpotent), so
// spec(A) = {0 ×6} ∪ spec(Q2ᵀ A Q2) (sampled: {1 ×6} ∪ …).
Eigen::VectorXcd reduced_eigenvalues(const Eigen::MatrixXd& A, const Eigen::MatrixXd& basis) {
  const Eigen::Index nx = A.rows();
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(basis);
  Eigen::MatrixXd t = A;
  t.applyOnTheLeft(qr.householderQ().adjoint());
  t.applyOnTheRight(qr.householderQ());
  return eig_real(t.bottomRightCorner(nx - kRigidMotionCount, nx - kRigidMotionCount));
}

// Everything an analysis needs: the per-UAV matrices of the continuous or the sampled
// loop (A − λM blocks either way), the Laplacian spectrum, the λ = 0 block's eigenvalues.
struct Prepared {
  UavLinearization model;
  std::optional<SampledLinearization> sampled;
  LaplacianSpectrum lap;
  Eigen::VectorXcd reduced0;  // spec of the λ = 0 block outside the rigid motion (rates)
  std::vector<int> roots;

  [[nodiscard]] const Eigen::MatrixXd& A() const { return sampled ? sampled->F : model.A; }
  [[nodiscard]] Eigen::MatrixXd M(double gamma) const {
    return sampled ? sampled->M(gamma) : model.M(gamma);
  }
  // Sampled: z → log(z)/dt (rates in 1/s, comparable with the continuous spectrum).
  [[nodiscard]] Eigen::VectorXcd rates(Eigen::VectorXcd e) const {
    if (!sampled) return e;
    const double tiny = std::numeric_limits<double>::min();
    for (Eigen::Index i = 0; i < e.size(); ++i) {
      const double r = std::max(std::abs(e[i]), tiny);
      e[i] = Complex(std::log(r), std::arg(e[i])) / sampled->dt;
    }
    return e;
  }
  [[nodiscard]] Eigen::VectorXcd block(Complex lambda, const Eigen::MatrixXd& M_) const {
    return rates(block_eigenvalues(A(), M_, lambda));
  }
};

Prepared prepare(const ScenarioSpec& s, const StabilityOptions& opt) {
  if (!std::isfinite(opt.course)) bad("course must be finite");
  if (!(opt.tolerance >= 0.0) || !std::isfinite(opt.tolerance)) bad("tolerance must be >= 0");
  Prepared p{linearize_uav(s, opt.course),
             std::nullopt,
             laplacian_spectrum(s.topology, opt.dense_solver),
             {},
             {}};
  if (opt.sampled) p.sampled = sample_uav(p.model, s);
  p.reduced0 = p.rates(reduced_eigenvalues(p.A(), p.model.rigid_basis));
  p.roots = s.topology.spanning_tree_roots();
  return p;
}

struct Sweep {
  double margin;
  double radius;
};

// Margin and spectral radius at (γ, weight scale), one block per Laplacian eigenvalue with
// Im λ >= 0 (a conjugate block has the conjugate spectrum).
Sweep sweep_point(const Prepared& p, double gamma, double scale) {
  const Eigen::MatrixXd M = p.M(gamma);
  Sweep out{max_real(p.reduced0), max_abs(p.reduced0)};
  if (p.lap.zero_count > 1) out.margin = std::max(out.margin, 0.0);
  const Eigen::VectorXcd& lam = p.lap.eigenvalues;
  for (Eigen::Index k = p.lap.zero_count; k < lam.size(); ++k) {
    if (lam[k].imag() < 0.0) continue;
    const Eigen::VectorXcd e = p.block(scale * lam[k], M);
    out.margin = std::max(out.margin, max_real(e));
    out.radius = std::max(out.radius, max_abs(e));
  }
  return out;
}

bool verdict(const Prepared& p, const Sweep& w, double tolerance) {
  return !p.roots.empty() && w.margin < -tolerance * std::max(1.0, w.radius);
}

void finish(StabilityResult& r, const Prepared& p, const StabilityOptions& opt) {
  const Eigen::Index N = r.eigenvalues.size();
  r.has_spanning_tree = !p.roots.empty();
  r.spanning_tree_roots = p.roots;
  r.laplacian_eigenvalues = p.lap.eigenvalues;
  r.laplacian_zero_count = p.lap.zero_count;
  r.states_per_uav = p.model.states();
  r.rigid_motion_eigenvalues = r.eigenvalues.head(kRigidMotionCount);
  r.spectral_radius = max_abs(r.eigenvalues);
  r.tolerance = opt.tolerance * std::max(1.0, r.spectral_radius);
  r.max_real_part = -std::numeric_limits<double>::infinity();
  Eigen::Index crit = -1;
  for (Eigen::Index i = kRigidMotionCount; i < N; ++i) {
    const double re = r.eigenvalues[i].real();
    // Ties: prefer the eigenvalue with Im >= 0 of a conjugate pair.
    if (re > r.max_real_part || (re == r.max_real_part && crit >= 0 &&
                                 r.eigenvalues[i].imag() > r.eigenvalues[crit].imag())) {
      r.max_real_part = re;
      crit = i;
    }
  }
  if (crit >= 0) {
    r.critical_eigenvalue = r.eigenvalues[crit];
    r.critical_laplacian_index = r.laplacian_index[crit];
  }
  r.marginal = crit >= 0 && std::abs(r.max_real_part) <= r.tolerance;
  r.stable = r.has_spanning_tree && r.max_real_part < -r.tolerance;

  const std::string where = r.critical_laplacian_index >= 0
                                ? " (block of Laplacian eigenvalue " +
                                      cnum(r.laplacian_eigenvalues[r.critical_laplacian_index], 6) +
                                      ")"
                                : "";
  std::string reason;
  if (!r.has_spanning_tree) {
    std::string groups;
    for (std::size_t k = 0; k < p.lap.source_components.size(); ++k) {
      groups += (k ? "; " : "") + std::string("{") + uav_list(p.lap.source_components[k]) + "}";
    }
    reason = "Not stable: the communication graph has no directed spanning tree: " +
             std::to_string(p.lap.zero_count) +
             " groups of UAVs hear nobody outside their group (" + groups +
             "), so the groups cannot agree on one motion and each extra group adds " +
             std::to_string(kRigidMotionCount) + " eigenvalues at 0.";
  } else if (crit < 0) {
    reason = "Stable: a single UAV with an ideal inner loop has only its rigid motion.";
  } else if (r.marginal) {
    reason = "Not asymptotically stable: the largest real part outside the " +
             std::to_string(kRigidMotionCount) + " rigid-motion eigenvalues, " +
             num(r.max_real_part, 3) + " at " + cnum(r.critical_eigenvalue) + where +
             ", is zero within the numerical tolerance " + num(r.tolerance, 2) + ".";
  } else if (r.stable) {
    reason = "Stable: all " + std::to_string(N - kRigidMotionCount) + " eigenvalues outside the " +
             std::to_string(kRigidMotionCount) +
             " rigid-motion ones have negative real part; the slowest, " +
             cnum(r.critical_eigenvalue) + where + ", decays at " + num(-r.max_real_part, 4) +
             " 1/s.";
  } else {
    reason = "Not stable: eigenvalue " + cnum(r.critical_eigenvalue) + where +
             " has positive real part " + num(r.max_real_part, 4) +
             " 1/s, so the relative motion of the UAVs grows.";
  }
  if (r.sampled) {
    reason += " (Sampled loop at dt = " + num(r.dt) + " s; eigenvalues as rates log(z)/dt.)";
  }
  r.reason = reason;
}

}  // namespace

// -------------------------------------------------------------------------- linearization
UavLinearization linearize_uav(const ScenarioSpec& s, double course) {
  check_supported(s);
  if (!std::isfinite(course)) bad("course must be finite");
  UavLinearization m;
  m.plant = s.plant;
  m.conversion = s.conversion;
  m.sync = s.sync.mode;
  m.course = course;
  m.gamma = s.gamma;
  m.c = s.sync.mode == SyncMode::kEstimator ? s.sync.c : 0.0;
  const bool est = s.sync.mode == SyncMode::kEstimator;
  const bool linear = s.plant == SimPlant::kLinear;

  // Layout.
  const int n_core = linear ? 22 : 6;
  const int nx = n_core + (est ? 6 : 0);
  const int pos = linear ? 19 : 0;
  const int ref = linear ? 16 : 3;  // reference states; the velocity for the point mass
  const int xi = n_core, wi = n_core + 3;
  m.position_offset = pos;
  m.reference_offset = ref;
  m.A = Eigen::MatrixXd::Zero(nx, nx);
  m.B_a = Eigen::MatrixXd::Zero(nx, 3);
  m.B_e = Eigen::MatrixXd::Zero(nx, 3);
  m.C_p = Eigen::MatrixXd::Zero(3, nx);
  m.C_v = Eigen::MatrixXd::Zero(3, nx);
  m.C_p.middleCols(pos, 3).setIdentity();
  const char* axes[3] = {"x", "y", "z"};

  if (linear) {
    const TrimPoint& t = s.servo.trim;
    const LinearModel& lin = s.linear;
    const ServoGain& Kl = s.servo.gains.K_lon;
    const ServoGain& Kt = s.servo.gains.K_lat;
    const double V = t.airspeed, g0 = t.flight_path_angle;
    const double cg = std::cos(g0), sg = std::sin(g0), cc = std::cos(course), sc = std::sin(course);
    // G = ∂v/∂(V, γ, χ) of v = V (cos γ cos χ, cos γ sin χ, sin γ).
    m.G << cg * cc, -V * sg * cc, -V * cg * sc,  //
        cg * sc, -V * sg * sc, V * cg * cc,      //
        sg, V * cg, 0.0;
    // H^a (Eq. 24): Jacobian of acceleration_to_rates(a, v*) in a; the rates are linear in
    // a and vanish at a = 0, so the dependence on v drops out of the linearization.
    m.H << cg * cc, cg * sc, sg,             //
        -sg * cc / V, -sg * sc / V, cg / V,  //
        -sc / (V * cg), cc / (V * cg), 0.0;
    // R: deviations of the references (V_ref, γ_ref, χ_ref) in terms of the state.
    Eigen::MatrixXd R = Eigen::MatrixXd::Zero(3, nx);
    if (s.conversion == Conversion::kKinematic) {
      R.middleCols(ref, 3).setIdentity();
      m.B_a.middleRows(ref, 3) = m.H;  // r' = H^a a
    } else {
      R.middleCols(ref, 3) = m.H;  // (V, γ, χ)(v_d) linearized: its Jacobian is H^a too
      m.B_a.middleRows(ref, 3).setIdentity();  // v_d' = a
    }
    // Servo error coordinates (servo.hpp): e_lon = x_lon with e[0] = ΔV − ΔV_ref,
    // e[2] = Δθ − Δγ_ref (θ_ref = γ_ref + α*, θ* = γ* + α*); e_lat = x_lat with
    // e[2] = Δψ − Δχ_ref.
    Eigen::MatrixXd e_lon = Eigen::MatrixXd::Zero(6, nx), e_lat = Eigen::MatrixXd::Zero(7, nx);
    e_lon.leftCols(6).setIdentity();
    e_lat.middleCols(6, 7).setIdentity();
    e_lon.row(0) -= R.row(0);
    e_lon.row(2) -= R.row(1);
    e_lat.row(2) -= R.row(2);
    Eigen::MatrixXd z_lon = Eigen::MatrixXd::Zero(2, nx), z_lat = Eigen::MatrixXd::Zero(1, nx);
    z_lon(0, 13) = z_lon(1, 14) = z_lat(0, 15) = 1.0;
    const Eigen::MatrixXd u_lon = -Kl.leftCols<6>() * e_lon - Kl.rightCols<2>() * z_lon;
    const Eigen::MatrixXd u_lat = -Kt.leftCols<7>() * e_lat - Kt.col(7) * z_lat;
    m.A.block(0, 0, 6, 6) = lin.A_lon;
    m.A.block(6, 6, 7, 7) = lin.A_lat;
    m.A.middleRows(0, 6) += lin.B_lon * u_lon;
    m.A.middleRows(6, 7) += lin.B_lat * u_lat;
    m.K_u.resize(4, nx);
    m.K_u << u_lon, u_lat;
    m.A.row(13) = e_lon.row(0);  // z' = y − r
    m.A.row(14) = e_lon.row(2);
    m.A.row(15) = e_lat.row(2);
    // Ground velocity v = V (cos γ cos χ, …) with γ = θ − α, χ = ψ + β (docs/guidance.md).
    Eigen::MatrixXd vgc = Eigen::MatrixXd::Zero(3, nx);
    vgc(0, 0) = 1.0;
    vgc(1, 2) = 1.0;
    vgc(1, 1) = -1.0;
    vgc(2, 8) = 1.0;
    vgc(2, 6) = 1.0;
    m.C_v = m.G * vgc;
    m.A.middleRows(pos, 3) = m.C_v;  // ρ' = v
    m.state_names = {"dV",      "dalpha", "dtheta",  "q",    "dthrottle", "delevator",
                     "beta",    "phi",    "dpsi",    "p",    "r",         "daileron",
                     "drudder", "z_V",    "z_theta", "z_psi"};
    if (s.conversion == Conversion::kKinematic) {
      for (const char* n : {"dV_ref", "dgamma_ref", "dchi_ref"}) m.state_names.emplace_back(n);
    } else {
      for (const char* a : axes) m.state_names.push_back(std::string("dv_d") + a);
    }
    for (const char* a : axes) m.state_names.push_back(std::string("drho_") + a);
  } else {
    m.A.block(pos, ref, 3, 3).setIdentity();  // ρ' = v
    m.B_a.middleRows(ref, 3).setIdentity();   // v' = a
    m.C_v.middleCols(ref, 3).setIdentity();
    for (const char* a : axes) m.state_names.push_back(std::string("drho_") + a);
    for (const char* a : axes) m.state_names.push_back(std::string("dv_") + a);
  }

  if (est) {
    // ξ' = v + K3 e* + K4 ∫e*, e* = (ρ − ξ) + d e (Eqs. 30–31; `estimator`,
    // docs/synchronization.md).
    const double K3 = s.sync.K3, K4 = s.sync.K4, d = s.sync.d;
    Eigen::MatrixXd S_xi = Eigen::MatrixXd::Zero(3, nx), S_w = Eigen::MatrixXd::Zero(3, nx);
    S_xi.middleCols(xi, 3).setIdentity();
    S_w.middleCols(wi, 3).setIdentity();
    m.A.middleRows(xi, 3) = m.C_v + K3 * (m.C_p - S_xi) + K4 * S_w;
    m.A.middleRows(wi, 3) = m.C_p - S_xi;
    m.B_e.middleRows(xi, 3) = K3 * d * Eigen::Matrix3d::Identity();
    m.B_e.middleRows(wi, 3) = d * Eigen::Matrix3d::Identity();
    m.C_g = S_xi;
    for (const char* a : axes) m.state_names.push_back(std::string("dxi_") + a);
    for (const char* a : axes) m.state_names.push_back(std::string("int_estar_") + a);
  } else {
    m.C_g = m.C_p;
  }
  m.M0 = m.B_a * m.C_g + m.B_e * (m.C_g + m.c * m.C_v);
  m.M1 = m.B_a * m.C_v;

  // Rigid-motion basis.
  m.rigid_basis = Eigen::MatrixXd::Zero(nx, kRigidMotionCount);
  for (int a = 0; a < 3; ++a) {
    m.rigid_basis(pos + a, a) = 1.0;
    if (est) m.rigid_basis(xi + a, a) = 1.0;
    m.rigid_basis(ref + a, 3 + a) = 1.0;
  }
  if (linear) {
    // Servo states (plant + integrators, 16) at their steady state for a constant
    // reference change: A_ss s = −A_sr e_a. A_ss is the servo closed loop (Hurwitz by design).
    const Eigen::MatrixXd A_ss = m.A.topLeftCorner(16, 16);
    Eigen::FullPivLU<Eigen::MatrixXd> lu(A_ss);
    if (!lu.isInvertible()) {
      bad("servo.gains: the inner loop has a pole at 0, the servo steady state is undefined");
    }
    m.rigid_basis.block(0, 3, 16, 3) = lu.solve(-m.A.block(0, ref, 16, 3));
  }
  return m;
}

Eigen::MatrixXd formation_matrix(const UavLinearization& m, const Topology& g, double gamma) {
  if (!std::isfinite(gamma)) bad("gamma must be finite");
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(g.n(), g.n());
  return Eigen::kroneckerProduct(I, m.A).eval() -
         Eigen::kroneckerProduct(g.laplacian(), m.M(gamma)).eval();
}

SampledLinearization sample_uav(const UavLinearization& m, const ScenarioSpec& s) {
  if (!(s.dt > 0.0) || !std::isfinite(s.dt)) bad("dt must be > 0 for the sampled analysis");
  if (s.substeps < 1) bad("substeps must be >= 1");
  const Eigen::Index nx = m.states();
  const double dt = s.dt;
  SampledLinearization d;
  d.dt = dt;
  // Integrators (servo z, references, estimator) are forward Euler: I + dt A on their rows;
  // the reference rows of A are zero (they move only through the coupling).
  d.F = Eigen::MatrixXd::Identity(nx, nx) + dt * m.A;
  d.B_a = dt * m.B_a;
  d.B_e = dt * m.B_e;
  const int pos = m.position_offset;
  if (m.plant == SimPlant::kLinear) {
    // Plant (13 states) under the held command u = K_u x: x(t) = Φ(t) x + Γ(t) u.
    const LinearModel& lin = s.linear;
    Eigen::Matrix<double, 17, 17> Z = Eigen::Matrix<double, 17, 17>::Zero();
    Z.block<6, 6>(0, 0) = lin.A_lon;
    Z.block<7, 7>(6, 6) = lin.A_lat;
    Z.block<6, 2>(0, 13) = lin.B_lon;
    Z.block<7, 2>(6, 15) = lin.B_lat;
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(13, nx);
    S.leftCols(13).setIdentity();
    auto plant_at = [&](double t) -> Eigen::MatrixXd {  // 13 × nx
      const Eigen::Matrix<double, 17, 17> E = (Z * t).exp();
      return E.topLeftCorner<13, 13>() * S + E.topRightCorner<13, 4>() * m.K_u;
    };
    d.F.topRows(13) = plant_at(dt);
    // Position: Simpson's rule on ρ' = v(x(t)) per substep, v linearized (C_v).
    const int sub = s.substeps;
    const double h = dt / sub;
    const Eigen::MatrixXd Cv = m.C_v.leftCols(13);
    Eigen::MatrixXd rows = m.C_p;
    for (int q = 0; q < sub; ++q) {
      rows += (h / 6.0) * Cv *
              (plant_at(q * h) + 4.0 * plant_at((q + 0.5) * h) + plant_at((q + 1) * h));
    }
    d.F.middleRows(pos, 3) = rows;
  } else {
    // ρ'' = a is exact under the hold: ρ+ = ρ + dt v + dt²/2 a, v+ = v + dt a.
    d.B_a.middleRows(pos, 3) = 0.5 * dt * dt * Eigen::Matrix3d::Identity();
  }
  d.M0 = d.B_a * m.C_g + d.B_e * (m.C_g + m.c * m.C_v);
  d.M1 = d.B_a * m.C_v;
  return d;
}

// ---------------------------------------------------------------------------- Laplacian
Eigen::VectorXcd dense_eigenvalues(const Eigen::MatrixXd& a, bool symmetric) {
  if (!symmetric) return eig_real(a);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(a, Eigen::EigenvaluesOnly);
  if (es.info() != Eigen::Success) throw std::runtime_error("stability: eigensolver failed");
  return es.eigenvalues().cast<Complex>();
}

LaplacianSpectrum laplacian_spectrum(const Topology& g, const DenseEigenvalues& solver) {
  const int n = g.n();
  const Topology::Components cc = g.strong_components();
  const int ncomp = cc.count;
  const std::vector<char>& source = cc.source;
  std::vector<std::vector<int>> members(ncomp);
  for (int i = 0; i < n; ++i) members[cc.of[i]].push_back(i);
  LaplacianSpectrum out;
  const Eigen::MatrixXd Lfull = g.laplacian();
  out.symmetric = Lfull == Lfull.transpose();
  std::vector<Complex> rest;
  for (int c = 0; c < ncomp; ++c) {
    const std::vector<int>& idx = members[c];
    const auto m = static_cast<Eigen::Index>(idx.size());
    if (source[c]) {
      ++out.zero_count;
      out.source_components.push_back(idx);
    }
    if (m == 1) {
      if (!source[c]) rest.emplace_back(g.in_degree(idx[0]), 0.0);
      continue;
    }
    Eigen::MatrixXd Lc(m, m);
    for (Eigen::Index a = 0; a < m; ++a) {
      for (Eigen::Index b = 0; b < m; ++b) Lc(a, b) = Lfull(idx[a], idx[b]);
    }
    const bool sym = Lc == Lc.transpose();
    Eigen::MatrixXd T;
    if (source[c]) {
      // L_cc 1 = 0: deflate the ones vector exactly with one Householder reflector.
      Eigen::HouseholderQR<Eigen::MatrixXd> qr(Eigen::MatrixXd::Ones(m, 1));
      Eigen::MatrixXd t = Lc;
      t.applyOnTheLeft(qr.householderQ().adjoint());
      t.applyOnTheRight(qr.householderQ());
      T = t.bottomRightCorner(m - 1, m - 1);
    } else {
      T = Lc;
    }
    // The reflector is symmetric, so T stays symmetric up to rounding (a symmetric solver
    // reads one triangle).
    const Eigen::VectorXcd e = solver ? solver(T, sym) : dense_eigenvalues(T, sym);
    if (e.size() != T.rows()) throw std::runtime_error("stability: eigensolver hook failed");
    for (Eigen::Index k = 0; k < e.size(); ++k)
      rest.push_back(sym ? Complex(e[k].real(), 0.0) : e[k]);
  }
  std::sort(rest.begin(), rest.end(), [](Complex a, Complex b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() > b.imag();
  });
  out.eigenvalues.resize(n);
  out.eigenvalues.head(out.zero_count).setZero();
  for (std::size_t k = 0; k < rest.size(); ++k)
    out.eigenvalues[out.zero_count + static_cast<Eigen::Index>(k)] = rest[k];
  return out;
}

// ---------------------------------------------------------------------------- analysis
StabilityResult analyze_stability(const ScenarioSpec& s, StabilityMethod method,
                                  const StabilityOptions& opt) {
  const Prepared p = prepare(s, opt);
  const UavLinearization& m = p.model;
  const int nx = m.states(), n = s.topology.n();
  const Eigen::Index N = static_cast<Eigen::Index>(nx) * n;
  const int R = kRigidMotionCount;
  StabilityResult r;
  r.method = method;
  r.sampled = p.sampled.has_value();
  r.dt = r.sampled ? p.sampled->dt : 0.0;
  r.eigenvalues.resize(N);
  r.laplacian_index = Eigen::VectorXi::Constant(N, -1);
  r.eigenvalues.head(R).setZero();  // the rigid motion: structural zeros

  if (method == StabilityMethod::kDecomposed) {
    const Eigen::MatrixXd M = p.M(s.gamma);
    Eigen::Index at = R;
    auto put = [&](const Eigen::VectorXcd& e, int k) {
      r.eigenvalues.segment(at, e.size()) = e;
      r.laplacian_index.segment(at, e.size()).setConstant(k);
      at += e.size();
    };
    const Eigen::VectorXcd& lam = p.lap.eigenvalues;
    for (int k = 0; k < p.lap.zero_count; ++k) {
      if (k > 0) put(Eigen::VectorXcd::Zero(R), k);  // an extra group's own rigid motion
      put(p.reduced0, k);
    }
    // Conjugate Laplacian eigenvalues give conjugate blocks: solve one of each pair. The
    // real Schur form returns the pairs exactly conjugate.
    std::map<std::pair<double, double>, std::vector<int>> solved;  // (re, im) with im > 0
    std::vector<Eigen::VectorXcd> cache(static_cast<std::size_t>(n));
    for (int k = p.lap.zero_count; k < n; ++k) {
      if (lam[k].imag() < 0.0) continue;
      cache[k] = p.block(lam[k], M);
      if (lam[k].imag() > 0.0) solved[{lam[k].real(), lam[k].imag()}].push_back(k);
      put(cache[k], k);
    }
    for (int k = p.lap.zero_count; k < n; ++k) {
      if (lam[k].imag() >= 0.0) continue;
      auto it = solved.find({lam[k].real(), -lam[k].imag()});
      if (it != solved.end() && !it->second.empty()) {
        put(cache[it->second.back()].conjugate(), k);
        it->second.pop_back();
      } else {
        put(p.block(lam[k], M), k);
      }
    }
  } else {
    // The paper's method: eigenvalues of the dense A_all. The rigid-motion subspace
    // 1_n ⊗ U is invariant (L 1 = 0) and sits in 2×2 Jordan blocks, which a dense solver
    // returns as a cloud of size ~sqrt(eps) around 0; it is taken out first by an exact
    // orthogonal similarity (QR of 1_n ⊗ U), so nothing is identified by being small.
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd A_all =
        Eigen::kroneckerProduct(I, p.A()).eval() -
        Eigen::kroneckerProduct(s.topology.laplacian(), p.M(s.gamma)).eval();
    const Eigen::MatrixXd U = Eigen::kroneckerProduct(Eigen::VectorXd::Ones(n), m.rigid_basis);
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(U);
    Eigen::MatrixXd T = A_all;
    T.applyOnTheLeft(qr.householderQ().adjoint());
    T.applyOnTheRight(qr.householderQ());
    const double scale = std::max(A_all.norm(), std::numeric_limits<double>::min());
    r.deflation_residual = T.bottomLeftCorner(N - R, R).norm() / scale;
    const Eigen::MatrixXd T22 = T.bottomRightCorner(N - R, N - R);
    r.eigenvalues.tail(N - R) =
        p.rates(opt.dense_solver ? opt.dense_solver(T22, false) : dense_eigenvalues(T22, false));
  }
  finish(r, p, opt);
  return r;
}

Eigen::MatrixXd stability_margins(const ScenarioSpec& s,
                                  const Eigen::Ref<const Eigen::VectorXd>& gammas,
                                  const Eigen::Ref<const Eigen::VectorXd>& scales,
                                  const StabilityOptions& opt) {
  if (!gammas.allFinite()) bad("gammas must be finite");
  if (!scales.allFinite() || (scales.size() && !(scales.minCoeff() > 0.0))) {
    bad("weight scales must be finite and > 0");
  }
  const Prepared p = prepare(s, opt);
  Eigen::MatrixXd out(gammas.size(), scales.size());
  for (Eigen::Index i = 0; i < gammas.size(); ++i) {
    for (Eigen::Index j = 0; j < scales.size(); ++j)
      out(i, j) = sweep_point(p, gammas[i], scales[j]).margin;
  }
  return out;
}

std::optional<double> critical_gamma(const ScenarioSpec& s, double low, double high,
                                     const CriticalGammaOptions& opt) {
  if (!std::isfinite(low) || !std::isfinite(high) || !(low < high)) {
    bad("critical_gamma: need finite low < high, got low = " + num(low) + ", high = " + num(high));
  }
  if (opt.samples < 2) bad("critical_gamma: samples must be >= 2");
  if (!(opt.xtol > 0.0)) bad("critical_gamma: xtol must be > 0");
  const Prepared p = prepare(s, opt.stability);
  if (p.roots.empty()) return std::nullopt;
  auto stable_at = [&](double g) {
    return verdict(p, sweep_point(p, g, 1.0), opt.stability.tolerance);
  };
  double prev = low;
  for (int k = 0; k < opt.samples; ++k) {
    const double g = k + 1 == opt.samples ? high : low + (high - low) * k / (opt.samples - 1);
    if (stable_at(g)) {
      if (k == 0) return g;
      double lo = prev, hi = g;  // unstable at lo, stable at hi
      const double tol = opt.xtol * std::max(1.0, high - low);
      while (hi - lo > tol) {
        const double mid = 0.5 * (lo + hi);
        (stable_at(mid) ? hi : lo) = mid;
      }
      return hi;
    }
    prev = g;
  }
  return std::nullopt;
}

double consensus_condition(const Topology& g, const DenseEigenvalues& solver) {
  const LaplacianSpectrum lap = laplacian_spectrum(g, solver);
  if (lap.zero_count != 1) return std::numeric_limits<double>::infinity();
  double bound = 0.0;
  for (Eigen::Index k = 1; k < lap.eigenvalues.size(); ++k) {
    const Complex l = lap.eigenvalues[k];
    bound = std::max(bound, l.imag() * l.imag() / (l.real() * std::norm(l)));
  }
  return bound;
}

}  // namespace uavform
