// LQR, the alternative inner-loop design of docs/inner_loop.md: the continuous algebraic
// Riccati equation by Laub's Schur method with Newton-Kleinman refinement. References in
// place.hpp.
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <stdexcept>
#include <string>

#include "place_internal.hpp"
#include "uavform/place.hpp"

namespace uavform {

using namespace place_internal;

// ---------------------------------------------------------------------------------------
// LQR
// ---------------------------------------------------------------------------------------

namespace {

// Solves F^T X + X F = C (C symmetric) by Bartels & Stewart (1972) on the complex Schur
// form F = U T U^H: T^H Y + Y T = U^H C U is solved column by column, each column a
// lower-triangular system (T^H + t_jj I) y_j = c_j - sum_{k<j} t_kj y_k. Requires
// conj(t_ii) + t_jj != 0, true for a Hurwitz F.
Mat lyapunov(const Mat& F, const Mat& C) {
  const Eigen::Index n = F.rows();
  Eigen::ComplexSchur<CMat> schur(F.cast<Cplx>());
  if (schur.info() != Eigen::Success)
    throw std::runtime_error("lqr: Schur decomposition did not converge");
  const CMat& T = schur.matrixT();
  const CMat& U = schur.matrixU();
  CMat Y = U.adjoint() * C.cast<Cplx>() * U;
  const CMat Th = T.adjoint();
  for (Eigen::Index j = 0; j < n; ++j) {
    Eigen::VectorXcd rhs = Y.col(j);
    if (j > 0) rhs -= Y.leftCols(j) * T.col(j).head(j);
    CMat L = Th;
    L.diagonal().array() += T(j, j);
    Y.col(j) = L.triangularView<Eigen::Lower>().solve(rhs);
  }
  const Mat X = (U * Y * U.adjoint()).real();
  return 0.5 * (X + X.transpose());
}

// Swaps the adjacent diagonal entries j, j+1 of the upper triangular T (T = U^H H U kept)
// by a Givens rotation whose first column is the eigenvector of the trailing entry
// (Golub & Van Loan, Matrix Computations, §7.6.2).
void swap_schur(CMat& T, CMat& U, Eigen::Index j) {
  const Cplx a = T(j, j), b = T(j, j + 1), c = T(j + 1, j + 1);
  Eigen::Vector2cd v(b, c - a);
  v.normalize();
  Eigen::Matrix2cd G;
  G << v[0], -std::conj(v[1]), v[1], std::conj(v[0]);
  T.middleRows(j, 2) = (G.adjoint() * T.middleRows(j, 2)).eval();
  T.middleCols(j, 2) = (T.middleCols(j, 2) * G).eval();
  U.middleCols(j, 2) = (U.middleCols(j, 2) * G).eval();
  T(j + 1, j) = 0.0;
}

// Relative width of the band around the imaginary axis in which an eigenvalue counts as
// on it (see the Hamiltonian test in lqr).
const double kAxisTol = 10.0 * std::sqrt(kEps);

void check_symmetric(const char* name, const MatRef& M) {
  const double asym = (M - M.transpose()).lpNorm<1>();
  if (asym > 100.0 * kEps * M.lpNorm<1>())
    throw std::invalid_argument(std::string(name) + ": expected a symmetric matrix, ||" + name +
                                " - " + name + "^T|| = " + num(asym));
}

}  // namespace

LqrResult lqr(const MatRef& A, const MatRef& B, const MatRef& Q, const MatRef& R) {
  check_pair(A, B);
  const Eigen::Index n = A.rows(), m = B.cols();
  if (Q.rows() != n || Q.cols() != n)
    throw std::invalid_argument("Q: expected " + std::to_string(n) + "x" + std::to_string(n) +
                                " (A is " + shape(A) + "), got " + shape(Q));
  if (R.rows() != m || R.cols() != m)
    throw std::invalid_argument("R: expected " + std::to_string(m) + "x" + std::to_string(m) +
                                " (B has " + std::to_string(m) + " columns), got " + shape(R));
  check_finite("Q", Q);
  check_finite("R", R);
  check_symmetric("Q", Q);
  check_symmetric("R", R);
  const Mat Qs = 0.5 * (Q + Q.transpose());
  const Mat Rs = 0.5 * (R + R.transpose());
  {
    const Vec eq = Eigen::SelfAdjointEigenSolver<Mat>(Qs, Eigen::EigenvaluesOnly).eigenvalues();
    const double big = std::max(std::abs(eq[0]), std::abs(eq[n - 1]));
    if (eq[0] < -100.0 * static_cast<double>(n) * kEps * big)
      throw std::invalid_argument(
          "Q: expected a positive semidefinite matrix, smallest eigenvalue " + num(eq[0]));
    const Vec er = Eigen::SelfAdjointEigenSolver<Mat>(Rs, Eigen::EigenvaluesOnly).eigenvalues();
    if (!(er[0] > 100.0 * static_cast<double>(m) * kEps * std::abs(er[m - 1])))
      throw std::invalid_argument("R: expected a positive definite matrix, smallest eigenvalue " +
                                  num(er[0]) + " (largest " + num(er[m - 1]) + ")");
  }

  // Stabilizability: every mode B cannot reach must be strictly stable.
  {
    const ControllabilityReport rep = report_from(staircase(A, B), n);
    const double margin = kAxisTol * norm_or_one(A);
    CVec bad(rep.uncontrollable_modes.size());
    Eigen::Index nb = 0;
    for (Eigen::Index i = 0; i < rep.uncontrollable_modes.size(); ++i)
      if (rep.uncontrollable_modes[i].real() >= -margin) bad[nb++] = rep.uncontrollable_modes[i];
    if (nb > 0)
      throw ControllabilityError("lqr: (A, B) is not stabilizable: uncontrollable modes " +
                                 list(bad.head(nb)) + " are not in the open left half plane");
  }

  // G = B R^-1 B^T through the Cholesky factor R = L L^T, so G is symmetric PSD exactly.
  const Eigen::LLT<Mat> chol(Rs);
  const Mat W = chol.matrixL().solve(B.transpose()).transpose();  // B L^-T
  const Mat G = W * W.transpose();

  // Laub's method: the stable invariant subspace [U1; U2] of the Hamiltonian
  // H = [[A, -c G], [-Q / c, -A^T]] from an ordered complex Schur form, S = c U2 U1^-1.
  // The scaling S = c S~ with c = sqrt(||Q|| / ||G||) balances the off-diagonal blocks so
  // that ||H|| is of the size of its eigenvalues and the axis test below is meaningful.
  const double gq = G.norm(), qq = Qs.norm();
  const double c = gq > 0 && qq > 0 ? std::sqrt(qq / gq) : 1.0;
  Mat H(2 * n, 2 * n);
  H << A, -c * G, -Qs / c, -A.transpose();
  Eigen::ComplexSchur<CMat> schur(H.cast<Cplx>());
  if (schur.info() != Eigen::Success)
    throw std::runtime_error("lqr: Schur decomposition of the Hamiltonian did not converge");
  CMat T = schur.matrixT();
  CMat U = schur.matrixU();
  // An eigenvalue on the imaginary axis is a double (usually defective) eigenvalue of H,
  // which rounding splits by up to ~sqrt(eps) ||H||; within that band the sign of its real
  // part carries no information.
  const double axis_tol = kAxisTol * H.norm();
  Eigen::Index stable = 0;
  for (Eigen::Index k = 0; k < 2 * n; ++k) {
    const double re = T(k, k).real();
    if (std::abs(re) <= axis_tol)
      throw ControllabilityError(
          "lqr: the Hamiltonian has the eigenvalue " + num(T(k, k)) +
          " on the imaginary axis (to working precision): a mode of A on the imaginary axis "
          "is not seen by Q, so no stabilizing solution exists");
    if (re < 0) {
      for (Eigen::Index j = k - 1; j >= stable; --j) swap_schur(T, U, j);
      ++stable;
    }
  }
  if (stable != n)
    throw ControllabilityError("lqr: the Hamiltonian has " + std::to_string(stable) +
                               " stable eigenvalues instead of " + std::to_string(n));
  const CMat U1 = U.topLeftCorner(n, n), U2 = U.bottomLeftCorner(n, n);
  Eigen::PartialPivLU<CMat> lu1(U1.transpose());
  Mat S = c * lu1.solve(U2.transpose()).transpose().real();
  S = (0.5 * (S + S.transpose())).eval();
  if (!S.allFinite())
    throw ControllabilityError(
        "lqr: the stable invariant subspace of the Hamiltonian is not "
        "a graph subspace; no stabilizing solution exists");

  // Newton-Kleinman refinement in defect-correction form: with F = A - G S solve
  // F^T D + D F = -Res(S) and set S += D, while the residual keeps decreasing.
  const double scale_a = A.norm(), scale_g = G.norm(), scale_q = Qs.norm();
  auto residual = [&](const Mat& X) {
    const Mat AtX = A.transpose() * X;
    const Mat Res = AtX + AtX.transpose() - X * G * X + Qs;
    return Mat(0.5 * (Res + Res.transpose()));
  };
  auto relative = [&](const Mat& Res, const Mat& X) {
    const double sn = X.norm();
    const double denom = scale_q + 2.0 * scale_a * sn + scale_g * sn * sn;
    return denom > 0 ? Res.norm() / denom : 0.0;
  };
  Mat Res = residual(S);
  double rel = relative(Res, S);
  for (int it = 0; it < 20 && rel > 4.0 * kEps; ++it) {
    const Mat D = lyapunov(A - G * S, -Res);
    const Mat Snew = S + D;
    const Mat ResNew = residual(Snew);
    const double relNew = relative(ResNew, Snew);
    if (!(relNew < rel)) break;
    const bool slow = relNew > 0.5 * rel;
    S = Snew;
    Res = ResNew;
    rel = relNew;
    if (slow) break;
  }
  if (!(rel < 1e-8))
    throw std::runtime_error(
        "lqr: the Riccati solution did not reach a small residual "
        "(relative residual " +
        num(rel) + "); the problem is too ill-conditioned");

  LqrResult out;
  out.S = S;
  out.K = chol.solve(B.transpose() * S);
  out.E = eigenvalues(A - B * out.K);
  for (Eigen::Index i = 0; i < n; ++i)
    if (!(out.E[i].real() < 0))
      throw ControllabilityError(
          "lqr: the Riccati solution is not stabilizing (closed-loop "
          "eigenvalue " +
          num(out.E[i]) + ")");
  return out;
}

}  // namespace uavform
