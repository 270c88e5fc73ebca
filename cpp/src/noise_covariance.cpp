// Steady-state slot-error covariance of the sampled, linearized formation loop (SPEC §11).
// The model and the reduction by the rigid motion are described in noise_covariance.hpp.
#include "uavform/noise_covariance.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <unsupported/Eigen/KroneckerProduct>

#include "uavform/stability.hpp"

namespace uavform {
namespace {

// Noise input of one UAV's sampled loop: columns [ñ_p (3), ñ_v (3)].
struct NoiseInputs {
  Eigen::MatrixXd local;    // nx × 6, enters UAV i's own states (E_loc)
  Eigen::MatrixXd coupled;  // nx × 6, enters through Σ_j a_ij (· _i − · _j) (E_cpl)
};

NoiseInputs noise_inputs(const UavLinearization& m, const SampledLinearization& d,
                         const ScenarioSpec& s) {
  const Eigen::Index nx = m.states();
  NoiseInputs e{Eigen::MatrixXd::Zero(nx, 6), Eigen::MatrixXd::Zero(nx, 6)};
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
  } else {
    // The guidance uses the measured positions and velocities (Eq. (29)).
    e.coupled.leftCols(3) = d.B_a;
    e.coupled.rightCols(3) = s.gamma * d.B_a;
  }
  return e;
}

}  // namespace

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
  const Eigen::Index nx = m.states();
  const Eigen::Index N = n * nx;
  const Eigen::MatrixXd I_n = Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd L = s.topology.laplacian();
  const Eigen::MatrixXd Phi =
      Eigen::kroneckerProduct(I_n, d.F).eval() - Eigen::kroneckerProduct(L, d.M(s.gamma)).eval();
  const Eigen::MatrixXd Gam =
      Eigen::kroneckerProduct(I_n, e.local).eval() - Eigen::kroneckerProduct(L, e.coupled).eval();
  Eigen::VectorXd wvar(6);
  const double sp = s.noise.position_std, sv = s.noise.velocity_std;
  wvar << sp * sp, sp * sp, sp * sp, sv * sv, sv * sv, sv * sv;
  // Γ W Γᵀ with W = I_n ⊗ diag(wvar).
  const Eigen::MatrixXd GamW = Gam * wvar.replicate(n, 1).cwiseSqrt().asDiagonal();

  // Orthonormal basis Z of the complement of the rigid motion 1_n ⊗ U.
  const Eigen::MatrixXd U = Eigen::kroneckerProduct(Eigen::VectorXd::Ones(n), m.rigid_basis);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(U);
  const Eigen::MatrixXd Q = qr.householderQ();
  const Eigen::MatrixXd Z = Q.rightCols(N - kRigidMotionCount);

  const Eigen::MatrixXd A0 = Z.transpose() * Phi * Z;
  const Eigen::MatrixXd G0 = Z.transpose() * GamW;
  const Eigen::MatrixXd Q0 = G0 * G0.transpose();

  // Smith's doubling: P_{k+1} = P_k + A_k P_k A_kᵀ, A_{k+1} = A_k², so that
  // P_k = Σ_{j < 2^k} Φ̄^j Q̄ Φ̄^jᵀ. Once ‖Φ̄^(2^k)‖ is at rounding level the tail,
  // Φ̄^(2^k) P∞ Φ̄^(2^k)ᵀ, is below rounding relative to P∞.
  NoiseCovariance out;
  out.course = opt.course;
  out.spectral_radius = std::exp(st.max_real_part * s.dt);
  out.states = static_cast<int>(A0.rows());
  Eigen::MatrixXd P = Q0, A = A0, AP(A0.rows(), A0.cols());
  const bool zero_noise = Q0.squaredNorm() == 0.0;
  int k = 0;
  while (!zero_noise && A.norm() > 1e-15) {
    if (k == opt.max_iterations) {
      throw NotStableError("noise covariance: the doubling iteration did not converge in " +
                           std::to_string(opt.max_iterations) +
                           " squarings (spectral radius of the sampled loop " +
                           std::to_string(out.spectral_radius) + ")");
    }
    AP.noalias() = A * P;
    P.noalias() += AP * A.transpose();
    A = (A * A).eval();
    ++k;
  }
  P = (0.5 * (P + P.transpose())).eval();
  out.iterations = k;
  const Eigen::MatrixXd R = P - A0 * P * A0.transpose() - Q0;
  out.residual = R.norm() / std::max(P.norm(), std::numeric_limits<double>::min());

  // Slot errors y = ((I − 11ᵀ/n) ⊗ C_p) x = C_y Z z.
  const Eigen::MatrixXd center =
      I_n - Eigen::MatrixXd::Constant(n, n, 1.0 / static_cast<double>(n));
  const Eigen::MatrixXd CyZ = Eigen::kroneckerProduct(center, m.C_p).eval() * Z;
  out.slot = CyZ * P * CyZ.transpose();
  out.slot = (0.5 * (out.slot + out.slot.transpose())).eval();
  return out;
}

}  // namespace uavform
