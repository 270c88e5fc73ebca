// Controllability and servo-condition checks for the inner-loop design of
// docs/inner_loop.md (paper Eq. (18)): the orthogonal staircase form of (A, B) and the rank
// test of [[A, B], [C, 0]]. References in place.hpp.
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <stdexcept>
#include <string>

#include "place_internal.hpp"
#include "uavform/place.hpp"

namespace uavform {
namespace place_internal {

// ---------------------------------------------------------------------------------------
// Controllability: orthogonal staircase form (Van Dooren 1981)
// ---------------------------------------------------------------------------------------
//
// Q^T A Q has block upper Hessenberg form with full-row-rank subdiagonal blocks over the
// controllable part and a trailing block A_uu that B cannot reach; Q^T B = [B_1; 0]. Each
// step is one SVD of the block that couples the part reached so far to the rest, so the
// rank decisions are taken on orthogonally transformed data (backward stable), unlike the
// rank of [B, AB, ..., A^(n-1) B] whose columns grow like powers of A.
Staircase staircase(const MatRef& A, const MatRef& B) {
  const Eigen::Index n = A.rows(), m = B.cols();
  Staircase s;
  s.scale = norm_or_one(A);
  s.tol = 10.0 * static_cast<double>(n) * static_cast<double>(std::max(n, m)) * kEps;
  s.At = A / s.scale;
  Mat block = B / norm_or_one(B);
  Eigen::Index k = 0;
  while (k < n) {
    Eigen::JacobiSVD<Mat> svd(block, Eigen::ComputeFullU);
    const Vec& sv = svd.singularValues();
    Eigen::Index r = 0;
    while (r < sv.size() && sv[r] > s.tol) ++r;
    if (r == 0) break;
    const Mat& U = svd.matrixU();
    const Eigen::Index rest = n - k;
    s.At.bottomRows(rest) = (U.transpose() * s.At.bottomRows(rest)).eval();
    s.At.rightCols(rest) = (s.At.rightCols(rest) * U).eval();
    k += r;
    if (k == n) break;
    block = s.At.block(k, k - r, n - k, r);
  }
  s.rank = static_cast<int>(k);
  return s;
}

CVec eigenvalues(const Mat& M) {
  if (M.size() == 0) return CVec(0);
  Eigen::EigenSolver<Mat> es(M, false);
  if (es.info() != Eigen::Success)
    throw std::runtime_error("eigenvalue computation did not converge");
  return es.eigenvalues();
}

ControllabilityReport report_from(const Staircase& s, Eigen::Index n) {
  ControllabilityReport rep;
  rep.n = static_cast<int>(n);
  rep.rank = s.rank;
  rep.tolerance = s.tol;
  rep.controllable = s.rank == rep.n;
  const Eigen::Index u = n - s.rank;
  rep.uncontrollable_modes = s.scale * eigenvalues(s.At.bottomRightCorner(u, u));
  return rep;
}

}  // namespace place_internal

using namespace place_internal;

// ---------------------------------------------------------------------------------------
// Public API: checks
// ---------------------------------------------------------------------------------------

ControllabilityReport controllability_report(const MatRef& A, const MatRef& B) {
  check_pair(A, B);
  return report_from(staircase(A, B), A.rows());
}

bool is_controllable(const MatRef& A, const MatRef& B) {
  check_pair(A, B);
  return staircase(A, B).rank == A.rows();
}

ServoConditionReport servo_condition_report(const MatRef& A, const MatRef& B, const MatRef& C) {
  check_pair(A, B);
  const Eigen::Index n = A.rows(), m = B.cols(), p = C.rows();
  if (C.cols() != n || p == 0)
    throw std::invalid_argument("C: expected a non-empty matrix with " + std::to_string(n) +
                                " columns (A is " + shape(A) + "), got " + shape(C));
  check_finite("C", C);
  Mat M = Mat::Zero(n + p, n + m);
  M.topLeftCorner(n, n) = A / norm_or_one(A);
  M.topRightCorner(n, m) = B / norm_or_one(B);
  M.bottomLeftCorner(p, n) = C / norm_or_one(C);
  const Vec sv = Eigen::JacobiSVD<Mat>(M).singularValues();
  ServoConditionReport rep;
  rep.required = static_cast<int>(n + p);
  rep.tolerance = 10.0 * static_cast<double>(std::max(n + p, n + m)) * kEps;
  const double cut = rep.tolerance * sv[0];
  for (Eigen::Index i = 0; i < sv.size(); ++i) rep.rank += sv[i] > cut ? 1 : 0;
  rep.min_singular_value = sv[0] > 0 ? sv[sv.size() - 1] / sv[0] : 0.0;
  rep.satisfied = rep.rank == rep.required;
  return rep;
}

bool servo_condition(const MatRef& A, const MatRef& B, const MatRef& C) {
  return servo_condition_report(A, B, C).satisfied;
}

}  // namespace uavform
