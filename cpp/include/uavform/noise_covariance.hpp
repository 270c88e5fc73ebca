// Steady-state covariance of the slot errors under measurement noise: the analytic
// counterpart of a Monte Carlo noise study (docs/synchronization.md, "Noise propagation").
//
// The loop the simulator runs, linearized and sampled at dt (sample_uav in stability.hpp),
// with the measurement noise w_i = [ñ_p (3), ñ_v (3)] of UAV i held over each step:
//   x⁺ = Φ x + Γ w,  Φ = I_n ⊗ F − L ⊗ M^d(γ),  Γ = I_n ⊗ E_loc − L ⊗ E_cpl,
// E_cpl the noise entering through the neighbour differences (guidance, Eq. (2), and the
// sync error, Eq. (30)) and E_loc the noise entering UAV i's own estimator (the innovation
// ρ*_i − ξ_i and the measured velocity; the `estimator` of docs/synchronization.md).
// W = blockdiag(σ_p² I₃, σ_v² I₃) per UAV. A Gauss–Markov or common-mode position error
// (docs/sensors.md) is appended as shaping state: e_i⁺ = φ e_i + σ √(1 − φ²) ξ_i per UAV and
// one e_common for the formation, UAV i's position noise √(1 − c) e_i + √c e_common.
// The formation's rigid motion (common translation and common velocity change, 6
// directions) is invariant under Φ and random-walks under noise, but the slot errors
// y_i = Δρ_i − mean_j Δρ_j do not see it: on the quotient by the rigid subspace (an
// orthonormal basis Z of its orthogonal complement, Φ̄ = Zᵀ Φ Z) the Stein equation
//   P̄ = Φ̄ P̄ Φ̄ᵀ + Zᵀ Γ W Γᵀ Z
// has a unique solution when the formation is (sampled-)stable, and the slot-error
// covariance is C_y Z P̄ Zᵀ C_yᵀ. Derivation and the Monte Carlo check:
// docs/synchronization.md and docs/paper_reproduction.md.
#pragma once

#include <Eigen/Core>
#include <stdexcept>
#include <string>

#include "uavform/simulation.hpp"

namespace uavform {

// The formation has no steady state to compute a covariance of: the sampled closed loop
// is not stable (or only marginally), or the graph has no directed spanning tree.
class NotStableError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// kDense: the Stein equation of the whole formation on the quotient by the rigid motion,
// O((n·nx)³), any graph. kDecomposed: undirected weights only (L = Lᵀ = V Λ Vᵀ, V
// orthogonal): the modal coordinates (Vᵀ ⊗ I) x decouple the dynamics *and* the noise
// (W = I ⊗ W₀ is invariant under an orthogonal change of UAV coordinates), so each
// non-zero Laplacian eigenvalue λ_k has its own Stein equation of size nx,
//   P_k = (F − λ_k M) P_k (F − λ_k M)ᵀ + (E_loc − λ_k E_cpl) W₀ (E_loc − λ_k E_cpl)ᵀ,
// and Cov(y_i, y_j) = Σ_{k≠0} V_ik V_jk C_p P_k C_pᵀ; O(n³ + n·nx³), thousands of UAVs.
// A shaped position error adds three states per mode (the common part is in the λ = 0 mode).
// kAuto: kDecomposed when the weights are symmetric and there is no virtual leader, else
// kDense. A leader pins the rigid motion: the dense equation is then solved on the whole
// state, with its term −b_i M_leader x_i and its noise input.
enum class NoiseCovarianceMethod { kAuto, kDense, kDecomposed };

struct NoiseCovarianceOptions {
  double course = 0.0;       // course of the equilibrium [rad] (consensus_state() predicts it)
  int max_iterations = 100;  // squarings of the doubling iteration (each doubles the horizon)
  NoiseCovarianceMethod method = NoiseCovarianceMethod::kAuto;
  bool joint = true;  // also the 3n × 3n joint covariance (decomposed: O(n³) more work)
};

struct NoiseCovariance {
  // Per-UAV covariance of the slot errors [m²]: 3 × 3n, UAV i's 3 × 3 block in columns
  // 3i … 3i + 2 (x, y, z). Zero when there is no noise.
  Eigen::MatrixXd uav;
  // Joint covariance, 3n × 3n, UAV-major, with `uav`'s blocks on its diagonal (empty
  // unless NoiseCovarianceOptions::joint).
  Eigen::MatrixXd slot;
  double course = 0.0;           // the equilibrium course used [rad]
  double spectral_radius = 0.0;  // of the reduced sampled map Φ̄ (< 1)
  int iterations = 0;            // doubling steps taken
  // ‖P̄ − Φ̄ P̄ Φ̄ᵀ − Q̄‖_F / max(‖P̄‖_F, tiny): how well the Stein equation is satisfied.
  double residual = 0.0;
  // dense: dimension of the reduced state (n · nx − 6, + 3n (+ 3) shaping states);
  // decomposed: nx (+ 3)
  int states = 0;
  NoiseCovarianceMethod method = NoiseCovarianceMethod::kDense;  // the method used
};

// The (V, γ, χ) the formation is predicted to agree on by the linear analysis: the
// initial states weighted by the left null vector w of the Laplacian (wᵀL = 0, Σw = 1),
// which is conserved by the linearized loop (Σ_i w_i a_i = 0). Courses are averaged as
// deviations from the first UAV's course, wrapped to (−π, π]. Throws std::invalid_argument
// when the graph has no directed spanning tree (the consensus then depends on more than
// the initial states' weighted mean).
Eigen::Vector3d consensus_state(const ScenarioSpec& s);

// One UAV's share of the sampled noise loop at `course`, as noise_covariance assembles it,
// for loops built from it elsewhere (the packet-loss second moment, docs/design.md):
//   x_i⁺ = F x_i − Σ_j a_ij M (x_i − x_j) − b_i M_leader x_i
//          + local w_i − Σ_j a_ij coupled (w_i − w_j) − b_i leader w_i,
// w_i = [ñ_p (3), ñ_v (3)], the position noise σ_p-white or shaped (e⁺ = φ e + drive ξ, UAV i's
// √(1 − c) e_i + √c e_common; docs/sensors.md), the velocity noise σ_v-white. The same
// scenarios as noise_covariance (std::invalid_argument naming the field otherwise).
struct NoiseLoopParts {
  Eigen::MatrixXd F, M, M_leader;          // nx × nx
  Eigen::MatrixXd local, coupled, leader;  // nx × 6
  Eigen::MatrixXd C_p;                     // 3 × nx, the true position deviation
  Eigen::MatrixXd rigid_basis;             // nx × 6, one UAV's part of the rigid motion
  double position_std = 0.0, velocity_std = 0.0;
  bool shaped = false, common = false;  // a Gauss–Markov or common position error
  double phi = 0.0, drive = 0.0, indep_weight = 1.0, common_weight = 0.0;
};
NoiseLoopParts noise_loop_parts(const ScenarioSpec& s, double course = 0.0);

// Steady-state slot-error covariance. Throws std::invalid_argument for unsupported
// scenarios (the stability analysis' restrictions: plant linear or point_mass, sync off or
// estimator, ground-frame offsets; a virtual leader with the dense method only), and
// NotStableError when the sampled loop has no steady state. nx = 22 (linear plant), 6 (point mass),
// +6 with the estimator; dense: n = 5 takes under 0.02 s, n = 30 a few seconds
// (bench/bench_noise_covariance.py).
NoiseCovariance noise_covariance(const ScenarioSpec& s, const NoiseCovarianceOptions& opt = {});

}  // namespace uavform
