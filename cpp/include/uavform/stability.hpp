// Stability of the whole formation: the paper's §3.3, Eq. (26), replaced by docs/stability.md (the
// printed construction, Eqs. (20)–(22), is garbled: erratum E5).
//
// One UAV's closed loop (plant, servo integrators, reference integrators, position
// kinematics, sync estimator) is linearized about straight flight at the trim speed:
//   x_i' = A x_i + B_a a_i + B_e e_i,
//   a_i = −Σ_j a_ij (C_g + γ C_v)(x_i − x_j)   (guidance, Eq. (2) with +γ, E1),
//   e_i = −Σ_j a_ij (C_g + c C_v)(x_i − x_j)   (sync error, Eq. (30), estimator only),
// so that the formation matrix is A_all = I_n ⊗ A − L ⊗ M, M = B_a (C_g + γ C_v) +
// B_e (C_g + c C_v), with L the in-degree Laplacian. Its spectrum is the union over the
// Laplacian eigenvalues λ_k of spec(A − λ_k M) (Fax & Murray, "Information flow and
// cooperative control of vehicle formations", IEEE TAC 49(9), 2004). The analysis is the
// continuous-time linearization; the simulator samples it with a zero-order hold at dt.
// Derivation and state ordering: docs/stability.md.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "uavform/simulation.hpp"
#include "uavform/topology.hpp"

namespace uavform {

// Number of rigid-motion eigenvalues: per axis one position integrator and one reference
// integrator (a uniform change of the commanded velocity), both at 0 in a 2×2 Jordan block.
inline constexpr int kRigidMotionCount = 6;

// One UAV's linearized closed loop. State ordering (docs/stability.md):
//   linear plant: [ΔV, Δα, Δθ, q, Δδt, Δδe | β, φ, Δψ, p, r, Δδa, Δδr | z_V, z_θ, z_ψ |
//                  reference states | Δρ (3)] (22), reference states = [ΔV_ref, Δγ_ref,
//                  Δχ_ref] (`kinematic`) or Δv_d (3) (`integrated`);
//   point mass:   [Δρ (3) | Δv (3)] (6);
//   estimator sync appends [Δξ (3) | ∫e* (3)].
// Positions are deviations from the straight-line motion ρ_i = s_i + ρ0 + v* t.
struct UavLinearization {
  SimPlant plant = SimPlant::kLinear;
  Conversion conversion = Conversion::kKinematic;
  SyncMode sync = SyncMode::kOff;
  double course = 0.0;  // course of the equilibrium [rad]; the spectrum does not depend on it
  double gamma = 0.0;   // the scenario's γ (M(γ) below takes any other)
  double c = 0.0;       // Eq. (30) velocity weight (estimator sync)
  Eigen::MatrixXd A;    // nx × nx, no coupling
  Eigen::MatrixXd B_a;  // nx × 3, guidance acceleration input
  Eigen::MatrixXd B_e;  // nx × 3, sync-error input (zero without the estimator)
  Eigen::MatrixXd C_p;  // 3 × nx, true position deviation
  Eigen::MatrixXd C_g;  // 3 × nx, position the guidance uses (Δρ, or Δξ with the estimator)
  Eigen::MatrixXd C_v;  // 3 × nx, ground-velocity deviation
  Eigen::MatrixXd M0;   // M(γ) = M0 + γ M1
  Eigen::MatrixXd M1;
  // H^a of Eq. (24): Jacobian of acceleration_to_rates at the trim velocity (rows V̇, γ̇,
  // χ̇); G = ∂v/∂(V, γ, χ) at the trim, G = H^{-1}. Identity for the point mass.
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d G = Eigen::Matrix3d::Identity();
  // Columns 0–2: unit translation (Δρ = Δξ = e_a); columns 3–5: unit change of the
  // reference state a with the servo at its steady state. A maps the span into itself
  // (A U = U N, N nilpotent), and so does every block A − λM with λ = 0.
  Eigen::MatrixXd rigid_basis;
  // Linear plant: the servo's actuator-command deviations (δt, δe, δa, δr) as a map of the
  // state (4 × nx), u = K_u x; empty for the point mass.
  Eigen::MatrixXd K_u;
  std::vector<std::string> state_names;
  int position_offset = 0;   // index of Δρ_x
  int reference_offset = 0;  // index of the first reference state (Δv for the point mass)

