// Steady-state slot-error covariance of the sampled, linearized formation loop
// (docs/synchronization.md, "Noise propagation").
// The model and the reduction by the rigid motion are described in noise_covariance.hpp.
#include "uavform/noise_covariance.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <unsupported/Eigen/KroneckerProduct>

#include "air.hpp"
#include "position_error.hpp"
#include "spec_checks.hpp"
#include "uavform/stability.hpp"

namespace uavform {
namespace {

// Noise input of one UAV's sampled loop: columns [ñ_p (3), ñ_v (3)].
struct NoiseInputs {
  Eigen::MatrixXd local;    // nx × 6, enters UAV i's own states (E_loc)
  Eigen::MatrixXd coupled;  // nx × 6, enters through Σ_j a_ij (· _i − · _j) (E_cpl)
  Eigen::MatrixXd leader;   // nx × 6, enters through a virtual leader's term b_i (· _i) (E_ldr)
};

NoiseInputs noise_inputs(const UavLinearization& m, const SampledLinearization& d,
                         const ScenarioSpec& s) {
  const Eigen::Index nx = m.states();
  NoiseInputs e{Eigen::MatrixXd::Zero(nx, 6), Eigen::MatrixXd::Zero(nx, 6),
                Eigen::MatrixXd::Zero(nx, 6)};
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  if (s.sync.mode == SyncMode::kEstimator) {
    // ξ⁺ = ξ + dt (v* + K3 e* + K4 ∫e*), ∫e*⁺ = ∫e* + dt e*, e* = (ρ* − ξ) + d e: the
    // position noise enters through the innovation, the velocity noise through v*. The
    // guidance and the sync error use the estimates ξ, so the position noise reaches the
    // neighbours only through them; the velocity noise also enters the differences of
    // the guidance (γ) and of the sync error (c, Eq. (30)).
    const Eigen::Index xi = nx - 6, wi = nx - 3;
    const double dt = d.dt;
    e.local.block(xi, 0, 3, 3) = dt * s.sync.K3 * I;
    e.local.block(wi, 0, 3, 3) = dt * I;
    e.local.block(xi, 3, 3, 3) = dt * I;
    e.coupled.rightCols(3) = s.gamma * d.B_a + m.c * d.B_e;
    // The leader's term is in the guidance only, on ξ and the measured velocity.
    e.leader.rightCols(3) = s.gamma * d.B_a;
  } else {
    // The guidance uses the measured positions and velocities (Eq. (29)).
    e.coupled.leftCols(3) = d.B_a;
    e.coupled.rightCols(3) = s.gamma * d.B_a;
    e.leader = e.coupled;
  }
  return e;
}

// The scenarios the analysed loop covers (validates what noise_covariance and
// noise_loop_parts share).
void check_supported(const ScenarioSpec& s) {
  // The covariance propagates the measurement noise only (docs/synchronization.md, "Noise
  // propagation"). A steady wind moves the formation without changing its errors (kinematic
  // conversion) and a gust passes; turbulence and the wind estimate's low-pass of the
  // velocity noise (the integrated conversion in moving air) are other inputs.
  if (s.turbulence.model == TurbulenceModel::kDryden) {
    spec_checks::bad("turbulence.model",
                     "'dryden' is not supported by the noise covariance, which propagates the "
                     "measurement noise only: the turbulence's share of the error needs a "
                     "Monte Carlo study");
  }
  if (air::moving(s) && s.conversion == Conversion::kIntegrated && s.noise.velocity_std > 0.0) {
    spec_checks::bad("guidance.conversion",
                     "'integrated' with velocity noise in moving air is not supported by the "
                     "noise covariance: the wind estimate's low-pass of the velocity noise is "
                     "not in the analysed loop; use guidance.conversion = 'kinematic'");
  }
}

// Smith's doubling for P = A P Aᵀ + Q: P_{k+1} = P_k + A_k P_k A_kᵀ, A_{k+1} = A_k², so
// that P_k = Σ_{j < 2^k} A^j Q A^jᵀ. Once ‖A^(2^k)‖ is at rounding level the tail,
// A^(2^k) P∞ A^(2^k)ᵀ, is below rounding relative to P∞. Returns the squarings taken.
int stein_doubling(const Eigen::MatrixXd& A0, const Eigen::MatrixXd& Q, int max_iterations,
                   Eigen::MatrixXd& P) {
  P = Q;
  if (Q.squaredNorm() == 0.0) return 0;
  Eigen::MatrixXd A = A0, AP(A0.rows(), A0.cols());
  int k = 0;
  while (A.norm() > 1e-15) {
    if (k == max_iterations) {
      throw NotStableError("noise covariance: the doubling iteration did not converge in " +
                           std::to_string(max_iterations) + " squarings");
    }
    AP.noalias() = A * P;
    P.noalias() += AP * A.transpose();
    A = (A * A).eval();
    ++k;
  }
  P = (0.5 * (P + P.transpose())).eval();
  return k;
}

double stein_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q,
                      const Eigen::MatrixXd& P) {
  return (P - A * P * A.transpose() - Q).norm() /
         std::max(P.norm(), std::numeric_limits<double>::min());
}

// The position error's shaping state appended to a loop x⁺ = A x + G_p e + (velocity noise,
// covariance Qv): [x; e]⁺ = [A, G_p; 0, φ I] [x; e] + [n; σ √(1 − φ²) ξ] (docs/sensors.md),
// the weights √(1 − c), √c already in G_p. White noise is φ = 0: e_k = σ ξ_k is then the
// same held white noise, one step later, and the steady state is the same.
void append_shaping(const loop::PositionErrorModel& pe, const Eigen::MatrixXd& Gp,
                    const Eigen::MatrixXd& Qv, Eigen::MatrixXd& A, Eigen::MatrixXd& Q) {
  const Eigen::Index r = A.rows(), q = Gp.cols();
  Eigen::MatrixXd Aa = Eigen::MatrixXd::Zero(r + q, r + q);
  Aa.topLeftCorner(r, r) = A;
  Aa.topRightCorner(r, q) = Gp;
  Aa.bottomRightCorner(q, q).diagonal().setConstant(pe.phi);
  Q = Eigen::MatrixXd::Zero(r + q, r + q);
  Q.topLeftCorner(r, r) = Qv;
  Q.bottomRightCorner(q, q).diagonal().setConstant(pe.drive * pe.drive);
  A = std::move(Aa);
}

// Modal solution for symmetric weights (NoiseCovarianceMethod::kDecomposed).
void decomposed(const ScenarioSpec& s, const UavLinearization& m, const SampledLinearization& d,
                const NoiseInputs& e, const Eigen::Matrix<double, 6, 6>& W0,
                const loop::PositionErrorModel& pe, int max_iterations, bool joint,
                NoiseCovariance& out) {
  const int n = s.topology.n();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(s.topology.laplacian());
  if (es.info() != Eigen::Success) throw std::runtime_error("noise covariance: eigensolver failed");
  // With a spanning tree (checked) the undirected graph is connected: one zero eigenvalue,
  // the smallest, with eigenvector 1/√n; the others' eigenvectors are orthogonal to 1, so
  // (I − 11ᵀ/n) V drops exactly that column. The projection is applied anyway to remove
  // rounding-level components along 1.
  Eigen::MatrixXd V = es.eigenvectors();
  V.rowwise() -= V.colwise().mean();
  const Eigen::MatrixXd M = d.M(s.gamma);
  // S_k = C_p P_k C_pᵀ (3 × 3) per mode, stored as 9 columns (row-major pairs a, b).
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(n, 9);
  Eigen::MatrixXd P;
  for (int k = 1; k < n; ++k) {
    const double lam = es.eigenvalues()[k];
    Eigen::MatrixXd A = d.F - lam * M;
    const Eigen::MatrixXd G = e.local - lam * e.coupled;
    Eigen::MatrixXd Q;
    if (pe.active) {
      // Mode k's share of the independent parts (an orthogonal mix of independent, alike
      // processes, so again one); the common part lives in the λ = 0 mode only.
      const Eigen::MatrixXd Gv = G.rightCols(3);
      append_shaping(pe, pe.indep_weight * G.leftCols(3), W0(3, 3) * Gv * Gv.transpose(), A, Q);
    } else {
      Q = G * W0 * G.transpose();
    }
    out.iterations = std::max(out.iterations, stein_doubling(A, Q, max_iterations, P));
    out.residual = std::max(out.residual, stein_residual(A, Q, P));
    const Eigen::Matrix3d Sk = m.C_p * P.topLeftCorner(m.states(), m.states()) * m.C_p.transpose();
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) S(k, 3 * a + b) = Sk(a, b);
    }
  }
  // UAV i's block: Σ_k V_ik² S_k.
  const Eigen::MatrixXd B = V.cwiseAbs2() * S;  // n × 9
  out.uav.resize(3, 3 * static_cast<Eigen::Index>(n));
  for (int i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) out.uav(a, 3 * i + b) = 0.5 * (B(i, 3 * a + b) + B(i, 3 * b + a));
    }
  }
  if (joint) {
    out.slot.resize(3 * static_cast<Eigen::Index>(n), 3 * static_cast<Eigen::Index>(n));
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) {
        const Eigen::MatrixXd J = V * S.col(3 * a + b).asDiagonal() * V.transpose();
        for (int i = 0; i < n; ++i) {
          for (int j = 0; j < n; ++j) out.slot(3 * i + a, 3 * j + b) = J(i, j);
        }
      }
    }
    out.slot = (0.5 * (out.slot + out.slot.transpose())).eval();
  }
  out.states = static_cast<int>(m.states()) + (pe.active ? 3 : 0);
}

}  // namespace

