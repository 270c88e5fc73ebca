// Linear-algebra tools for the inner-loop servo design, paper Eqs. (18)–(19)
// (docs/inner_loop.md): the controllability and servo-condition checks that Eq. (18) is
// meant to state (the paper prints rank [[A, 0], [C, 0]]; the condition that makes sense
// is rank [[A, B], [C, 0]] = n + p), robust pole placement for the gains K = [K1 K2] of
// Eq. (19), and LQR as the alternative design.
//
// Methods and references (details next to the code in cpp/src/place.cpp, lqr.cpp and
// controllability.cpp):
//  - controllability: orthogonal staircase reduction, P. Van Dooren, "The generalized
//    eigenstructure problem in linear system theory", IEEE TAC 26(1), 1981;
//  - pole placement: J. Kautsky, N. K. Nichols, P. Van Dooren, "Robust pole assignment in
//    linear state feedback", Int. J. Control 41(5), 1985 (method 0), with the
//    determinant-maximizing complex-pair update of A. L. Tits, Y. Yang, "Globally
//    convergent algorithms for robust pole assignment by state feedback", IEEE TAC 41(10),
//    1996;
//  - LQR: A. J. Laub, "A Schur method for solving algebraic Riccati equations", IEEE TAC
//    24(6), 1979, refined by Newton steps (D. L. Kleinman, IEEE TAC 13(1), 1968) whose
//    Lyapunov equations are solved by R. H. Bartels, G. W. Stewart, "Solution of the
//    matrix equation AX + XB = C", CACM 15(9), 1972.
#pragma once

#include <Eigen/Core>
#include <stdexcept>

namespace uavform {

// A domain failure of the design: an uncontrollable (or unstabilizable) pair, a servo
// condition that fails, a Riccati equation without a stabilizing solution. The message
// names the check and the offending modes.
class ControllabilityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Result of the controllability check of (A, B).
//
// The pair is first normalized to (A / ||A||_F, B / ||B||_F) (a zero matrix is left as
// it is), which changes neither the controllable subspace nor its dimension, and then
// reduced by orthogonal similarity to staircase form. A singular value of a staircase
// block counts as nonzero when it exceeds
//     tolerance = 10 * n * max(n, m) * eps      (eps = 2.2e-16),
// a tolerance relative to the norms of A and B. `rank` is the dimension of the
// controllable subspace, i.e. the rank of [B, AB, ..., A^(n-1) B] computed without
// forming powers of A. `uncontrollable_modes` are the eigenvalues of the uncontrollable
// block of the staircase form (n - rank of them, with multiplicity): exactly the values
// lambda for which the PBH matrix [A - lambda I, B] has rank < n.
struct ControllabilityReport {
  int rank = 0;
  int n = 0;
  double tolerance = 0.0;
  bool controllable = false;
  Eigen::VectorXcd uncontrollable_modes;
};

// Throws std::invalid_argument for empty, non-square or mismatched shapes and
// non-finite entries.
ControllabilityReport controllability_report(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                             const Eigen::Ref<const Eigen::MatrixXd>& B);

// Same verdict as controllability_report(A, B).controllable.
bool is_controllable(const Eigen::Ref<const Eigen::MatrixXd>& A,
                     const Eigen::Ref<const Eigen::MatrixXd>& B);

// Servo (tracking) condition rank [[A, B], [C, 0]] = n + p: no transmission zero at the
// origin, so integral action on the p outputs can be stabilized. A, B and C are each
// normalized by their Frobenius norm (which leaves the rank unchanged) and a singular
// value counts as nonzero above tolerance * sigma_max with
//     tolerance = 10 * max(n + p, n + m) * eps.
// With p > m the condition cannot hold and the report says so (it is not an error).
struct ServoConditionReport {
  int rank = 0;
  int required = 0;  // n + p
  double tolerance = 0.0;
  double min_singular_value = 0.0;  // smallest of the n + min(p, m) singular values, relative
  bool satisfied = false;
};

ServoConditionReport servo_condition_report(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                            const Eigen::Ref<const Eigen::MatrixXd>& B,
                                            const Eigen::Ref<const Eigen::MatrixXd>& C);

bool servo_condition(const Eigen::Ref<const Eigen::MatrixXd>& A,
                     const Eigen::Ref<const Eigen::MatrixXd>& B,
                     const Eigen::Ref<const Eigen::MatrixXd>& C);

// State-feedback gain K (m x n) with eig(A - B K) = poles (u = -K x), by robust
// eigenstructure assignment: the closed-loop eigenvector matrix is chosen to maximize
// |det X| over unit-norm columns (a proxy for its condition number and thus for the
// sensitivity of the assigned poles). Complex poles must come in conjugate pairs; a pole
// may be repeated at most rank(B) times. A rank-deficient B is reduced to its column
// space: with B = U_r S_r V_r^T (SVD, rank r) the gain is K = V_r K_r, so K has no
// component that B maps to zero. With one effective input there is no eigenvector
// freedom and the unique gain is returned.
//
// Throws std::invalid_argument naming the argument (shapes, non-finite entries, pole
// count, missing conjugates, multiplicities), ControllabilityError when (A, B) is not
// controllable (naming the uncontrollable modes), and std::runtime_error if no
// nonsingular eigenvector matrix is found (numerically defective request).
Eigen::MatrixXd place(const Eigen::Ref<const Eigen::MatrixXd>& A,
                      const Eigen::Ref<const Eigen::MatrixXd>& B,
                      const Eigen::Ref<const Eigen::VectorXcd>& poles);

// Continuous-time LQR, python-control's convention: S solves the algebraic Riccati
// equation A^T S + S A - S B R^-1 B^T S + Q = 0 with A - B K Hurwitz,
// K = R^-1 B^T S, E = eig(A - B K).
struct LqrResult {
  Eigen::MatrixXd K;
  Eigen::MatrixXd S;
  Eigen::VectorXcd E;
};

// Q must be symmetric positive semidefinite and R symmetric positive definite (both
// within a tolerance relative to their norms; the symmetric part is used). Throws
// std::invalid_argument naming the argument for bad input, ControllabilityError when
// (A, B) is not stabilizable or no stabilizing solution exists (a mode of A on the
// imaginary axis that Q does not see), std::runtime_error if the refined solution still
// has a large residual.
LqrResult lqr(const Eigen::Ref<const Eigen::MatrixXd>& A,
              const Eigen::Ref<const Eigen::MatrixXd>& B,
              const Eigen::Ref<const Eigen::MatrixXd>& Q,
              const Eigen::Ref<const Eigen::MatrixXd>& R);

}  // namespace uavform
