// The model behind the formation's stability analysis (paper §3.3, Eq. (26); docs/stability.md;
// errata E1, E5): the per-UAV linearization of the closed loop, its sampled (zero-order
// hold) form and the formation matrix A_all = I_n ⊗ A − L ⊗ M. Derivation:
// docs/stability.md.
#include <Eigen/Dense>
#include <cmath>
#include <string>
#include <unsupported/Eigen/KroneckerProduct>
#include <unsupported/Eigen/MatrixFunctions>

#include "network.hpp"
#include "spec_checks.hpp"
#include "stability_internal.hpp"
#include "uavform/stability.hpp"

namespace uavform {

using namespace stability_internal;

namespace {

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
  if (s.leader.enabled && !s.leader.trajectory.empty()) {
    bad("guidance.leader.trajectory is not supported: the analysis linearizes about straight "
        "flight; a planned path's turns and climbs need a simulation (docs/missions.md)");
  }
  if (s.leader.enabled && s.frame == FormationFrame::kLeader) {
    bad("formation.frame = 'leader' is not supported: use formation.frame = 'ground' (the "
        "same slots on a straight path)");
  }
  // The loop analysed is the simulator's on the ideal network (every message at once, never
  // lost) with no event: the radio and the events change it, in time or at random.
  const auto refuse = [](const std::string& path, const std::string& value) {
    spec_checks::bad(path, value +
                               " is not supported by the analysis, which covers the ideal "
                               "network (every message at once, never lost) and one fixed "
                               "loop; the radio's and the events' effect needs a simulation "
                               "(docs/network.md)");
  };
  if (const auto r = loop::non_ideal_radio(s.comm, s.dt)) refuse(r->path, r->value);
  if (!s.events.empty()) refuse("events", "an event list");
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

}  // namespace uavform