NoiseLoopParts noise_loop_parts(const ScenarioSpec& s, double course) {
  if (!std::isfinite(course)) throw std::invalid_argument("course must be finite");
  validate(s);
  check_supported(s);
  const UavLinearization m = linearize_uav(s, course);
  const SampledLinearization d = sample_uav(m, s);
  NoiseInputs e = noise_inputs(m, d, s);
  NoiseLoopParts p;
  p.F = d.F;
  p.M = d.M(s.gamma);
  p.M_leader = d.B_a * (m.C_g + s.gamma * m.C_v);
  p.local = std::move(e.local);
  p.coupled = std::move(e.coupled);
  p.leader = std::move(e.leader);
  p.C_p = m.C_p;
  p.rigid_basis = m.rigid_basis;
  p.position_std = s.noise.position_std;
  p.velocity_std = s.noise.velocity_std;
  const loop::PositionErrorModel pe = loop::PositionErrorModel::make(s.noise, s.dt);
  p.shaped = pe.active;
  p.common = pe.common;
  p.phi = pe.phi;
  p.drive = pe.drive;
  p.indep_weight = pe.indep_weight;
  p.common_weight = pe.common_weight;
  return p;
}

Eigen::Vector3d consensus_state(const ScenarioSpec& s) {
  const Topology& g = s.topology;
  const int n = g.n();
  if (n < 1 || static_cast<int>(s.uavs.size()) != n) {
    throw std::invalid_argument("uavs: one initial state per UAV of the topology is needed");
  }
  if (!g.has_spanning_tree()) {
    throw std::invalid_argument(
        "topology: the graph has no directed spanning tree, so the formation does not reach a "
        "consensus fixed by its initial states");
  }
  // w: wᵀ L = 0, Σ w = 1 (unique with a spanning tree), as the least-squares solution of
  // the consistent system [Lᵀ; 1ᵀ] w = [0; 1].
  Eigen::MatrixXd Mt(n + 1, n);
  Mt.topRows(n) = g.laplacian().transpose();
  Mt.row(n).setOnes();
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n + 1);
  rhs[n] = 1.0;
  const Eigen::VectorXd w = Mt.colPivHouseholderQr().solve(rhs);
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  const double chi0 = s.uavs[0].course;
  for (int i = 0; i < n; ++i) {
    const UavInit& u = s.uavs[static_cast<std::size_t>(i)];
    r[0] += w[i] * u.airspeed;
    r[1] += w[i] * u.flight_path_angle;
    r[2] += w[i] * std::remainder(u.course - chi0, 2.0 * std::numbers::pi);
  }
  r[2] += chi0;
  return r;
}