  [[nodiscard]] int states() const { return static_cast<int>(A.rows()); }
  [[nodiscard]] Eigen::MatrixXd M(double gamma_) const { return M0 + gamma_ * M1; }
};

// Validates the scenario for the analysis (plants linear / point_mass; sync off /
// estimator; ground-frame offsets; a leader on a straight path; trim speed inside the speed
// band) and
// linearizes one UAV. Throws std::invalid_argument naming the field.
UavLinearization linearize_uav(const ScenarioSpec& s, double course = 0.0);

// A_all = I_n ⊗ A − L ⊗ M(γ) (dense; the paper's Eq. (26) in our notation).
Eigen::MatrixXd formation_matrix(const UavLinearization& m, const Topology& g, double gamma);

// The loop the simulator actually runs, linearized: one control step of dt with the
// command held (exact zero-order hold of the linear plant, `substeps` Simpson steps of the
// position, forward-Euler servo, reference and estimator integrators; the point mass is
// exact under the hold): x_{k+1} = F x_k + B_a^d a_k + B_e^d e_k, so the formation map is
// I_n ⊗ F − L ⊗ M^d(γ) and decomposes like the continuous one. Its eigenvalues z relate
// to rates by s = log(z)/dt; as dt → 0 they tend to the continuous spectrum (O(dt)).
struct SampledLinearization {
  double dt = 0.0;
  Eigen::MatrixXd F;    // nx × nx
  Eigen::MatrixXd B_a;  // nx × 3
  Eigen::MatrixXd B_e;  // nx × 3
  Eigen::MatrixXd M0;   // M^d(γ) = M0 + γ M1
  Eigen::MatrixXd M1;
  [[nodiscard]] Eigen::MatrixXd M(double gamma_) const { return M0 + gamma_ * M1; }
};
SampledLinearization sample_uav(const UavLinearization& m, const ScenarioSpec& s);

// Laplacian eigenvalues, computed per strongly connected component: ordered by
// components in information-flow order, L is block triangular, and its spectrum is the
// union of the diagonal blocks' spectra. A source component (one that hears nobody
// outside it) has L_cc 1 = 0 exactly; that zero is deflated exactly, so the zeros are
// structural, never "small". The others are nonsingular M-matrices (Re λ > 0).
struct LaplacianSpectrum {
  Eigen::VectorXcd eigenvalues;  // exact zeros first (one per source component), then the rest
  int zero_count = 0;
  std::vector<std::vector<int>> source_components;  // UAVs of each source component
  bool symmetric = false;                           // L = Lᵀ (undirected weights)
};
// Eigenvalues of a dense real matrix (`symmetric`: it is, read its lower triangle). The
// large dense problems (the Laplacian's components, the direct method's A_all) go through
// this hook; empty means dense_eigenvalues (Eigen). The Python layer passes LAPACK's
// (numpy), about 6× faster for a nonsymmetric 1000 × 1000 matrix (bench_stability.py).
using DenseEigenvalues = std::function<Eigen::VectorXcd(const Eigen::MatrixXd&, bool symmetric)>;
Eigen::VectorXcd dense_eigenvalues(const Eigen::MatrixXd& a, bool symmetric);

LaplacianSpectrum laplacian_spectrum(const Topology& g, const DenseEigenvalues& solver = {});

enum class StabilityMethod { kDecomposed, kDirect };

struct StabilityOptions {
  double course = 0.0;            // course of the equilibrium [rad]
  bool sampled = false;           // analyse the sampled loop at s.dt (SampledLinearization); the
                                  // eigenvalues are then reported as rates s = log(z)/dt
  double tolerance = 1e-9;        // a real part within ±tolerance·max(1, spectral radius) of 0 is
                                  // "marginal" (not asymptotically stable)
  DenseEigenvalues dense_solver;  // for the large dense problems; empty: Eigen
};

struct StabilityResult {
  StabilityMethod method = StabilityMethod::kDecomposed;
  bool sampled = false;  // eigenvalues are log(z)/dt of the sampled loop
  double dt = 0.0;       // its step (sampled only)
  bool stable = false;
  bool has_spanning_tree = false;
  bool marginal = false;     // the largest real part is zero within the tolerance
  double max_real_part = 0;  // over the eigenvalues outside the rigid-motion set
  double spectral_radius = 0;
  double tolerance = 0;          // absolute tolerance used for `marginal`
  Eigen::VectorXcd eigenvalues;  // all: the rigid-motion ones first
  Eigen::VectorXcd rigid_motion_eigenvalues;
  // Decomposed: index into laplacian_eigenvalues of the block each eigenvalue came from
  // (−1 for the rigid ones); direct: −1 everywhere.
  Eigen::VectorXi laplacian_index;
  Eigen::VectorXcd laplacian_eigenvalues;
  int laplacian_zero_count = 0;
  std::vector<int> spanning_tree_roots;
  std::complex<double> critical_eigenvalue{0.0, 0.0};  // attains max_real_part
  int critical_laplacian_index = -1;                   // its block (decomposed), else −1
  // Direct: ‖(Qᵀ A_all Q)_21‖ / ‖A_all‖ of the rigid-motion deflation (rounding level).
  double deflation_residual = 0;
  int states_per_uav = 0;
  std::string reason;  // one sentence: why it is or is not stable
};

StabilityResult analyze_stability(const ScenarioSpec& s, StabilityMethod method,
                                  const StabilityOptions& opt = {});

// Largest real part outside the rigid-motion set for each (γ, weight scale) pair, the
// weights a_ij multiplied by the scale. The Laplacian eigenvalues scale with the weights,
// so they are computed once. Rows are the gammas, columns the scales. Without a spanning
// tree the extra zero blocks make every entry >= 0.
Eigen::MatrixXd stability_margins(const ScenarioSpec& s,
                                  const Eigen::Ref<const Eigen::VectorXd>& gammas,
                                  const Eigen::Ref<const Eigen::VectorXd>& scales,
                                  const StabilityOptions& opt = {});

struct CriticalGammaOptions {
  int samples = 201;   // scan points over [low, high] before bisection
  double xtol = 1e-6;  // bisection tolerance, relative to max(1, high − low)
  StabilityOptions stability;
};

// Smallest γ in [low, high] for which the formation is stable (nullopt: none found). The
// margin need not be monotone in γ (too much velocity gain reaches the inner loop's
// bandwidth), so the interval is scanned first and the first unstable→stable sign change
// is bisected; a stable window narrower than the scan step can be missed.
std::optional<double> critical_gamma(const ScenarioSpec& s, double low, double high,
                                     const CriticalGammaOptions& opt = {});

// The largest pinning gain b of the virtual leader for which the formation is stable: the
// leader's weights scaled so that the largest is b, scanned over (0, high] and the first
// stable→unstable change bisected (nullopt: stable up to high; 0: unstable at the smallest
// gain scanned, or some UAV hears neither the leader nor anyone who does). The leader's
// velocity gain γ·b reaches the inner loop's bandwidth, which sets the limit of the linear
// plant; the point mass has none (docs/stability.md, "A virtual leader").
std::optional<double> critical_leader_gain(const ScenarioSpec& s, double high,
                                           const CriticalGammaOptions& opt = {});

// Yu, Chen & Cao (2010), "Some necessary and sufficient conditions for second-order
// consensus in multi-agent dynamical systems", Automatica 46(6): double integrators
// ρ'' = a with the guidance law reach consensus iff the graph has a directed spanning tree,
// γ > 0 and γ² > max_k Im(λ_k)² / (Re(λ_k) |λ_k|²) over the non-zero Laplacian
// eigenvalues. Returns that bound (0 when the spectrum is real), +inf without a tree.
double consensus_condition(const Topology& g, const DenseEigenvalues& solver = {});

}  // namespace uavform