NoiseCovariance noise_covariance(const ScenarioSpec& s, const NoiseCovarianceOptions& opt) {
  if (!std::isfinite(opt.course)) throw std::invalid_argument("course must be finite");
  if (opt.max_iterations < 1) throw std::invalid_argument("max_iterations must be >= 1");
  check_supported(s);
  // The verdict of the loop the simulator runs (validates the scenario and names the
  // field of an unsupported one).
  StabilityOptions so;
  so.course = opt.course;
  so.sampled = true;
  const StabilityResult st = analyze_stability(s, StabilityMethod::kDecomposed, so);
  if (!st.stable) {
    throw NotStableError("no steady-state covariance: " + st.reason);
  }
  const UavLinearization m = linearize_uav(s, opt.course);
  const SampledLinearization d = sample_uav(m, s);
  const NoiseInputs e = noise_inputs(m, d, s);

  const int n = s.topology.n();
  const double sp = s.noise.position_std, sv = s.noise.velocity_std;
  Eigen::Matrix<double, 6, 1> wvar;
  wvar << sp * sp, sp * sp, sp * sp, sv * sv, sv * sv, sv * sv;
  const Eigen::Matrix<double, 6, 6> W0 = wvar.asDiagonal();
  const loop::PositionErrorModel pe = loop::PositionErrorModel::make(s.noise, s.dt);

  NoiseCovariance out;
  out.course = opt.course;
  out.spectral_radius = std::exp(st.max_real_part * s.dt);
  const Eigen::MatrixXd L = s.topology.laplacian();
  const bool symmetric = L == L.transpose();
  NoiseCovarianceMethod method = opt.method;
  const bool leader = s.leader.enabled;
  if (method == NoiseCovarianceMethod::kAuto) {
    method =
        symmetric && !leader ? NoiseCovarianceMethod::kDecomposed : NoiseCovarianceMethod::kDense;
  }
  out.method = method;
  if (method == NoiseCovarianceMethod::kDecomposed) {
    if (leader) {
      throw std::invalid_argument(
          "method = decomposed does not cover a virtual leader (its pinning gains do not "
          "commute with the Laplacian in general); use dense");
    }
    if (!symmetric) {
      throw std::invalid_argument(
          "method = decomposed needs symmetric weights (a_ij = a_ji): with a directed graph the "
          "modal coordinates are not orthogonal and the noise does not decouple; use dense");
    }
    decomposed(s, m, d, e, W0, pe, opt.max_iterations, opt.joint, out);
    return out;
  }

  const Eigen::Index nx = m.states();
  const Eigen::Index N = n * nx;
  const Eigen::MatrixXd I_n = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd Phi =
      Eigen::kroneckerProduct(I_n, d.F).eval() - Eigen::kroneckerProduct(L, d.M(s.gamma)).eval();
  Eigen::MatrixXd Gam =
      Eigen::kroneckerProduct(I_n, e.local).eval() - Eigen::kroneckerProduct(L, e.coupled).eval();
  Eigen::MatrixXd Z;
  if (leader) {
    // The leader's term −b_i [(p_i − ρ_L) + γ (v_i − v_L)] on UAV i's own (measured) state
    // pins the rigid motion: nothing to quotient (docs/stability.md, "A virtual leader").
    const Eigen::MatrixXd Bd =
        Eigen::Map<const Eigen::VectorXd>(s.leader.weights.data(), n).asDiagonal().toDenseMatrix();
    Phi -= Eigen::kroneckerProduct(Bd, d.B_a * (m.C_g + s.gamma * m.C_v)).eval();
    Gam -= Eigen::kroneckerProduct(Bd, e.leader).eval();
    Z = Eigen::MatrixXd::Identity(N, N);
  } else {
    // Orthonormal basis Z of the complement of the rigid motion 1_n ⊗ U.
    const Eigen::MatrixXd U = Eigen::kroneckerProduct(Eigen::VectorXd::Ones(n), m.rigid_basis);
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(U);
    const Eigen::MatrixXd Q = qr.householderQ();
    Z = Q.rightCols(N - kRigidMotionCount);
  }
  const Eigen::Index reduced = Z.cols();

  Eigen::MatrixXd A0 = Z.transpose() * Phi * Z;
  Eigen::MatrixXd Q0;
  if (pe.active) {
    // Shaping states [e_indep,1 … e_indep,n, e_common]: UAV i's position-noise columns of Γ
    // take √(1 − c) e_indep,i + √c e_common, the common part entering every UAV alike.
    const Eigen::Index q = 3 * n + (pe.common ? 3 : 0);
    Eigen::MatrixXd Gp = Eigen::MatrixXd::Zero(N, q), Gv(N, 3 * n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto pos = Gam.middleCols(6 * i, 3);
      Gp.middleCols(3 * i, 3) = pe.indep_weight * pos;
      if (pe.common) Gp.rightCols(3) += pe.common_weight * pos;
      Gv.middleCols(3 * i, 3) = sv * Gam.middleCols(6 * i + 3, 3);
    }
    const Eigen::MatrixXd ZGv = Z.transpose() * Gv;
    append_shaping(pe, Z.transpose() * Gp, ZGv * ZGv.transpose(), A0, Q0);
  } else {
    // Γ W Γᵀ with W = I_n ⊗ W₀ (diagonal).
    const Eigen::MatrixXd GamW = Gam * wvar.replicate(n, 1).cwiseSqrt().asDiagonal();
    const Eigen::MatrixXd G0 = Z.transpose() * GamW;
    Q0 = G0 * G0.transpose();
  }
  Eigen::MatrixXd P;
  out.iterations = stein_doubling(A0, Q0, opt.max_iterations, P);
  out.residual = stein_residual(A0, Q0, P);
  out.states = static_cast<int>(A0.rows());
  if (pe.active) P = P.topLeftCorner(reduced, reduced).eval();

  // Slot errors y = ((I − 11ᵀ/n) ⊗ C_p) x = C_y Z z.
  const Eigen::MatrixXd center =
      I_n - Eigen::MatrixXd::Constant(n, n, 1.0 / static_cast<double>(n));
  const Eigen::MatrixXd CyZ = Eigen::kroneckerProduct(center, m.C_p).eval() * Z;
  Eigen::MatrixXd Y = CyZ * P * CyZ.transpose();
  Y = (0.5 * (Y + Y.transpose())).eval();
  out.uav.resize(3, 3 * static_cast<Eigen::Index>(n));
  for (Eigen::Index i = 0; i < n; ++i) out.uav.middleCols(3 * i, 3) = Y.block(3 * i, 3 * i, 3, 3);
  if (opt.joint) out.slot = std::move(Y);
  return out;
}

}  // namespace uavform
